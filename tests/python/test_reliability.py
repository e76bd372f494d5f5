"""rdea's reliability study kind against OpenTURNS on the same limit state (issue 42 item 1;
docs/reliability-analysis.md): resistance R (lognormal, mean 10, COV 0.1) minus a load S
(normal, mean 5, std 0.8); failure R - S < 0, P = ∫ F_R(s) f_S(s) ds by quadrature here.
- FORM: β and the design point equal OpenTURNS' FORM (Cobyla) to 1e-5; SORM's Breitung and
  Hohenbichler-Rackwitz equal OpenTURNS' SORM to 2e-3 (rdea's Hessian is a central difference).
- Subset simulation and importance sampling: rdea's 95 % intervals hold the quadrature's P, and
  OpenTURNS' SubsetSampling estimate on the same event lies within 4 of their combined standard errors.
The two libraries share no random numbers, so the sampling methods agree statistically only."""
import math
import unittest

import numpy as np
import openturns as ot

import rdea
from support import scratch


def r_minus_s(x, fields, sample):
    return {"margin": x["R"] - x["S"]}


rdea.register_model("test.r_minus_s", r_minus_s, outputs={"margin": "1"})

MEAN_R, COV_R, MEAN_S, STD_S = 10.0, 0.1, 5.0, 0.8


def study(name, reliability):
    return {
        "name": name, "seed": 11,
        "parameters": {"R": {"type": "lognormal", "mean": MEAN_R, "cov": COV_R},
                       "S": {"type": "normal", "mean": MEAN_S, "std": STD_S}},
        "sampler": {"type": "mc", "samples": 10},
        "model": {"type": "test.r_minus_s"},
        "reliability": dict({"output": "margin", "threshold": 0.0}, **reliability),
        "output": {"dir": str(scratch(name)), "figures": False},
        "execution": {"samples_at_once": 1},
    }


def exact_probability():
    # P(R < S) = ∫ F_R(s) f_S(s) ds, F_R lognormal: ln R ~ N(mu, sigma²) with the given mean and COV.
    sigma = math.sqrt(math.log1p(COV_R ** 2))
    mu = math.log(MEAN_R) - 0.5 * sigma ** 2
    s = np.linspace(MEAN_S - 12 * STD_S, MEAN_S + 12 * STD_S, 400001)
    s = s[s > 0]
    fr = 0.5 * np.array([math.erfc(-(math.log(v) - mu) / (sigma * math.sqrt(2))) for v in s[::50]])
    fs = np.exp(-0.5 * ((s[::50] - MEAN_S) / STD_S) ** 2) / (STD_S * math.sqrt(2 * math.pi))
    return float(np.trapz(fr * fs, s[::50]))


def ot_event():
    sigma = math.sqrt(math.log1p(COV_R ** 2))
    mu = math.log(MEAN_R) - 0.5 * sigma ** 2
    dist = ot.ComposedDistribution([ot.LogNormal(mu, sigma, 0.0), ot.Normal(MEAN_S, STD_S)])
    g = ot.SymbolicFunction(["R", "S"], ["R - S"])
    vector = ot.RandomVector(dist)
    return dist, ot.ThresholdEvent(ot.CompositeRandomVector(g, vector), ot.Less(), 0.0)


class AgainstOpenTURNS(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.exact = exact_probability()

    def test_form_and_sorm_equal_openturns(self):
        r = rdea.Study(study("sorm", {"method": "sorm", "tolerance": 1e-10})).run(progress=None)
        dist, event = ot_event()
        solver = ot.Cobyla()
        solver.setMaximumConstraintError(1e-12)
        solver.setMaximumAbsoluteError(1e-12)
        form = ot.FORM(solver, event, dist.getMean())
        form.run()
        res = form.getResult()
        beta_ot = res.getGeneralisedReliabilityIndex()
        self.assertAlmostEqual(r["beta"], beta_ot, delta=1e-5 * beta_ot)
        u_ot = np.array(res.getStandardSpaceDesignPoint())
        np.testing.assert_allclose(r["design_point"], u_ot, atol=1e-4)
        self.assertAlmostEqual(r["probability"], res.getEventProbability(), delta=1e-4 * res.getEventProbability())
        sorm = ot.SORM(solver, event, dist.getMean())
        sorm.run()
        s = sorm.getResult()
        self.assertAlmostEqual(r["sorm"]["breitung"], s.getEventProbabilityBreitung(),
                               delta=2e-3 * s.getEventProbabilityBreitung())
        self.assertAlmostEqual(r["sorm"]["hohenbichler_rackwitz"], s.getEventProbabilityHohenbichler(),
                               delta=2e-3 * s.getEventProbabilityHohenbichler())
        # The load's importance: alpha_S^2 from OpenTURNS' importance factors (same order R, S).
        factors = res.getImportanceFactors()
        self.assertAlmostEqual(r["importance_factors"]["S"], factors[1], delta=1e-4)

    def test_subset_simulation_against_the_exact_probability_and_openturns(self):
        r = rdea.Study(study("subset", {"samples_per_level": 2000})).run(progress=None)
        self.assertIsInstance(r, rdea.ReliabilityResults)
        lo, hi = r.interval
        self.assertLessEqual(lo, self.exact)
        self.assertLessEqual(self.exact, hi)
        _, event = ot_event()
        ot.RandomGenerator.SetSeed(7)
        ss = ot.SubsetSampling(event)
        ss.setMaximumOuterSampling(2000)
        ss.setBlockSize(1)
        ss.setConditionalProbability(0.1)
        ss.run()
        res = ss.getResult()
        p_ot, cov_ot = res.getProbabilityEstimate(), res.getCoefficientOfVariation()
        se = math.hypot(r["cov"] * r.probability, cov_ot * p_ot)
        self.assertLess(abs(r.probability - p_ot), 4 * se)
        samples = r.samples
        self.assertEqual(set(np.unique(samples["level"]).astype(int)), set(range(len(r["levels"]))))
        self.assertIn("z_R", samples)

    def test_importance_sampling_holds_the_exact_probability(self):
        r = rdea.Study(study("importance", {"method": "importance", "samples": 4000})).run(progress=None)
        lo, hi = r.interval
        self.assertLessEqual(lo, self.exact)
        self.assertLessEqual(self.exact, hi)
        self.assertLess(r["cov"], 0.05)


if __name__ == "__main__":
    unittest.main()
