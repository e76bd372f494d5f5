#!/usr/bin/python3
"""Figures and tables of the DEM sensitivity studies (docs/sensitivity.md):

* a sweep over a field's COV and scale of fluctuation (studies/sensitivity_field.json): mean UCS /
  uniform UCS against theta per COV, COV(UCS) and COV(E) against theta with the local-averaging
  prediction, percentiles, heat maps, and the common-random-numbers check (paired differences);
* a study with Sobol' indices (studies/sensitivity_micro.json): bar charts with intervals.

Called by plot_study.py; on its own: plot_sensitivity.py OUTPUT_DIR [--noise NOISE_DIR].
Writes OUTPUT_DIR/figures/*.png and OUTPUT_DIR/figures/sensitivity_tables.md.
"""
import glob
import json
import math
import os
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

T975 = {n: v for n, v in [(1, 12.71), (2, 4.303), (3, 3.182), (4, 2.776), (5, 2.571), (6, 2.447), (7, 2.365),
                           (8, 2.306), (9, 2.262), (10, 2.228), (12, 2.179), (15, 2.131), (20, 2.086), (30, 2.042),
                           (40, 2.021), (60, 2.000), (120, 1.980)]}


def t975(dof):
    """Student-t 97.5 % quantile (table, linear in 1/dof between entries; no scipy needed)."""
    keys = sorted(T975)
    if dof <= keys[0]:
        return T975[keys[0]]
    for a, b in zip(keys, keys[1:]):
        if dof <= b:
            w = (1 / dof - 1 / a) / (1 / b - 1 / a)
            return T975[a] + w * (T975[b] - T975[a])
    return 1.96 + (T975[120] - 1.96) * 120 / dof


def save(fig, out, name):
    path = os.path.join(out, name + ".png")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# ---------------------------------------------------------------- field sweep


def is_field_sweep(summary):
    params = summary.get("sweep", {}).get("parameters", [])
    return any(p.endswith("/kernel/theta") for p in params) and any(p.endswith("/marginal") for p in params)


def point_records(directory, summary):
    """One record per design point: its COV (0: uniform), theta, samples, outputs."""
    params = summary["sweep"]["parameters"]
    theta_key = next(p for p in params if p.endswith("/kernel/theta"))
    marginal_key = next(p for p in params if p.endswith("/marginal"))
    records = []
    for p in summary["sweep"]["points"]:
        path = os.path.join(directory, p["dir"], "summary.json")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            s = json.load(f)
        marginal = p["values"][marginal_key]
        cov = marginal.get("cov", 0.0) if marginal.get("type") != "constant" else 0.0
        cv = s.get("relations", {}).get("control_variate_alpha_mean", {}).get("outputs", {})
        records.append({"dir": os.path.join(directory, p["dir"]), "cov": cov, "theta": p["values"][theta_key],
                        "n": s["n_done"], "outputs": s["outputs"], "cv": cv})
    return records


def read_h5_outputs(point_dir, names):
    import h5py

    with h5py.File(os.path.join(point_dir, "results.h5"), "r") as f:
        done = f["samples/status"][()] == 1
        index = f["samples/index"][()]
        return {n: dict(zip(index[done], f["outputs"][n][()][done])) for n in names if n in f["outputs"]}


def packing_positions(model):
    """Particle centres of a cached packing with the model's particle count (the theory needs the
    sample's geometry; every packing of one spec has the same statistics), from the model's
    cache_dir (relative to the working directory, as rdea reads it) or the repository's cache."""
    particles = model.get("particles", 0)
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for root in [model.get("cache_dir", "cache/packings"), os.path.join(repo, "cache", "packings")]:
        for path in sorted(glob.glob(os.path.join(root, "*.geo"))):
            with open(path) as f:
                lines = f.readline() and [f.readline() for _ in range(6)]
            try:
                n = int(lines[5])
            except (ValueError, IndexError):
                continue
            if n == particles:
                data = np.loadtxt(path, skiprows=7, max_rows=n, usecols=(0, 1, 2))
                return data
    return None


