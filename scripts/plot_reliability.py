#!/usr/bin/python3
"""Figures of an rdea reliability study, from DIR/reliability.json, DIR/samples.csv and DIR/failure_field.csv.

Usage: /usr/bin/python3 scripts/plot_reliability.py DIR
Writes into DIR/figures/:
- levels.png (subset simulation): the lower (upper) tail of the output's distribution that the levels
  estimate, P(output beyond v) against v on a log scale, each level's threshold and conditional
  probability, the failure threshold with the estimate's interval; beside it each level's samples.
- germs.png (subset simulation with scalar parameters): the samples in the two standard-normal
  coordinates that correlate most with g, coloured by level, the failures marked: the failure domain.
- failure_field.png (subset simulation with random fields): each field in a central slab of the
  specimen, at the failed realization with the lowest g and at the mean of the failures' germs
  (where the weak zones of failing specimens lie).
- importance_factors.png (FORM, SORM, importance with FORM): alpha_i^2 at the design point.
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


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def tail_curve(summary, header, data):
    """P(g <= y) within each level: (product of the previous levels' p) x the level's fraction below y."""
    levels = summary["levels"]
    xs, ps = [], []
    before = 1.0
    for j, lev in enumerate(levels):
        g = np.sort(data[data[:, 0] == j, 1])
        # Level j covers g in (its own threshold, the previous level's]: the last level, all below.
        lower = lev["g_threshold"] if j + 1 < len(levels) else -np.inf
        upper = levels[j - 1]["g_threshold"] if j > 0 else np.inf
        inside = (g > lower) & (g <= upper)
        keep = g[inside]
        frac = (np.searchsorted(g, keep, side="right")) / len(g)
        xs.append(keep)
        ps.append(before * frac)
        before *= lev["probability"]
    return np.concatenate(xs), np.concatenate(ps)


def plot_levels(directory, summary, header, data, out):
    below = summary["failure"] == "below"
    t = summary["threshold"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    # Stresses in MPa, moduli in GPa, as rdea's tables print them.
    unit, scale = summary.get("unit", ""), 1.0
    if unit == "Pa":
        scale = 1e-6 if abs(t) < 1e9 else 1e-9
        unit = "MPa" if scale == 1e-6 else "GPa"
    summary = dict(summary, threshold=t * scale, unit=unit,
                   interval=summary["interval"],
                   levels=[dict(lv, threshold=lv["threshold"] * scale) for lv in summary["levels"]])
    t = summary["threshold"]
    g, p = tail_curve(summary, header, data)
    g = g * scale
    value = t + g if below else t - g
    order = np.argsort(value if below else -value)
    ax.semilogy(value[order], p[order], "-", color="C0", lw=1.2, label="subset simulation estimate")
    prob = 1.0
    for j, lev in enumerate(summary["levels"]):
        prob *= lev["probability"]
        ax.semilogy([lev["threshold"]], [prob], "o", color="C%d" % (j + 1))
        ax.annotate(" level %d: p = %.3g" % (j, lev["probability"]), (lev["threshold"], prob), fontsize=8)
    lo, hi = summary["interval"]
    ax.errorbar([t], [summary["probability"]], yerr=[[summary["probability"] - lo], [hi - summary["probability"]]],
                fmt="s", color="k", capsize=4, label="P = %.3g (%.0f %% interval)" % (summary["probability"],
                                                                                    100 * summary["level"]))
    ax.axvline(t, color="k", ls=":", lw=0.8)
    ax.set_xlabel(summary["output"] + (" [%s]" % summary["unit"] if summary.get("unit") else ""))
    ax.set_ylabel("P(%s %s v)" % (summary["output"], "<=" if below else ">="))
    ax.legend(fontsize=8, loc="lower right" if below else "lower left")
    ax.set_title("%s: %s evaluations" % (summary["study"], summary["evaluations"]))
    for j in range(len(summary["levels"])):
        vals = data[data[:, 0] == j, 2] * scale
        bx.hist(vals, bins=30, alpha=0.5, color="C%d" % (j + 1), label="level %d" % j)
    bx.axvline(t, color="k", ls=":", lw=0.8, label="failure threshold")
    bx.set_xlabel(summary["output"] + (" [%s]" % unit if unit else ""))
    bx.set_ylabel("samples")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "levels.png"), dpi=120)
    plt.close(fig)


def plot_germs(summary, header, data, out):
    z = data[:, 3:]
    if z.shape[1] == 0:
        return
    corr = [abs(np.corrcoef(z[:, k], data[:, 1])[0, 1]) if np.std(z[:, k]) > 0 else 0 for k in range(z.shape[1])]
    ranked = np.argsort(corr)[::-1]
    a = ranked[0]
    b = ranked[1] if len(ranked) > 1 else ranked[0]
    fig, ax = plt.subplots(figsize=(5.5, 5))
    for j in range(len(summary["levels"])):
        m = data[:, 0] == j
        ax.scatter(z[m, a], z[m, b], s=4, color="C%d" % (j + 1), alpha=0.5, label="level %d" % j)
    f = data[:, 1] <= 0
    ax.scatter(z[f, a], z[f, b], s=10, facecolors="none", edgecolors="k", lw=0.6, label="failed (g <= 0)")
    ax.set_xlabel(header[3 + a].replace("z_", "u of "))
    ax.set_ylabel(header[3 + b].replace("z_", "u of "))
    ax.set_aspect("equal")
    ax.legend(fontsize=8, markerscale=2)
    ax.set_title("the failure domain in standard-normal coordinates")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "germs.png"), dpi=120)
    plt.close(fig)


def plot_failure_field(directory, out):
    path = os.path.join(directory, "failure_field.csv")
    if not os.path.exists(path):
        return
    header, data = read_csv(path)
    names = [h[: -len("_lowest_g")] for h in header if h.endswith("_lowest_g")]
    y = data[:, 1]
    slab = np.abs(y - np.median(y)) <= 0.1 * (y.max() - y.min())
    fig, axes = plt.subplots(len(names), 2, figsize=(8, 4.5 * len(names)), squeeze=False)
    for k, n in enumerate(names):
        for c, (suffix, title) in enumerate([("_lowest_g", "the failed realization with the lowest g"),
                                             ("_mean_failure", "at the failures' mean germ")]):
            v = data[:, header.index(n + suffix)]
            ax = axes[k][c]
            sc = ax.scatter(1e3 * data[slab, 0], 1e3 * data[slab, 2], c=v[slab], s=12, cmap="viridis")
            fig.colorbar(sc, ax=ax, shrink=0.8, label=n)
            ax.set_aspect("equal")
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("z [mm]")
            ax.set_title("%s: %s" % (n, title), fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "failure_field.png"), dpi=120)
    plt.close(fig)


def plot_importance(summary, out):
    form = summary if "importance_factors" in summary else summary.get("form")
    if not isinstance(form, dict):
        return
    names = list(form["importance_factors"].keys())
    values = [form["importance_factors"][n] for n in names]
    fig, ax = plt.subplots(figsize=(5.5, 0.5 * len(names) + 1.5))
    ax.barh(names, values, color="C0")
    ax.set_xlabel("importance factor alpha_i^2")
    ax.set_title("FORM: beta = %.4g, design point %s" % (form["beta"], "converged" if form["converged"] else "NOT converged"))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "importance_factors.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    directory = sys.argv[1]
    with open(os.path.join(directory, "reliability.json")) as f:
        summary = json.load(f)
    out = os.path.join(directory, "figures")
    os.makedirs(out, exist_ok=True)
    if summary["method"] == "subset":
        header, data = read_csv(os.path.join(directory, "samples.csv"))
        plot_levels(directory, summary, header, data, out)
        plot_germs(summary, header, data, out)
        plot_failure_field(directory, out)
    plot_importance(summary, out)
    print("figures: %s" % out)


if __name__ == "__main__":
    main()
