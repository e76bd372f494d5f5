#!/usr/bin/python3
"""The flat joint's element count against UCS, E and wall time (docs/accuracy-cost.md "Flat joint:
elements and cost"): one row per layout of a studies/accuracy/flat_joint_elements.json run,
mean ± sd over its packings, and the same means of further runs of the study (another build,
another rounding) given as LABEL=DIR.
Usage: /usr/bin/python3 bench/flat_joint_elements_table.py out/accuracy/flat_joint_elements [LABEL=DIR ...]
"""
import json
import os
import statistics
import sys

import h5py


def points(sweep):
    with open(os.path.join(sweep, "summary.json")) as f:
        summary = json.load(f)
    rows = {}
    for point in summary["sweep"]["points"]:
        v = point["values"]
        layout = (v["/model/fj_elements_radial"], v["/model/fj_elements_angular"])
        with h5py.File(os.path.join(sweep, point["dir"], "results.h5"), "r") as h:
            o = lambda name: float(h["/outputs/" + name][0])
            rows.setdefault(layout, []).append({"seed": v["/model/packing_seed"], "ucs": o("ucs") / 1e6,
                                                "e": o("young_modulus") / 1e9, "res": o("energy_residual"),
                                                "wall": float(h["/samples/wall_time"][0])})
    return rows


def ms(xs):
    return f"{statistics.mean(xs):.2f} ± {statistics.stdev(xs):.2f}" if len(xs) > 1 else f"{xs[0]:.2f}"


main = points(sys.argv[1])
others = [(a.split("=", 1)[0], points(a.split("=", 1)[1])) for a in sys.argv[2:]]
ref = main[max(main, key=lambda l: l[0] * l[1])]  # the finest layout
head = "| elements | UCS [MPa] | E [GPa] | E / finest's | energy residual > 5 % | wall [s] |"
for label, _ in others:
    head += f" UCS {label} [MPa] | wall {label} [s] |"
print(head)
print("|" + "---|" * (6 + 2 * len(others)))
for layout in sorted(main, key=lambda l: l[0] * l[1]):
    r = main[layout]
    e_rel = statistics.mean(x["e"] / y["e"] for x, y in zip(sorted(r, key=lambda x: x["seed"]),
                                                             sorted(ref, key=lambda x: x["seed"])))
    bad = sum(x["res"] > 0.05 for x in r)
    line = (f"| {layout[0]} × {layout[1]} | {ms([x['ucs'] for x in r])} | {statistics.mean(x['e'] for x in r):.4f} "
            f"| {e_rel:.4f} | {bad} of {len(r)} | {statistics.median(x['wall'] for x in r):.1f} |")
    for _, o in others:
        ro = o.get(layout, [])
        line += (f" {ms([x['ucs'] for x in ro])} | {statistics.median(x['wall'] for x in ro):.1f} |" if ro else " - | - |")
    print(line)
