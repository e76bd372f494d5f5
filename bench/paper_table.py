#!/usr/bin/python3
"""The rows of docs/validation.md's table for a finished run of studies/paper.json (or any dem.ucs
sweep whose first point is the random field and whose second is the uniform sample), plus what the
run cost. Means carry the run's own 95 % t-intervals (summary.json, moments); the rest is read from
results.h5. Usage: /usr/bin/python3 bench/paper_table.py out/paper
"""
import json
import os
import sys

import h5py
import numpy as np

run = sys.argv[1]
with open(os.path.join(run, "summary.json")) as f:
    sweep = json.load(f)["sweep"]
random_dir, uniform_dir = (os.path.join(run, p["dir"]) for p in sweep["points"][:2])


def load(d):
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    with h5py.File(os.path.join(d, "results.h5"), "r") as h:
        ok = h["/samples/status"][:] == 0
        o = {k: h["/outputs/" + k][:][ok] for k in h["/outputs"]}
        diag = {k: h["/diagnostics/" + k][:][ok] for k in h["/diagnostics"]}
        wall = h["/samples/wall_time"][:][ok]
    return s, o, diag, wall


s, o, diag, wall = load(random_dir)
su, ou, _, wallu = load(uniform_dir)
st = s["outputs"]


def mean_ci(name, scale, fmt):
    m = st[name]["moments"]
    lo, hi = m["mean_ci"]
    return f"{m['mean'] * scale:{fmt}} ({lo * scale:{fmt}}–{hi * scale:{fmt}})"


ucs, young, eps = o["ucs"], o["young_modulus"], o["strain_at_ucs"]
n = len(ucs)
rel = s["relations"]["regression_ucs_on_strain_at_ucs"]
uni_ucs, uni_e = float(ou["ucs"][0]), float(ou["young_modulus"][0])
rows = [
    ("realizations (done / failed)", f"{s['n_done']} / {s['n_failed']}"),
    ("mean UCS [MPa]", mean_ci("ucs", 1e-6, ".2f")),
    ("COV of UCS", f"{st['ucs']['cov']:.3f}"),
    ("UCS range [MPa]", f"{ucs.min() / 1e6:.2f}–{ucs.max() / 1e6:.2f} (5–95 %: "
                        f"{np.percentile(ucs, 5) / 1e6:.2f}–{np.percentile(ucs, 95) / 1e6:.2f})"),
    ("uniform sample UCS [MPa]", f"{uni_ucs / 1e6:.2f} (above {np.sum(ucs < uni_ucs)} of {n})"),
    ("uniform / mean UCS", f"{uni_ucs / ucs.mean():.3f}"),
    ("mean E [GPa]", mean_ci("young_modulus", 1e-9, ".3f")),
    ("COV of E", f"{st['young_modulus']['cov']:.4f}"),
    ("uniform sample E [GPa]", f"{uni_e / 1e9:.3f} (above {np.sum(young < uni_e)} of {n})"),
    ("strain at UCS [%]", f"mean {mean_ci('strain_at_ucs', 100, '.3f')}, 5–95 %: "
                          f"{np.percentile(eps, 5) * 100:.3f}–{np.percentile(eps, 95) * 100:.3f}"),
    ("UCS vs strain at UCS", f"slope {rel['slope']['estimate'] / 1e9:.2f} GPa ({rel['slope']['ci'][0] / 1e9:.2f}–"
                             f"{rel['slope']['ci'][1] / 1e9:.2f}), R² = {rel['r_squared']:.2f}"
     if "slope" in rel else rel.get("error", "")),
    ("damage onset strain [%]", mean_ci("onset_strain", 100, ".3f")),
    ("fracture initiation stress / UCS", mean_ci("initiation_ratio", 1, ".3f")),
    ("weak share of dispersed particles at onset", f"{mean_ci('weak_share_onset', 1, '.3f')}, against "
                                                   f"{o['weak_share_all'].mean():.3f} of all"),
    ("damage-zone mean α", mean_ci("damage_zone_alpha_mean", 1, ".3f")),
    ("damage-zone α Beta fit (mean a, b)", f"Beta({o['damage_zone_beta_a'].mean():.2f}, "
                                           f"{o['damage_zone_beta_b'].mean():.2f})"
     if "damage_zone_beta_a" in o else "—"),
    ("energy residual", f"max {o['energy_residual'].max() * 100:.3f} % (uniform "
                        f"{float(ou['energy_residual'][0]) * 100:.3f} %)"),
    ("steps per realization", f"mean {diag['steps'].mean():,.0f} ({diag['steps'].min():,.0f}–{diag['steps'].max():,.0f})"),
    ("wall per realization [s]", f"median {np.median(wall):.1f} ({wall.min():.1f}–{wall.max():.1f}), "
                                 f"{np.median(wall / diag['steps']) * 1e3:.2f} ms per step; uniform {float(wallu[0]):.1f}"),
    ("wall of the run", f"random point {s['wall_time_s'] / 3600:.2f} h + uniform {su['wall_time_s'] / 60:.1f} min"),
]
for name, value in rows:
    print(f"| {name} | {value} |")
