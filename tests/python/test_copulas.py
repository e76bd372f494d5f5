"""rdea's /copulas against OpenTURNS 1.20's copulas of the same parameter (issue 42 item 4;
docs/theory.md "Dependent parameters: copulas"): a 6,000-sample Monte Carlo study of two
dependent parameters (lognormal and uniform marginals) is mapped back to pseudo-observations
(u, v) = (F_a(a), F_b(b)) with the exact marginal CDFs, and
- its empirical copula equals OpenTURNS' computeCDF on a 5 x 5 grid within 4 binomial sigma;
- its Kendall's tau equals OpenTURNS' getKendallTau within 4 x 2/(3 sqrt(N));
- the conditional quantile OpenTURNS computes (computeConditionalQuantile) and the distribution
  of v given u near u0 agree: the share of samples below it is p within 4 sigma.
The two libraries share no random numbers, so they agree statistically only."""
import math
import unittest

import numpy as np
import openturns as ot

import rdea
from support import scratch

N = 6000
LN_MEAN, LN_COV = 2.0, 0.25


def lognormal_cdf(x):
    s2 = math.log1p(LN_COV ** 2)
    mu = math.log(LN_MEAN) - 0.5 * s2
    return 0.5 * np.array([math.erfc(-(math.log(v) - mu) / math.sqrt(2 * s2)) for v in x])


def run(name, block):
    doc = {
        "name": name, "seed": 23,
        "parameters": {"a": {"type": "lognormal", "mean": LN_MEAN, "cov": LN_COV},
                       "b": {"type": "uniform", "lower": -1.0, "upper": 3.0}},
        "copulas": [dict({"parameters": ["a", "b"]}, **block)],
        "sampler": {"type": "mc", "samples": N},
        "model": {"type": "analytic.linear", "intercept": 0.0, "coefficients": {"a": 1.0, "b": 1.0}},
        "output": {"dir": str(scratch(name)), "figures": False},
    }
    r = rdea.Study(doc).run(progress=None)
    return lognormal_cdf(r.inputs["a"]), (r.inputs["b"] + 1.0) / 4.0


def kendall_tau(u, v):
    s = 0.0
    for i in range(len(u) - 1):
        s += np.sum(np.sign((u[i] - u[i + 1:]) * (v[i] - v[i + 1:])))
    return 2.0 * s / (len(u) * (len(u) - 1))


CASES = [
    ("gaussian", {"type": "gaussian", "matrix": [[1.0, 0.6], [0.6, 1.0]]},
     lambda: ot.NormalCopula(ot.CorrelationMatrix(2, [1.0, 0.6, 0.6, 1.0]))),
    ("clayton", {"type": "clayton", "theta": 2.5}, lambda: ot.ClaytonCopula(2.5)),
    ("gumbel", {"type": "gumbel", "theta": 1.8}, lambda: ot.GumbelCopula(1.8)),
    ("frank", {"type": "frank", "theta": -6.0}, lambda: ot.FrankCopula(-6.0)),
]


class CopulasAgainstOpenTURNS(unittest.TestCase):
    def test_each_family_samples_the_openturns_copula(self):
        point = 4 * 0.5 / math.sqrt(N)
        tau_tol = 4 * 2 / (3 * math.sqrt(N))
        for name, block, make in CASES:
            with self.subTest(copula=name):
                u, v = run("copula_" + name, block)
                copula = make()
                for x in (0.1, 0.3, 0.5, 0.7, 0.9):
                    for y in (0.1, 0.3, 0.5, 0.7, 0.9):
                        empirical = np.mean((u <= x) & (v <= y))
                        self.assertLess(abs(empirical - copula.computeCDF([x, y])), point, (x, y))
                self.assertLess(abs(kendall_tau(u, v) - copula.getKendallTau()[0, 1]), tau_tol)
                # v given u in a narrow band around u0: the share below OpenTURNS' conditional
                # quantile is p (the band's width moves it by far less than the tolerance).
                for u0 in (0.2, 0.8):
                    band = np.abs(u - u0) < 0.05
                    for p in (0.25, 0.75):
                        q = copula.computeConditionalQuantile(p, [u0])
                        share = np.mean(v[band] <= q)
                        self.assertLess(abs(share - p), 4 * math.sqrt(p * (1 - p) / band.sum()) + 0.03, (u0, p))

    def test_kendall_measure_is_openturns_normal_copula_of_that_tau(self):
        u, v = run("copula_kendall", {"type": "gaussian", "matrix": [[1.0, 0.4], [0.4, 1.0]], "measure": "kendall"})
        rho = math.sin(math.pi * 0.4 / 2)
        copula = ot.NormalCopula(ot.CorrelationMatrix(2, [1.0, rho, rho, 1.0]))
        self.assertAlmostEqual(copula.getKendallTau()[0, 1], 0.4, delta=1e-10)
        self.assertLess(abs(kendall_tau(u, v) - 0.4), 4 * 2 / (3 * math.sqrt(N)))


if __name__ == "__main__":
    unittest.main()
