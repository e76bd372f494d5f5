#!/usr/bin/python3
"""The rows of docs/validation.md's table for a run of studies/paper.json, plus what it cost: the
random-field point's realizations (a finished point, or one checkpointed mid-run: its results.h5)
and, if given, the uniform sample's point. Means with 95 % t-intervals, computed here from
results.h5 (so a checkpoint of an unfinished run works too).
Usage: /usr/bin/python3 bench/paper_table.py out/paper/point_000 [out/paper/point_001]
"""
import math
import os
import sys

import h5py
import numpy as np


def t975(df):
    """Student's t 97.5 % quantile by the Cornish-Fisher expansion (error < 1e-4 for df >= 10)."""
    z = 1.959963984540054
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def load(d):
    with h5py.File(os.path.join(d, "results.h5"), "r") as h:
        status = h["/samples/status"][:]  # 0 pending, 1 done, 2 failed
        ok = status == 1
        o = {k: h["/outputs/" + k][:][ok] for k in h["/outputs"]}
        diag = {k: h["/diagnostics/" + k][:][ok] for k in h["/diagnostics"]}
        wall = h["/samples/wall_time"][:][ok]
        failed = int(np.sum(status == 2))
    return o, diag, wall, failed


def mean_ci(x, scale, fmt):
    m, h = x.mean(), t975(len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x))
    return f"{m * scale:{fmt}} ({(m - h) * scale:{fmt}}–{(m + h) * scale:{fmt}})"


def regression(x, y):
    """Slope, its 95 % t-interval and R² of the least-squares line y = a + b x."""
    xm, ym = x.mean(), y.mean()
    sxx, sxy, syy = ((x - xm) ** 2).sum(), ((x - xm) * (y - ym)).sum(), ((y - ym) ** 2).sum()
    b = sxy / sxx
    s2 = max(0.0, syy - b * sxy) / (len(x) - 2)
    h = t975(len(x) - 2) * math.sqrt(s2 / sxx)
    return b, b - h, b + h, 1 - (syy - b * sxy) / syy


o, diag, wall, failed = load(sys.argv[1])
ou = load(sys.argv[2])[0] if len(sys.argv) > 2 else None
ucs, young, eps = o["ucs"], o["young_modulus"], o["strain_at_ucs"]
n = len(ucs)
uni_ucs = float(ou["ucs"][0]) if ou else float("nan")
uni_e = float(ou["young_modulus"][0]) if ou else float("nan")
slope, lo, hi, r2 = regression(eps, ucs)
cov = lambda x: x.std(ddof=1) / x.mean()
rows = [
    ("realizations (done / failed)", f"{n} / {failed}"),
    ("mean UCS [MPa]", mean_ci(ucs, 1e-6, ".2f")),
    ("COV of UCS", f"{cov(ucs):.3f}"),
    ("UCS range [MPa]", f"{ucs.min() / 1e6:.2f}–{ucs.max() / 1e6:.2f} (5–95 %: "
                        f"{np.percentile(ucs, 5) / 1e6:.2f}–{np.percentile(ucs, 95) / 1e6:.2f})"),
    ("uniform sample UCS [MPa]", f"{uni_ucs / 1e6:.2f} (above {np.sum(ucs < uni_ucs)} of {n})" if ou else "—"),
    ("uniform / mean UCS", f"{uni_ucs / ucs.mean():.3f}" if ou else "—"),
    ("mean E [GPa]", mean_ci(young, 1e-9, ".3f")),
    ("COV of E", f"{cov(young):.4f}"),
    ("uniform sample E [GPa]", f"{uni_e / 1e9:.3f} (above {np.sum(young < uni_e)} of {n})" if ou else "—"),
    ("strain at UCS [%]", f"mean {mean_ci(eps, 100, '.3f')}, 5–95 %: "
                          f"{np.percentile(eps, 5) * 100:.3f}–{np.percentile(eps, 95) * 100:.3f}"),
    ("UCS vs strain at UCS", f"slope {slope / 1e9:.2f} GPa ({lo / 1e9:.2f}–{hi / 1e9:.2f}), R² = {r2:.2f}"),
    ("damage onset strain [%]", mean_ci(o["onset_strain"], 100, ".3f")),
    ("fracture initiation stress / UCS", mean_ci(o["initiation_ratio"], 1, ".3f")),
    ("weak share of dispersed particles at onset", f"{mean_ci(o['weak_share_onset'], 1, '.3f')}, against "
                                                   f"{o['weak_share_all'].mean():.3f} of all"),
    ("damage-zone mean α", mean_ci(o["damage_zone_alpha_mean"], 1, ".3f")),
    ("damage-zone α Beta fit (mean a, b)", f"Beta({o['damage_zone_beta_a'].mean():.2f}, "
                                           f"{o['damage_zone_beta_b'].mean():.2f})" if "damage_zone_beta_a" in o else "—"),
    ("energy residual", f"max {o['energy_residual'].max() * 100:.3f} %"),
    ("steps per realization", f"mean {diag['steps'].mean():,.0f} ({diag['steps'].min():,.0f}–{diag['steps'].max():,.0f})"),
    ("wall per realization [s]", f"median {np.median(wall):.1f} ({wall.min():.1f}–{wall.max():.1f}), "
                                 f"{np.median(wall / diag['steps']) * 1e3:.2f} ms per step"),
]
for name, value in rows:
    print(f"| {name} | {value} |")
