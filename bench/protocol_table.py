#!/usr/bin/python3
"""A sweep of dem.ucs loading protocols with several realizations per point and common random
numbers (every point the same seeds): per point the mean of each output with its 95 % t
interval, and the paired difference from the first point (the reference protocol) with its
95 % t interval — the same realizations differ only by the protocol, so the pairs are sharper
than either mean. Usage: /usr/bin/python3 bench/protocol_table.py SWEEP_DIR [POINTER ...] (docs/accuracy-cost.md,
"Loading protocol"; the pointers name the swept keys of a sweep that has not finished).
"""
import json
import os
import sys

import h5py
import numpy as np

OUTPUTS = [("ucs", 1e-6, "UCS [MPa]", 2), ("young_modulus", 1e-9, "E [GPa]", 3),
           ("strain_at_ucs", 100, "strain at UCS [%]", 3), ("onset_strain", 100, "onset strain [%]", 3),
           ("initiation_ratio", 1, "initiation ratio", 3), ("damage_zone_alpha_mean", 1, "damage-zone mean α", 4)]


def t95(n):
    table = {2: 12.706, 3: 4.303, 4: 3.182, 5: 2.776, 6: 2.571, 7: 2.447, 8: 2.365, 9: 2.306, 10: 2.262}
    return table.get(n, 1.96)


def interval(x):
    x = np.asarray(x, float)
    return x.mean(), t95(len(x)) * x.std(ddof=1) / np.sqrt(len(x)) if len(x) > 1 else float("nan")


sweep = sys.argv[1]
pointers = sys.argv[2:]  # the swept model keys, for a sweep that has not finished (no summary.json)
if os.path.exists(os.path.join(sweep, "summary.json")):
    with open(os.path.join(sweep, "summary.json")) as f:
        summary = json.load(f)
    pointers = list(summary["sweep"]["parameters"])
    listed = summary["sweep"]["points"]
else:  # the points' own results.h5 (checkpoints of an interrupted sweep): their done samples
    listed = []
    for d in sorted(x for x in os.listdir(sweep) if x.startswith("point_")):
        with h5py.File(os.path.join(sweep, d, "results.h5"), "r") as h:
            model = json.loads(h.attrs["study"])["model"]
        listed.append({"dir": d, "values": {p: model.get(p.split("/")[-1]) for p in pointers}})
points = []
for point in listed:
    with h5py.File(os.path.join(sweep, point["dir"], "results.h5"), "r") as h:
        done = h["/samples/status"][:] == 1
        data = {name: h["/outputs/" + name][:] for name, *_ in OUTPUTS}
        data["steps"] = h["/diagnostics/steps"][:]
        data["wall"] = h["/samples/wall_time"][:]
        points.append((point, done, data))

print("| " + " | ".join(p.split("/")[-1] for p in pointers) + " | n | " +
      " | ".join(label for _, _, label, _ in OUTPUTS) + " | steps (mean) | wall per realization [s] |")
print("|" + "---|" * (len(pointers) + len(OUTPUTS) + 3))
ref_point, ref_done, ref = points[0]
for point, done, data in points:
    cells = [json.dumps(point["values"][p]) for p in pointers] + [str(int(done.sum()))]
    for name, scale, _, digits in OUTPUTS:
        m, h = interval(data[name][done] * scale)
        cell = f"{m:.{digits}f} ± {h:.{digits}f}"
        if point is not ref_point:
            both = done & ref_done
            diff = (data[name][both] - ref[name][both]) / np.abs(ref[name][both]) * 100
            dm, dh = interval(diff)
            cell += f" ({dm:+.2f} ± {dh:.2f} %)"
        cells.append(cell)
    cells.append(f"{data['steps'][done].mean():,.0f}")
    cells.append(f"{np.median(data['wall'][done]):.0f}")
    print("| " + " | ".join(cells) + " |")
