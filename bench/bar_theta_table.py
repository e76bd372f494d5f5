#!/usr/bin/python3
"""COV of bar.dynamic's effective modulus against the scale of fluctuation of its modulus field,
beside the local-averaging prediction (docs/theory.md "1-D dynamic bar", docs/validation.md).

Usage: /usr/bin/python3 bench/bar_theta_table.py [SWEEP_DIR]   (default out/bar_theta, from
`rdea run studies/bar_theta.json`). Prints a markdown table, one row per theta:
- measured COV of effective_modulus with its 95 % percentile-bootstrap interval (the study's
  `moments` statistic with `bootstrap`);
- first-order prediction COV(1/E) sqrt(gamma_N): 1/E_eff is the average of 1/E over the N
  segments, and Var of that average is Var(1/E) gamma_N with gamma_N = (1/N^2) sum_ij rho_Y(x_i - x_j),
  rho_Y the correlation of 1/E at the segment midpoints (for a lognormal E with log-variance s^2:
  rho_Y = (exp(s^2 rho) - 1)/(exp(s^2) - 1), rho the Gaussian kernel);
- Vanmarcke's continuum variance function gamma(L/theta) of the kernel, for comparison;
- the static bar's exact COV(N / sum 1/E_j) by Monte Carlo with numpy (2e5 draws from the same
  Gaussian covariance), which separates the first-order error of the theory from the model's;
- the mean of E_eff / E-bar measured and to second order, (1 + c_M^2)/(1 + COV^2) with c_M the
  predicted COV (E[1/E] = (1 + COV^2)/E-bar for a lognormal, E[1/M] ~ (1 + c_M^2)/E[M]).
"""
import json
import math
import os
import sys

import h5py
import numpy as np

sweep = sys.argv[1] if len(sys.argv) > 1 else "out/bar_theta"


def kernel_rho(kind, theta, lag):
    """Gaussian correlation at lag [m] for rdea's kernels with Vanmarcke's theta (docs/theory.md)."""
    if theta == 0:
        return (lag == 0).astype(float)
    r = np.abs(lag) / theta
    if kind == "exponential":
        return np.exp(-2.0 * r)
    if kind == "squared_exponential":
        return np.exp(-math.pi * r * r)
    raise SystemExit(f"kernel {kind}: only exponential and squared_exponential are tabulated")


def vanmarcke_gamma(kind, theta, length):
    """Variance function gamma(T) of the average over a length T of the continuous field."""
    if theta == 0:
        return 0.0
    t = length / theta
    if kind == "exponential":  # rho = exp(-2 tau/theta)
        return (1.0 / t) * (1.0 - (1.0 - math.exp(-2.0 * t)) / (2.0 * t))
    # squared exponential, rho = exp(-pi tau^2/theta^2)
    return (math.pi * t * math.erf(math.sqrt(math.pi) * t) + math.exp(-math.pi * t * t) - 1.0) / (math.pi * t * t)


def predictions(study, theta):
    model = study["model"]
    field = study["fields"][model["modulus_field"]]
    kind = field["kernel"]["type"]
    marginal = field["marginal"]
    if marginal["type"] != "lognormal":
        raise SystemExit("the prediction is tabulated for a lognormal modulus field")
    cov = marginal["cov"]
    s2 = math.log1p(cov * cov)
    n = model["segments"]
    length = model["length"]
    x = (np.arange(n) + 0.5) * length / n
    rho = kernel_rho(kind, theta, x[:, None] - x[None, :])
    rho_y = np.expm1(s2 * rho) / math.expm1(s2)
    gamma_n = rho_y.mean()
    # COV(1/E) = COV(E) for a lognormal.
    first_order = cov * math.sqrt(gamma_n)
    # Static bar by Monte Carlo: g ~ N(0, rho), E = exp(s g) (the mean cancels in the COV).
    rng = np.random.default_rng(20261212)
    w, v = np.linalg.eigh(rho)
    a = v * np.sqrt(np.clip(w, 0.0, None))
    eff = np.empty(0)
    for _ in range(4):
        g = rng.standard_normal((50000, n)) @ a.T
        eff = np.concatenate([eff, n / np.exp(-math.sqrt(s2) * g).sum(axis=1)])
    return first_order, cov * math.sqrt(vanmarcke_gamma(kind, theta, length)), eff.std(ddof=1) / eff.mean(), gamma_n


with open(os.path.join(sweep, "summary.json")) as f:
    summary = json.load(f)
pointer = "/fields/E/kernel/theta"
print("| θ/L | realizations | COV(E_eff) measured [95 % CI] | predicted COV(1/E)·√γ_N | continuum COV·√γ(L/θ) "
      "| static bar, exact (MC) | mean E_eff / Ē measured | predicted |")
print("|---|---|---|---|---|---|---|---|")
for point in summary["sweep"]["points"]:
    with h5py.File(os.path.join(sweep, point["dir"], "results.h5"), "r") as h:
        study = json.loads(h.attrs["study"])
    theta = point["values"][pointer]
    stats = point["outputs"]["effective_modulus"]
    ci = stats["moments"]["bootstrap"]["cov_ci"]
    first, continuum, exact, _ = predictions(study, theta)
    length = study["model"]["length"]
    cov = study["fields"][study["model"]["modulus_field"]]["marginal"]["cov"]
    mean_pred = (1.0 + first * first) / (1.0 + cov * cov)
    print(f"| {theta / length:g} | {stats['n']} | {stats['cov']:.4f} [{ci[0]:.4f}, {ci[1]:.4f}] | {first:.4f} "
          f"| {continuum:.4f} | {exact:.4f} | {stats['mean'] / study['model']['modulus']:.4f} | {mean_pred:.4f} |")
