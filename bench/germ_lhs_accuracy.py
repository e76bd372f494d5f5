#!/usr/bin/python3
"""Monte Carlo versus Latin-hypercube germ ("germ": "lhs") for the mean of a field's spatial average:
the standard error of the study's estimate over R independent repetitions (seeds), N samples each.
Usage: /usr/bin/python3 bench/germ_lhs_accuracy.py [RDEA_EXE] [R] — prints a markdown table (docs/accuracy-cost.md).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

exe = sys.argv[1] if len(sys.argv) > 1 else "build/release/apps/rdea"
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 30


def study(seed, n, germ, out):
    return {"name": "germ", "seed": seed, "sampler": {"type": "mc", "samples": n},
            "fields": {"alpha": {"kernel": {"type": "squared_exponential", "theta": 0.01},
                                 "generator": {"type": "cholesky"}, "germ": germ,
                                 "marginal": {"type": "beta", "a": 1.86, "b": 3.78, "mean": 1.0, "cov": 0.3}}},
            "model": {"type": "fields.probe", "lower": [0, 0, 0], "upper": [0.022, 0.022, 0.045], "n": [6, 6, 12],
                      "series": False},
            "statistics": [{"type": "moments"}],
            "output": {"dir": out, "figures": False}}


print("| samples N | germ | SE of the mean of the spatial-average α (over %d repetitions) | ratio MC/LHS | wall per study [s] |" % repeats)
print("|---|---|---|---|---|")
with tempfile.TemporaryDirectory() as tmp:
    for n in (10, 20, 40):
        se = {}
        wall = {}
        for germ in ("random", "lhs"):
            estimates = []
            t0 = time.time()
            for r in range(repeats):
                out = os.path.join(tmp, f"{germ}-{n}-{r}")
                path = out + ".json"
                with open(path, "w") as f:
                    json.dump(study(1000 + r, n, germ, out), f)
                subprocess.run([exe, "run", path, "--progress", "none", "--no-figures"], check=True,
                               stdout=subprocess.DEVNULL)
                with open(os.path.join(out, "summary.json")) as f:
                    estimates.append(json.load(f)["outputs"]["alpha_mean"]["mean"])
            wall[germ] = (time.time() - t0) / repeats
            se[germ] = float(np.std(estimates, ddof=1))
        for germ in ("random", "lhs"):
            ratio = f"{se['random'] / se['lhs']:.2f}" if germ == "lhs" else ""
            print(f"| {n} | {germ} | {se[germ]:.5f} | {ratio} | {wall[germ]:.2f} |")
