#!/usr/bin/python3
"""Sample count on the DEM quick study (2,000 particles, Beta alpha field): the 95 % confidence
interval of the mean UCS against N and its cost, and Monte Carlo versus Latin-hypercube germ
("germ": "lhs") at one N, as the spread of the estimated mean over R independent repetitions.
Usage: /usr/bin/python3 bench/dem_sample_count.py [RDEA_EXE] [N_MAX] [N_REP] [R]
Prints two markdown tables (docs/accuracy-cost.md, "Sample count").
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

exe = sys.argv[1] if len(sys.argv) > 1 else "build/release/apps/rdea"
n_max = int(sys.argv[2]) if len(sys.argv) > 2 else 24
n_rep = int(sys.argv[3]) if len(sys.argv) > 3 else 8
repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 4
here = os.path.dirname(os.path.abspath(__file__))

# Student t quantiles t_{0.975, N-1} for the CI half-width (no scipy in Debian's python3 here).
T975 = {2: 12.706, 3: 4.303, 5: 2.776, 7: 2.447, 11: 2.228, 23: 2.069, 47: 2.012, 95: 1.986}


def point_study(seed, n, germ, out):
    with open(os.path.join(here, "..", "studies", "quick.json")) as f:
        s = json.load(f)
    s.pop("sweep")
    s["seed"] = seed
    s["sampler"]["samples"] = n
    s["fields"]["alpha"]["germ"] = germ
    s["statistics"] = [{"type": "moments"}]
    s["output"] = {"dir": out, "figures": False}
    return s


def run(study, path):
    with open(path, "w") as f:
        json.dump(study, f)
    t0 = time.time()
    subprocess.run([exe, "run", path, "--progress", "none", "--no-figures"], check=True, stdout=subprocess.DEVNULL)
    wall = time.time() - t0
    with open(os.path.join(study["output"]["dir"], "summary.json")) as f:
        summary = json.load(f)
    ucs = None
    import h5py
    with h5py.File(os.path.join(study["output"]["dir"], "results.h5"), "r") as h:
        ucs = np.array(h["/outputs/ucs"])
    return ucs, wall, summary


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "mc")
    ucs, wall, _ = run(point_study(20261213, n_max, "random", out), out + ".json")
    ucs = ucs / 1e6
    print("| N | mean UCS [MPa] | 95 % CI half-width [MPa] | half-width / mean | wall on 2 cores [s] |")
    print("|---|---|---|---|---|")
    n = 3
    while n <= n_max:
        x = ucs[:n]
        half = T975.get(n - 1, 1.96) * np.std(x, ddof=1) / np.sqrt(n)
        print(f"| {n} | {x.mean():.3f} | {half:.3f} | {half / x.mean() * 100:.1f} % | {wall * n / n_max:.0f} |")
        n *= 2
    print()
    print(f"| germ | N | R | spread (SD) of the estimated mean UCS over R repetitions [MPa] | naive SE s/sqrt(N) [MPa] | wall per study [s] |")
    print("|---|---|---|---|---|---|")
    for germ in ("random", "lhs"):
        means, naive, walls = [], [], []
        for r in range(repeats):
            o = os.path.join(tmp, f"{germ}-{r}")
            u, w, _ = run(point_study(7000 + r, n_rep, germ, o), o + ".json")
            u = u / 1e6
            means.append(u.mean())
            naive.append(np.std(u, ddof=1) / np.sqrt(n_rep))
            walls.append(w)
        print(f"| {germ} | {n_rep} | {repeats} | {np.std(means, ddof=1):.3f} | {np.mean(naive):.3f} | {np.median(walls):.0f} |")
