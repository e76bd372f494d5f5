#!/usr/bin/python3
"""Figures of an rdea calibration, from DIR/evaluations.csv and DIR/calibration.json.

Usage: /usr/bin/python3 scripts/plot_calibration.py DIR
Writes DIR/figures/calibration_error.png (each target's relative error, in tolerances, against the
evaluation: how the search converged) and DIR/figures/calibration_response.png (each target's
statistic against each free parameter over every evaluation, the target as a line and the best
evaluation marked: how the outputs respond to the parameters and how much noise there is).
Needs Debian's python3-numpy and python3-matplotlib (scripts/setup.sh installs them).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(directory):
    with open(os.path.join(directory, "calibration.json")) as f:
        summary = json.load(f)
    with open(os.path.join(directory, "evaluations.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows or "best" not in summary:
        print("plot_calibration: no evaluations yet")
        return
    targets = summary["best"]["targets"]
    pointers = list(summary["best"]["parameters"].keys())
    out = os.path.join(directory, "figures")
    os.makedirs(out, exist_ok=True)

    def column(name):
        return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])

    index = column("evaluation")
    phase = [r["phase"] for r in rows]
    colours = {"search": "tab:blue", "jacobian": "tab:orange", "replicate": "tab:green"}
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for t in targets:
        name = f"{t['output']}.{t['statistic']}"
        error = np.abs(column(name) / t["target"] - 1.0) / t["tolerance"]
        ax.semilogy(index, np.maximum(error, 1e-3), "o-", label=name, ms=4)
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="tolerance")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("|relative error| / tolerance")
    ax.set_title(f"calibration: {summary['status']}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "calibration_error.png"), dpi=120)
    plt.close(fig)

    best = summary["best"]["evaluation"]
    fig, axes = plt.subplots(len(targets), len(pointers), figsize=(3.6 * len(pointers), 3 * len(targets)), squeeze=False)
    for i, t in enumerate(targets):
        y = column(f"{t['output']}.{t['statistic']}")
        for j, p in enumerate(pointers):
            x = column(p)
            ax = axes[i][j]
            for ph, c in colours.items():
                mask = np.array([q == ph for q in phase])
                if mask.any():
                    ax.plot(x[mask], y[mask], "o", color=c, ms=4, label=ph)
            ax.plot(x[best], y[best], "*", color="red", ms=12, label="best")
            ax.axhline(t["target"], color="k", lw=0.8, ls="--")
            ax.set_xlabel(p)
            ax.set_ylabel(f"{t['output']} ({t['statistic']})")
            if i == 0 and j == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "calibration_response.png"), dpi=120)
    plt.close(fig)
    print(f"plot_calibration: {out}/calibration_error.png, calibration_response.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_calibration.py DIR")
    main(sys.argv[1])
