"""rdea's statistics of a study's output against OpenTURNS on the same values: the adjusted skewness
and kurtosis, and the maximum-likelihood 3-parameter Weibull and 4-parameter Beta (issue 42 item 5;
docs/theory.md "Statistics")."""
import math
import unittest

import numpy as np
import openturns as ot

import rdea
from support import scratch

DATA = {}


def replay(x, fields, sample):
    """A model that returns the values the test put in DATA, sample by sample."""
    return {"y": float(DATA[sample.params["set"]][sample.index])}


rdea.register_model("test.replay", replay, outputs={"y": "1"}, params={"set": {"type": "string", "default": ""}})


def summary_of(name, values, statistics):
    DATA[name] = np.asarray(values, dtype=float)
    study = {
        "name": name, "seed": 1,
        "sampler": {"type": "mc", "samples": len(values)},
        "model": {"type": "test.replay", "set": name},
        "statistics": statistics,
        "output": {"dir": str(scratch(name)), "figures": False},
    }
    return rdea.Study(study).run(progress=None).statistics["y"]


def ot_sample(values):
    return ot.Sample(np.asarray(values, dtype=float)[:, None])


class AgainstOpenTURNS(unittest.TestCase):
    def test_adjusted_skewness_and_kurtosis(self):
        # OpenTURNS' Sample.computeSkewness and computeKurtosis are the adjusted G1 and G2 + 3.
        values = np.random.default_rng(3).lognormal(0.0, 0.5, 40)
        m = summary_of("moments", values, [{"type": "moments"}])["moments"]
        s = ot_sample(values)
        self.assertAlmostEqual(m["skewness"], s.computeSkewness()[0], delta=1e-12 * abs(m["skewness"]))
        self.assertAlmostEqual(m["excess_kurtosis"], s.computeKurtosis()[0] - 3.0, delta=1e-12 * abs(m["excess_kurtosis"]))
        self.assertEqual(m["std_ci_method"], "bonett")

    def test_weibull3_is_openturns_maximum_likelihood_weibull_min(self):
        values = 3.0 + np.random.default_rng(5).weibull(2.5, 600)
        fit = summary_of("weibull3", values, [{"type": "fit", "families": ["weibull3"], "bootstrap": 0}])["fit"]
        p = fit["families"]["weibull3"]["parameters"]
        w = ot.WeibullMinFactory().buildMethodOfLikelihoodMaximization(ot_sample(values))
        beta, alpha, gamma = w.getParameter()  # scale, shape, location
        self.assertAlmostEqual(p["shape"], alpha, delta=1e-4 * alpha)
        self.assertAlmostEqual(p["scale"], beta, delta=1e-4 * beta)
        self.assertAlmostEqual(p["location"], gamma, delta=1e-4 * abs(gamma))
        ot_loglik = float(np.sum(np.array(w.computeLogPDF(ot_sample(values)))))
        self.assertGreaterEqual(fit["families"]["weibull3"]["log_likelihood"], ot_loglik - 1e-6)

    def test_beta4_reaches_openturns_maximum_likelihood(self):
        # The issue's case: Beta(5, 6.28) values, where rdea said "did not converge". OpenTURNS'
        # MaximumLikelihoodFactory, started from the truth, must not find a higher likelihood.
        values = 2.5 + 1.2 * np.random.default_rng(7).beta(5.0, 6.28, 500)
        fit = summary_of("beta4", values, [{"type": "fit", "families": ["beta", "normal"], "bootstrap": 0}])["fit"]
        self.assertIn("parameters", fit["families"]["beta"], fit["families"]["beta"])
        p = fit["families"]["beta"]["parameters"]
        factory = ot.MaximumLikelihoodFactory(ot.Beta(5.0, 6.28, 2.5, 3.7))
        b = factory.build(ot_sample(values))
        ot_loglik = float(np.sum(np.array(b.computeLogPDF(ot_sample(values)))))
        self.assertGreaterEqual(fit["families"]["beta"]["log_likelihood"], ot_loglik - 1e-6)
        a_ot, b_ot, lo_ot, hi_ot = b.getParameter()
        self.assertAlmostEqual(p["a"], a_ot, delta=2e-3 * a_ot)
        self.assertAlmostEqual(p["b"], b_ot, delta=2e-3 * b_ot)
        self.assertAlmostEqual(p["lower"], lo_ot, delta=1e-3)
        self.assertAlmostEqual(p["upper"], hi_ot, delta=1e-3)


