"""Figures of dem.triaxial studies (called by scripts/plot_study.py).

A study (one confining stress): the deviator and volumetric strain against axial strain for every
realization, the 5th, 50th and 95th percentile of the peak drawn bold, and the broken bonds of the
median realization. A sweep over the confining stress: the median realization's curves at each
sigma_3, and with /sweep/envelope the strength envelope: every realization's peaks, the mean
peaks, and the Mohr-Coulomb line and Hoek-Brown curve of the mean envelope with their intervals.
"""
import json
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, out, name):
    path = os.path.join(out, name + ".png")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def curve(f, name, i):
    n = int(f[f"series/{name}/length"][i])
    return f[f"series/{name}/values"][i, :n]


def marked_rows(peaks, done):
    rows = np.flatnonzero(done)
    order = rows[np.argsort(peaks[rows])]
    return rows, {q: order[min(len(order) - 1, int(round(q / 100 * (len(order) - 1))))] for q in (5, 50, 95)}


def study_figures(f, model, done, out, name):
    """One confining stress: curves with percentile realizations and the median's fracture pattern."""
    step = model.get("strain_step", 5e-5)
    peaks = f["outputs/peak_stress"][()]
    rows, marked = marked_rows(peaks, done)
    if rows.size == 0:
        return []
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    for i in rows[:200]:
        q = curve(f, "deviator_stress", i)
        x = np.arange(q.size) * step * 100
        ax[0].plot(x, q / 1e6, "-", color="0.75", lw=0.6)
        ax[1].plot(x, curve(f, "volumetric_strain", i) * 100, "-", color="0.75", lw=0.6)
    for p, i in marked.items():
        q = curve(f, "deviator_stress", i)
        x = np.arange(q.size) * step * 100
        ax[0].plot(x, q / 1e6, "-", lw=1.6, label=f"{p}th percentile: sigma_1 {peaks[i] / 1e6:.2f} MPa")
        ax[1].plot(x, curve(f, "volumetric_strain", i) * 100, "-", lw=1.6)
    s3 = model.get("confining_stress", 1e6)
    ax[0].set_title(f"{name}: sigma_3 = {s3 / 1e6:g} MPa, {int(done.sum())} realizations")
    ax[0].set_xlabel("axial strain [%]")
    ax[0].set_ylabel("deviator stress sigma_1 - sigma_3 [MPa]")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("axial strain [%]")
    ax[1].set_ylabel("volumetric strain [%] (compaction +)")
    ax[1].axhline(0, color="k", lw=0.5)
    i = marked[50]
    bx, bz, be = curve(f, "break_x", i), curve(f, "break_z", i), curve(f, "break_strain", i)
    sc = ax[2].scatter(bx * 1e3, bz * 1e3, c=be * 100, s=5, cmap="viridis")
    ax[2].set_aspect("equal")
    ax[2].set_xlabel("x [mm]")
    ax[2].set_ylabel("z [mm]")
    ax[2].set_title(f"broken bonds of the median realization ({bx.size})")
    fig.colorbar(sc, ax=ax[2], label="axial strain at the break [%]")
    for a in ax[:2]:
        a.grid(alpha=0.3)
    return [save(fig, out, "triaxial_curves_and_fracture")]


def is_triaxial_sweep(directory, summary):
    points = summary["sweep"]["points"]
    if not points:
        return False
    path = os.path.join(directory, points[0]["dir"], "results.h5")
    if not os.path.exists(path):
        return False
    with h5py.File(path, "r") as f:
        return json.loads(f.attrs["study"]).get("model", {}).get("type") == "dem.triaxial"


def sweep_figures(directory, summary, out):
    """Curves of the median realization at each sigma_3, and the strength envelope."""
    points = summary["sweep"]["points"]
    files = []
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(points)))
    for p, color in zip(points, colors):
        with h5py.File(os.path.join(directory, p["dir"], "results.h5"), "r") as f:
            study = json.loads(f.attrs["study"])
            model = study["model"]
            done = f["samples/status"][()] == 1
            if not done.any():
                continue
            step = model.get("strain_step", 5e-5)
            _, marked = marked_rows(f["outputs/peak_stress"][()], done)
            i = marked[50]
            q = curve(f, "deviator_stress", i)
            x = np.arange(q.size) * step * 100
            s3 = model.get("confining_stress", 1e6)
            ax[0].plot(x, q / 1e6, "-", color=color, label=f"sigma_3 = {s3 / 1e6:g} MPa")
            ax[1].plot(x, curve(f, "volumetric_strain", i) * 100, "-", color=color)
    ax[0].set_xlabel("axial strain [%]")
    ax[0].set_ylabel("deviator stress [MPa]")
    ax[0].set_title("median realization at each confining stress")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("axial strain [%]")
    ax[1].set_ylabel("volumetric strain [%] (compaction +)")
    ax[1].axhline(0, color="k", lw=0.5)
    for a in ax:
        a.grid(alpha=0.3)
    files.append(save(fig, out, "triaxial_curves"))
    if "envelope" in summary:
        files.append(envelope_figure(summary["envelope"], out))
    return files


def envelope_figure(env, out):
    s3 = np.array(env["sigma3"])
    fig, ax = plt.subplots(figsize=(6.5, 5))
    mean = env.get("mean_envelope", {})
    per = env["per_realization"]
    # Each realization's envelope line (the Mohr-Coulomb fit of its own peaks), faint.
    for a, b in zip(per["mc_intercept"]["values"][:200], per["cohesion"]["values"][:200]):
        n = (a / (2 * b)) ** 2 if b > 0 else 1.0
        ax.plot(s3 / 1e6, (a + n * s3) / 1e6, "-", color="0.8", lw=0.6)
    if "peaks" in mean:
        ax.plot(s3 / 1e6, np.array(mean["peaks"]) / 1e6, "ko", label=f"mean peak ({env['realizations']} realizations)")
        c, phi = mean["cohesion"], mean["friction_angle"]
        n = (mean["mc_intercept"]["value"] / (2 * c["value"])) ** 2
        xs = np.linspace(0, s3.max(), 100)
        ci = c.get("interval", [np.nan, np.nan])
        pi = phi.get("interval", [np.nan, np.nan])
        ax.plot(xs / 1e6, (mean["mc_intercept"]["value"] + n * xs) / 1e6, "r-",
                label=f"Mohr-Coulomb: c = {c['value'] / 1e6:.2f} MPa [{ci[0] / 1e6:.2f}, {ci[1] / 1e6:.2f}], "
                      f"phi = {phi['value']:.1f} deg [{pi[0]:.1f}, {pi[1]:.1f}]")
        m, sci = mean["hb_mi"], mean["hb_sigma_ci"]["value"]
        mi = m.get("interval", [np.nan, np.nan])
        ax.plot(xs / 1e6, (xs + sci * np.sqrt(np.maximum(m["value"] * xs / sci + 1, 0))) / 1e6, "b--",
                label=f"Hoek-Brown: m_i = {m['value']:.1f} [{mi[0]:.1f}, {mi[1]:.1f}], sigma_ci = {sci / 1e6:.2f} MPa")
    ax.set_xlabel("confining stress sigma_3 [MPa]")
    ax.set_ylabel("peak axial stress sigma_1 [MPa]")
    ax.set_title("strength envelope (grey: each realization's Mohr-Coulomb line)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save(fig, out, "strength_envelope")