_GAMMA = {}


def averaging_gamma(xyz, theta):
    """Variance function of the particle mean: (1/n²) Σ_ij ρ(x_i − x_j) for the squared exponential
    kernel ρ = exp(−π |d|²/θ²) (Vanmarcke's local averaging over the sample's own points). Above 3,000
    particles the off-diagonal mean comes from a random subset of 2,000 (unbiased, ±1 %)."""
    n = len(xyz)
    if theta <= 0:
        return 1.0 / n
    key = (id(xyz), theta)
    if key not in _GAMMA:
        pts = xyz if n <= 3000 else xyz[np.random.default_rng(1).choice(n, 2000, replace=False)]
        m = len(pts)
        total = 0.0
        for start in range(0, m, 500):
            d2 = ((pts[start:start + 500, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
            total += np.exp(-math.pi * d2 / theta ** 2).sum()
        off = (total - m) / (m * (m - 1))
        _GAMMA[key] = 1.0 / n + (1.0 - 1.0 / n) * off
    return _GAMMA[key]


def theta_axis(thetas):
    """Place theta = 0 (independent values) one decade below and the largest one decade above the
    finite positive range, on a log axis."""
    finite = sorted(t for t in thetas if 0 < t < 1)
    lo, hi = finite[0] / 10 if finite else 1e-4, finite[-1] * 10 if finite else 1.0
    return lambda t: lo if t <= 0 else (hi if t >= 1 else t), lo, hi


def label_theta_axis(ax, place, lo, hi, thetas):
    ax.set_xscale("log")
    ticks = sorted(set(place(t) for t in thetas))
    ax.set_xticks(ticks)
    ax.set_xticklabels(["0" if t == lo else ("≫ sample" if t == hi else f"{t * 1000:g}") for t in ticks], fontsize=8)
    ax.set_xlabel("scale of fluctuation θ [mm]")
    ax.grid(alpha=0.3)


def cov_interval(c, n):
    """Approximate 95 % interval of a sample COV (normal theory: se ≈ c √((1 + 2c²)/(2(n − 1))))."""
    if n < 3:
        return (float("nan"), float("nan"))
    se = c * math.sqrt((1 + 2 * c * c) / (2 * (n - 1)))
    return (c - 1.96 * se, c + 1.96 * se)


def field_figures(directory, summary, out):
    recs = point_records(directory, summary)
    uniform = next((r for r in recs if r["cov"] == 0.0), None)
    field = [r for r in recs if r["cov"] > 0]
    if not field:
        return []
    u_ucs = uniform["outputs"]["ucs"]["mean"] if uniform else float("nan")
    u_e = uniform["outputs"]["young_modulus"]["mean"] if uniform else float("nan")
    covs = sorted(set(r["cov"] for r in field))
    thetas = sorted(set(r["theta"] for r in field))
    place, lo, hi = theta_axis(thetas)
    files = []
    colours = plt.cm.viridis(np.linspace(0, 0.85, len(covs)))

    def estimate(r, name):
        cv = r["cv"].get(name)
        if cv and cv.get("estimate") is not None and cv.get("ci"):
            return cv["estimate"], cv["ci"]
        o = r["outputs"][name]
        return o["mean"], o.get("moments", {}).get("mean_ci", [o["mean"], o["mean"]])

    # Mean UCS (control-variate estimate) / uniform UCS.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for name, ax, ref in [("ucs", axes[0], u_ucs), ("young_modulus", axes[1], u_e)]:
        for c, col in zip(covs, colours):
            rs = sorted((r for r in field if r["cov"] == c), key=lambda r: r["theta"])
            x = [place(r["theta"]) for r in rs]
            est = [estimate(r, name) for r in rs]
            y = np.array([e[0] for e in est]) / ref
            err = np.array([[e[0] - e[1][0], e[1][1] - e[0]] for e in est]).T / ref
            ax.errorbar(x, y, yerr=err, fmt="o-", color=col, capsize=3, label=f"COV {c:g}")
        ax.axhline(1.0, color="k", lw=0.8, ls="--", label="uniform sample")
        label_theta_axis(ax, place, lo, hi, thetas)
        ax.set_ylabel(f"mean {'UCS' if name == 'ucs' else 'E'} / uniform sample's")
        ax.legend(fontsize=8)
    fig.suptitle("mean of the random-field samples relative to the uniform sample (95 % intervals, control variate)")
    files.append(save(fig, out, "sensitivity_mean_ratio"))

    # COV of UCS, E and the particle mean of alpha against the local-averaging prediction.
    import h5py

    with h5py.File(os.path.join(field[0]["dir"], "results.h5"), "r") as f:
        model = json.loads(f.attrs["study"]).get("model", {})
    xyz = packing_positions(model)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    dense = sorted(set([t for t in thetas if 0 < t < 1] + list(np.geomspace(lo, hi, 40)))) if xyz is not None else []
    for name, ax in zip(["ucs", "young_modulus", "alpha_mean"], axes):
        for c, col in zip(covs, colours):
            rs = sorted((r for r in field if r["cov"] == c), key=lambda r: r["theta"])
            x = [place(r["theta"]) for r in rs]
            y = [r["outputs"][name]["cov"] for r in rs]
            ci = [cov_interval(r["outputs"][name]["cov"], r["n"]) for r in rs]
            ax.errorbar(x, y, yerr=np.array([[v - a, b - v] for v, (a, b) in zip(y, ci)]).T, fmt="o", color=col,
                        capsize=3, label=f"COV {c:g}")
            if xyz is not None:
                g = [averaging_gamma(xyz, t if t < hi else 1e3) for t in dense]
                ax.plot(dense, [c * math.sqrt(v) for v in g], "-", color=col, lw=1, alpha=0.7)
        label_theta_axis(ax, place, lo, hi, thetas)
        ax.set_yscale("log")
        ax.set_ylabel(f"COV of {name}")
        ax.set_title({"ucs": "UCS", "young_modulus": "Young's modulus E", "alpha_mean": "particle mean of α"}[name])
    axes[0].legend(fontsize=8)
    fig.suptitle("scatter between realizations; lines: local averaging, COV_α √γ(θ) over the sample's particles")
    files.append(save(fig, out, "sensitivity_cov"))

    # Percentiles of UCS per COV.
    fig, axes = plt.subplots(1, len(covs), figsize=(3.6 * len(covs), 3.8), sharey=True)
    for ax, c, col in zip(np.atleast_1d(axes), covs, colours):
        rs = sorted((r for r in field if r["cov"] == c), key=lambda r: r["theta"])
        x = [place(r["theta"]) for r in rs]
        for level, ls in [("5", ":"), ("50", "-"), ("95", ":")]:
            ax.plot(x, [r["outputs"]["ucs"]["percentiles"][level] / 1e6 for r in rs], "o" + ls, color=col,
                    label=f"{level} %")
        ax.axhline(u_ucs / 1e6, color="k", lw=0.8, ls="--")
        label_theta_axis(ax, place, lo, hi, thetas)
        ax.set_title(f"COV {c:g}")
    np.atleast_1d(axes)[0].set_ylabel("UCS percentiles [MPa]")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    files.append(save(fig, out, "sensitivity_ucs_percentiles"))

    # Heat maps over COV x theta.
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    grid_ratio = np.full((len(covs), len(thetas)), np.nan)
    grid_cov = np.full((len(covs), len(thetas)), np.nan)
    for r in field:
        i, j = covs.index(r["cov"]), thetas.index(r["theta"])
        grid_ratio[i, j] = estimate(r, "ucs")[0] / u_ucs
        grid_cov[i, j] = r["outputs"]["ucs"]["cov"]
    for ax, grid, title in [(axes[0], grid_ratio, "mean UCS / uniform UCS"), (axes[1], grid_cov, "COV of UCS")]:
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="magma")
        for i in range(len(covs)):
            for j in range(len(thetas)):
                ax.text(j, i, f"{grid[i, j]:.3f}", ha="center", va="center", fontsize=7,
                        color="w" if grid[i, j] < np.nanmean(grid) else "k")
        ax.set_xticks(range(len(thetas)))
        ax.set_xticklabels(["0" if t == 0 else ("≫" if t >= 1 else f"{t * 1000:g}") for t in thetas])
        ax.set_yticks(range(len(covs)))
        ax.set_yticklabels([f"{c:g}" for c in covs])
        ax.set_xlabel("θ [mm]")
        ax.set_ylabel("COV of α")
        ax.set_title(title)
        fig.colorbar(im, ax=ax)
    files.append(save(fig, out, "sensitivity_heatmaps"))

    write_field_tables(out, field, uniform, covs, thetas, u_ucs, u_e, estimate, xyz)
    return files


def theta_label(theta):
    """θ in mm for a table; 0 is independent particle values, ≥ 1 m one α per realization."""
    return "0" if theta == 0 else (f"{theta:g} m" if theta >= 1 else f"{theta * 1000:g}")


def paired(a, b):
    """Mean difference b − a over common realization indices: paired and unpaired 95 % half-widths."""
    keys = sorted(set(a) & set(b))
    if len(keys) < 3:
        return None
    d = np.array([b[k] - a[k] for k in keys])
    xa, xb = np.array([a[k] for k in keys]), np.array([b[k] for k in keys])
    n = len(keys)
    half_p = t975(n - 1) * d.std(ddof=1) / math.sqrt(n)
    half_u = t975(2 * n - 2) * math.sqrt(xa.var(ddof=1) / n + xb.var(ddof=1) / n)
    return d.mean(), half_p, half_u, n, np.corrcoef(xa, xb)[0, 1]


def write_field_tables(out, field, uniform, covs, thetas, u_ucs, u_e, estimate, xyz):
    lines = ["## Field sweep: every point", "",
             f"Uniform sample: UCS {u_ucs / 1e6:.3f} MPa, E {u_e / 1e9:.4f} GPa.", "",
             "| COV | θ [mm] | n | mean UCS [MPa] (95 %, control variate) | plain 95 % | gain | mean UCS / uniform | "
             "COV(UCS) | UCS 5/50/95 % [MPa] | mean E [GPa] (95 %) | COV(E) | mean strain at UCS [%] | COV(ᾱ) | "
             "averaging COV(ᾱ) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(field, key=lambda r: (r["cov"], r["theta"])):
        ucs, ucs_ci = estimate(r, "ucs")
        e, e_ci = estimate(r, "young_modulus")
        s, _ = estimate(r, "strain_at_ucs")
        o = r["outputs"]
        plain = o["ucs"].get("moments", {}).get("mean_ci", [float("nan")] * 2)
        gain = r["cv"].get("ucs", {}).get("variance_reduction")
        theory = (r["cov"] * math.sqrt(averaging_gamma(xyz, r["theta"] if r["theta"] < 1 else 1e3))
                  if xyz is not None else float("nan"))
        p = o["ucs"]["percentiles"]
        theta = theta_label(r["theta"])
        lines.append(
            f"| {r['cov']:g} | {theta} | {r['n']} | {ucs / 1e6:.3f} ({ucs_ci[0] / 1e6:.3f}–{ucs_ci[1] / 1e6:.3f}) | "
            f"{plain[0] / 1e6:.3f}–{plain[1] / 1e6:.3f} | {gain:.1f} | {ucs / u_ucs:.3f} | {o['ucs']['cov']:.4f} | "
            f"{p['5'] / 1e6:.2f} / {p['50'] / 1e6:.2f} / {p['95'] / 1e6:.2f} | {e / 1e9:.4f} "
            f"({e_ci[0] / 1e9:.4f}–{e_ci[1] / 1e9:.4f}) | {o['young_modulus']['cov']:.4f} | {100 * s:.3f} | "
            f"{o['alpha_mean']['cov']:.4f} | {theory:.4f} |" if gain is not None else
            f"| {r['cov']:g} | {theta} | {r['n']} | {ucs / 1e6:.3f} | | | {ucs / u_ucs:.3f} | {o['ucs']['cov']:.4f} | | | | | | |")
    lines += ["", "## Young's modulus and strain at UCS: spread per point", "",
              "| COV | θ [mm] | n | E 5 / 50 / 95 % [GPa] | COV(E) | strain at UCS 5 / 50 / 95 % [%] | COV(strain at UCS) |",
              "|---|---|---|---|---|---|---|"]
    for r in sorted(field, key=lambda r: (r["cov"], r["theta"])):
        e, st = r["outputs"]["young_modulus"], r["outputs"]["strain_at_ucs"]
        pe, ps = e["percentiles"], st["percentiles"]
        theta = theta_label(r["theta"])
        lines.append(f"| {r['cov']:g} | {theta} | {r['n']} | {pe['5'] / 1e9:.4f} / {pe['50'] / 1e9:.4f} / {pe['95'] / 1e9:.4f} | "
                     f"{e['cov']:.4f} | {100 * ps['5']:.3f} / {100 * ps['50']:.3f} / {100 * ps['95']:.3f} | {st['cov']:.4f} |")
    # Common random numbers: neighbouring points share realization k's germ.
    lines += ["", "## Common random numbers: differences between neighbouring points", "",
              "| from | to | n pairs | corr | Δ mean UCS [MPa] | paired 95 % ± | unpaired 95 % ± | sharper by |",
              "|---|---|---|---|---|---|---|---|"]
    by_key = {(r["cov"], r["theta"]): r for r in field}
    cache = {}

    def ucs_of(r):
        if r["dir"] not in cache:
            cache[r["dir"]] = read_h5_outputs(r["dir"], ["ucs"])["ucs"]
        return cache[r["dir"]]

    def pair_row(key_a, key_b, label_from, label_to):
        if key_a in by_key and key_b in by_key:
            res = paired(ucs_of(by_key[key_a]), ucs_of(by_key[key_b]))
            if res:
                d, hp, hu, n, rho = res
                lines.append(f"| {label_from} | {label_to} | {n} | {rho:.2f} | {d / 1e6:+.3f} | "
                             f"{hp / 1e6:.3f} | {hu / 1e6:.3f} | {hu / hp:.1f} × |")

    for c in covs:  # neighbouring θ at one COV, then neighbouring COV at one θ
        for a, b in zip(thetas, thetas[1:]):
            pair_row((c, a), (c, b), f"COV {c:g}, θ {a * 1000:g}", f"θ {b * 1000:g}")
    for t in thetas:
        for a, b in zip(covs, covs[1:]):
            pair_row((a, t), (b, t), f"θ {t * 1000:g}, COV {a:g}", f"COV {b:g}")
    with open(os.path.join(out, "sensitivity_tables.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


# ---------------------------------------------------------------- Sobol' indices


def has_sobol(summary):
    return any("sobol_indices" in o for o in summary.get("outputs", {}).values())


def sobol_figures(directory, summary, out, noise_dir=None):
    outputs = [n for n, o in summary["outputs"].items() if "sobol_indices" in o and "first_order" in o["sobol_indices"]]
    wanted = [n for n in ["ucs", "young_modulus", "strain_at_ucs", "onset_strain"] if n in outputs] or outputs
    noise = noise_variances(noise_dir) if noise_dir else {}
    fig, axes = plt.subplots(1, len(wanted), figsize=(4.2 * len(wanted), 4), sharey=True)
    lines = ["## Sobol' indices (95 % bootstrap intervals)", ""]
    for ax, name in zip(np.atleast_1d(axes), wanted):
        si = summary["outputs"][name]["sobol_indices"]
        params = list(si["first_order"])
        x = np.arange(len(params))
        for k, (kind, colour) in enumerate([("first_order", "#4c72b0"), ("total", "#dd8452")]):
            est = np.array([si[kind][p]["estimate"] for p in params])
            ci = np.array([si[kind][p].get("ci", [e, e]) for p, e in zip(params, est)])
            ax.bar(x + (k - 0.5) * 0.38, est, 0.38, color=colour, label="first order S" if k == 0 else "total S_T",
                   yerr=np.array([est - ci[:, 0], ci[:, 1] - est]), capsize=3)
        var = summary["outputs"][name]["std"] ** 2
        if name in noise:
            for which, ls in [("round-off", "--"), ("packing", ":")]:
                if which in noise[name]:
                    ax.axhline(noise[name][which] / var, color="k", ls=ls, lw=1,
                               label=f"{which} noise / Var" if name == wanted[0] else None)
        ax.set_xticks(x)
        ax.set_xticklabels(params)
        ax.set_title(name)
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3, axis="y")
        lines += [f"### {name} (mean {summary['outputs'][name]['mean']:.5g}, COV {summary['outputs'][name]['cov']:.4f})",
                  "", "| parameter | S (95 %) | S_T (95 %) |", "|---|---|---|"]
        for p in params:
            f, t = si["first_order"][p], si["total"][p]
            fci, tci = f.get("ci", [math.nan] * 2), t.get("ci", [math.nan] * 2)
            lines.append(f"| {p} | {f['estimate']:.3f} ({fci[0]:.3f}–{fci[1]:.3f}) | "
                         f"{t['estimate']:.3f} ({tci[0]:.3f}–{tci[1]:.3f}) |")
        if name in noise:
            lines.append("")
            lines.append("Noise at the base point / this output's variance: " + ", ".join(
                f"{k} {v / var:.4f}" for k, v in noise[name].items()))
        lines.append("")
    np.atleast_1d(axes)[0].set_ylabel("Sobol' index")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle("micro-parameter sensitivity of the uniform sample (bars: 95 % bootstrap intervals)")
    files = [save(fig, out, "sensitivity_sobol")]
    with open(os.path.join(out, "sensitivity_tables.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return files


def noise_variances(noise_dir):
    """Variances of each output over the round-off points (packing seed 1) and the packing points
    of studies/sensitivity_micro_noise.json."""
    with open(os.path.join(noise_dir, "summary.json")) as f:
        s = json.load(f)
    groups = {"round-off": [], "packing": []}
    for p in s["sweep"]["points"]:
        seed = p["values"].get("/model/packing_seed", 1)
        groups["round-off" if seed == 1 else "packing"].append(p)
    result = {}
    for which, pts in groups.items():
        values = {}
        for p in pts:
            for name, o in p.get("outputs", {}).items():
                values.setdefault(name, []).append(o["mean"])
        for name, v in values.items():
            if len(v) >= 2:
                result.setdefault(name, {})[which] = float(np.var(v, ddof=1))
    return result


def main(directory, noise_dir=None):
    out = os.path.join(directory, "figures")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    files = []
    if is_field_sweep(summary):
        files = field_figures(directory, summary, out)
    elif has_sobol(summary):
        if noise_dir is None:
            guess = os.path.join(os.path.dirname(os.path.abspath(directory)), os.path.basename(directory) + "_noise")
            noise_dir = guess if os.path.exists(os.path.join(guess, "summary.json")) else None
        files = sobol_figures(directory, summary, out, noise_dir)
    print(f"plot_sensitivity: {len(files)} files in {out}")
    return files


if __name__ == "__main__":
    args = sys.argv[1:]
    if not args or len(args) not in (1, 3) or (len(args) == 3 and args[1] != "--noise"):
        sys.exit(__doc__)
    main(args[0], args[2] if len(args) == 3 else None)