def salib_rbd_fast(x, y, m=10):
    """SALib 1.4's rbd_fast.analyze for one input, transcribed: permute_outputs (argsort, even
    ranks rising then odd ranks falling), compute_first_order (scipy.signal.periodogram, one-sided:
    bins 1..N/2-1 doubled, the Nyquist bin of an even N not), unskew_S1 (Tissot & Prieur 2012)."""
    order = np.argsort(x, kind="stable")
    folded = y[np.concatenate([order[::2], order[1::2][::-1]])]
    power = np.abs(np.fft.rfft(folded - folded.mean())) ** 2
    n = len(y)
    power[1:(n + 1) // 2] *= 2.0
    share = power[1:m + 1].sum() / power[1:].sum()
    lam = 2.0 * m / n
    return share - lam / (1.0 - lam) * (1.0 - share)


class RbdFastAgainstSalibAlgorithm(unittest.TestCase):
    """rdea's `rbd_fast` against SALib's published algorithm (no Debian package: transcribed in numpy
    above) on the same samples of Ishigami's function, an even and an odd N: equal to 1e-12."""

    def test_rbd_fast_equals_salib_on_the_same_samples(self):
        u = {"type": "uniform", "lower": -math.pi, "upper": math.pi}
        for n in (500, 777):
            doc = {"name": "rbd_salib", "seed": 8,
                   "parameters": {"x1": u, "x2": u, "x3": u},
                   "sampler": {"type": "lhs", "samples": n},
                   "model": {"type": "analytic.ishigami", "a": 7.0, "b": 0.1},
                   "statistics": [{"type": "rbd_fast", "outputs": ["y"], "resamples": 0}],
                   "output": {"dir": str(scratch("rbd_salib")), "figures": False}}
            r = rdea.Study(doc).run(progress=None)
            block = r.summary["relations"]["rbd_fast"]["y"]
            y = np.asarray(r.columns["y"])
            for name in ("x1", "x2", "x3"):
                expected = salib_rbd_fast(np.asarray(r.columns[name]), y)
                self.assertAlmostEqual(block["first_order"][name], expected, delta=1e-12, msg=(n, name))


class MetamodelsAgainstOpenTURNS(unittest.TestCase):
    """rdea's `pce` on a study's own samples against OpenTURNS' FunctionalChaosAlgorithm on the same
    values with the same basis (Legendre, total degree, least squares): coefficients are a linear
    solve, so the mean, variance and Sobol' indices agree to rounding (1e-8)."""

    def test_pce_equals_openturns_least_squares_chaos(self):
        u = {"type": "uniform", "lower": -math.pi, "upper": math.pi}
        doc = {"name": "pce_ot", "seed": 4,
               "parameters": {"x1": u, "x2": u, "x3": u},
               "sampler": {"type": "lhs", "samples": 300},
               "model": {"type": "analytic.ishigami", "a": 7.0, "b": 0.1},
               "statistics": [{"type": "pce", "outputs": ["y"], "max_degree": 6, "q_norm": 1.0}],
               "output": {"dir": str(scratch("pce_ot")), "figures": False}}
        r = rdea.Study(doc).run(progress=None)
        p = r.summary["relations"]["pce"]["y"]
        degree = p["degree"]
        x = np.column_stack([r.columns[n] for n in ("x1", "x2", "x3")])
        y = np.asarray(r.columns["y"])[:, None]
        dist = ot.ComposedDistribution([ot.Uniform(-math.pi, math.pi)] * 3)
        enumerate_function = ot.LinearEnumerateFunction(3)
        basis = ot.OrthogonalProductPolynomialFactory([ot.LegendreFactory()] * 3, enumerate_function)
        terms = enumerate_function.getStrataCumulatedCardinal(degree)
        self.assertEqual(terms, p["terms"])
        algo = ot.FunctionalChaosAlgorithm(ot.Sample(x), ot.Sample(y), dist, ot.FixedStrategy(basis, terms),
                                           ot.LeastSquaresStrategy())
        algo.run()
        result = algo.getResult()
        sobol = ot.FunctionalChaosSobolIndices(result)
        coefficients = np.array(result.getCoefficients()).ravel()
        self.assertAlmostEqual(p["mean"], coefficients[0], delta=1e-8 * abs(coefficients[0]))
        self.assertAlmostEqual(p["variance"], float(np.sum(coefficients[1:] ** 2)), delta=1e-8 * p["variance"])
        for i, name in enumerate(("x1", "x2", "x3")):
            self.assertAlmostEqual(p["first_order"][name], sobol.getSobolIndex(i), delta=1e-8)
            self.assertAlmostEqual(p["total_order"][name], sobol.getSobolTotalIndex(i), delta=1e-8)

    def test_lars_pce_equals_openturns_lars_with_corrected_leave_one_out(self):
        """Sparse chaos: rdea's hybrid LAR against OpenTURNS' LARS + CorrectedLeaveOneOut on the
        same 150 Ishigami values over the same candidate basis (Legendre, the total degree rdea
        chose): the same number of terms and the same indices to 1e-5 (both selections reduce to
        least squares on the terms LAR orders first)."""
        u = {"type": "uniform", "lower": -math.pi, "upper": math.pi}
        doc = {"name": "lars_ot", "seed": 4,
               "parameters": {"x1": u, "x2": u, "x3": u},
               "sampler": {"type": "lhs", "samples": 150},
               "model": {"type": "analytic.ishigami", "a": 7.0, "b": 0.1},
               "statistics": [{"type": "pce", "outputs": ["y"], "max_degree": 12, "q_norm": 1.0, "method": "lars"}],
               "output": {"dir": str(scratch("lars_ot")), "figures": False}}
        r = rdea.Study(doc).run(progress=None)
        p = r.summary["relations"]["pce"]["y"]
        x = np.column_stack([r.columns[n] for n in ("x1", "x2", "x3")])
        y = np.asarray(r.columns["y"])[:, None]
        dist = ot.ComposedDistribution([ot.Uniform(-math.pi, math.pi)] * 3)
        enumerate_function = ot.LinearEnumerateFunction(3)
        basis = ot.OrthogonalProductPolynomialFactory([ot.LegendreFactory()] * 3, enumerate_function)
        candidates = enumerate_function.getStrataCumulatedCardinal(p["degree"])
        self.assertEqual(candidates, p["candidates"])
        selection = ot.LeastSquaresMetaModelSelectionFactory(ot.LARS(), ot.CorrectedLeaveOneOut())
        algo = ot.FunctionalChaosAlgorithm(ot.Sample(x), ot.Sample(y), dist, ot.FixedStrategy(basis, candidates),
                                           ot.LeastSquaresStrategy(selection))
        algo.run()
        result = algo.getResult()
        sobol = ot.FunctionalChaosSobolIndices(result)
        self.assertEqual(len(result.getIndices()), p["terms"])
        for i, name in enumerate(("x1", "x2", "x3")):
            self.assertAlmostEqual(p["first_order"][name], sobol.getSobolIndex(i), delta=1e-5)
            self.assertAlmostEqual(p["total_order"][name], sobol.getSobolTotalIndex(i), delta=1e-5)

    def test_kriging_indices_match_openturns_kriging_on_the_same_values(self):
        """rdea's `kriging` (Matern 5/2 ARD, linear trend, REML) against OpenTURNS' KrigingAlgorithm
        with the same kernel and trend (its own maximum likelihood) on the same 300 Ishigami values,
        each emulator's Sobol' indices by Saltelli on 20,000 x (d + 2) predictions: within 0.02 of each
        other (the hyperparameters differ, REML against ML; measured 0.009 at most)."""
        u = {"type": "uniform", "lower": -math.pi, "upper": math.pi}
        doc = {"name": "kriging_ot", "seed": 4,
               "parameters": {"x1": u, "x2": u, "x3": u},
               "sampler": {"type": "lhs", "samples": 300},
               "model": {"type": "analytic.ishigami", "a": 7.0, "b": 0.1},
               "statistics": [{"type": "kriging", "outputs": ["y"]}],
               "output": {"dir": str(scratch("kriging_ot")), "figures": False}}
        r = rdea.Study(doc).run(progress=None)
        k = r.summary["relations"]["kriging"]["y"]
        x = np.column_stack([r.columns[n] for n in ("x1", "x2", "x3")])
        y = np.asarray(r.columns["y"])[:, None]
        unit = (x + math.pi) / (2 * math.pi)
        algo = ot.KrigingAlgorithm(ot.Sample(unit), ot.Sample(y), ot.MaternModel([0.3] * 3, [1.0], 2.5),
                                   ot.LinearBasisFactory(3).build())
        algo.run()
        metamodel = algo.getResult().getMetaModel()
        ot.RandomGenerator.SetSeed(1)
        design = ot.SobolIndicesExperiment(ot.ComposedDistribution([ot.Uniform(0.0, 1.0)] * 3), 20000).generate()
        saltelli = ot.SaltelliSensitivityAlgorithm(design, metamodel(design), 20000)
        first, total = saltelli.getFirstOrderIndices(), saltelli.getTotalOrderIndices()
        for i, name in enumerate(("x1", "x2", "x3")):
            self.assertAlmostEqual(k["first_order"][name], first[i], delta=0.02)
            self.assertAlmostEqual(k["total_order"][name], total[i], delta=0.02)


if __name__ == "__main__":
    unittest.main()
