#!/usr/bin/python3
"""UCS / sigma_t of the flat joint against its slit fraction (issue 39's knob curve).

Reads the sweeps of studies/flat_joint_ratio_ucs.json and studies/flat_joint_ratio_tension.json
(each point: one fj_slit_fraction and one packing_seed, in the same order) and prints the table of
docs/validation.md "Flat joint" and draws the curve with the packings' range:

  /usr/bin/python3 bench/flat_joint_ratio_curve.py out/flat_joint_ratio_ucs out/flat_joint_ratio_tension FIG.png
"""
import json
import statistics
import sys
from pathlib import Path


def points(directory, output):
    """[(slit fraction, packing seed, value)] of every design point of a sweep."""
    out = []
    for summary in sorted(Path(directory).glob("point_*/summary.json")):
        s = json.loads(summary.read_text())
        with open(summary.parent / "journal.jsonl") as journal:  # its header holds the resolved study
            model = json.loads(journal.readline())["study"]["model"]
        out.append((model["fj_slit_fraction"], model["packing_seed"], s["outputs"][output]["mean"]))
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    ucs = points(sys.argv[1], "ucs")
    ten = points(sys.argv[2], "tensile_strength")
    by = {}
    for (f, seed, u), (f2, seed2, t) in zip(ucs, ten):
        if (f, seed) != (f2, seed2):
            sys.exit(f"the two sweeps' points differ: {(f, seed)} against {(f2, seed2)}")
        by.setdefault(f, []).append((u, t, u / t))
    print("| fj_slit_fraction | UCS [MPa] | sigma_t [MPa] | UCS/sigma_t mean (range) |")
    print("|---|---|---|---|")
    xs, mean, lo, hi = [], [], [], []
    for f in sorted(by):
        rows = by[f]
        r = [x[2] for x in rows]
        print(f"| {f:g} | {statistics.mean(x[0] for x in rows) / 1e6:.2f} | {statistics.mean(x[1] for x in rows) / 1e6:.3f} "
              f"| {statistics.mean(r):.1f} ({min(r):.1f}-{max(r):.1f}) |")
        xs.append(f), mean.append(statistics.mean(r)), lo.append(min(r)), hi.append(max(r))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.fill_between(xs, lo, hi, alpha=0.25, label="range over the packings")
    ax.plot(xs, mean, "o-", label="mean")
    ax.axhspan(10, 25, color="0.85", zorder=0, label="rocks (10-25)")
    ax.set_xlabel("fj_slit_fraction (share of joints installed slit)")
    ax.set_ylabel("UCS / direct tensile strength")
    ax.set_title("Flat joint: the slit fraction moves UCS/σt")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(sys.argv[3], dpi=120)
    print("figure:", sys.argv[3])


if __name__ == "__main__":
    main()
