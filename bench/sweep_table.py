#!/usr/bin/python3
"""One markdown row per design point of a dem.ucs sweep of one-sample points: the swept values,
UCS, E, strain at UCS, damage ratio, stop strain, energy residual, steps, threads and wall time.
Usage: /usr/bin/python3 bench/sweep_table.py SWEEP_DIR — the tables of docs/accuracy-cost.md.
"""
import json
import os
import sys

import h5py

sweep = sys.argv[1]
with open(os.path.join(sweep, "summary.json")) as f:
    summary = json.load(f)
pointers = summary["sweep"]["parameters"]
print("| " + " | ".join(pointers) + " | UCS [MPa] | E [GPa] | strain at UCS [%] | damage ratio | stop strain [%] "
      "| energy residual | steps | threads | wall [s] |")
print("|" + "---|" * (len(pointers) + 9))
for point in summary["sweep"]["points"]:
    with h5py.File(os.path.join(sweep, point["dir"], "results.h5"), "r") as h:
        o = lambda name: float(h["/outputs/" + name][0])
        d = lambda name: float(h["/diagnostics/" + name][0])
        values = [json.dumps(point["values"][p]) for p in pointers]
        print("| " + " | ".join(values) +
              f" | {o('ucs') / 1e6:.2f} | {o('young_modulus') / 1e9:.4f} | {o('strain_at_ucs') * 100:.3f} "
              f"| {o('damage_ratio'):.4f} | {o('stop_strain') * 100:.3f} | {o('energy_residual') * 100:.2f} % "
              f"| {int(d('steps')):,} | {int(d('threads'))} | {float(h['/samples/wall_time'][0]):.1f} |")
