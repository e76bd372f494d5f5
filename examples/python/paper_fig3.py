"""Notebook-style: the paper's Fig. 3 (histograms of the UCS and Young's modulus of the field's
realizations with normal fits, the uniform sample of traditional DEM marked) drawn from rdea.open,
your own way, in a dozen lines of NumPy and matplotlib.

    /usr/bin/python3 examples/python/paper_fig3.py [DIR]             # DIR: a finished quick study (out/quick)
    /usr/bin/python3 examples/python/paper_fig3.py --particles 300 --porosity 0.45 --samples 8   # runs a small one first

Writes DIR/fig3_from_python.png. The quick study is a zip sweep: point 0 the field's realizations,
point 1 the uniform sample.
"""
import argparse
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rdea  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("dir", nargs="?", default="out/quick")
parser.add_argument("--particles", type=int, help="run studies/quick.json at this size first (into DIR)")
parser.add_argument("--samples", type=int, default=24, help="realizations of that run")
parser.add_argument("--porosity", type=float, help="of that run's packing (under ~1,000 particles: 0.45)")
args = parser.parse_args()

if args.particles:  # run the quick study from Python, smaller
    changes = {"/model/particles": args.particles, "/sweep/parameters/~1sampler~1samples": [args.samples, 1]}
    if args.porosity:
        changes["/model/porosity"] = args.porosity
    study = rdea.load("studies/quick.json").with_values(changes)
    study.run(out=args.dir, progress=None, figures=False)

sweep = rdea.open(args.dir)
field, uniform = sweep[0], sweep[1]
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for ax, (name, scale, unit) in zip(axes, [("ucs", 1e6, "MPa"), ("young_modulus", 1e9, "GPa")]):
    x = field.outputs[name] / scale
    mean, std = x.mean(), x.std(ddof=1)
    ax.hist(x, bins=max(5, int(math.sqrt(len(x)))), density=True, color="0.8", edgecolor="0.4")
    grid = np.linspace(x.min() - std, x.max() + std, 200)
    ax.plot(grid, np.exp(-0.5 * ((grid - mean) / std) ** 2) / (std * math.sqrt(2 * math.pi)), "r",
            label=f"normal: mean {mean:.3g}, COV {std / mean:.3f}")
    u = uniform.outputs[name][0] / scale
    ax.axvline(u, color="k", ls="--", label=f"uniform sample {u:.3g}")
    ax.set_xlabel(f"{name} [{unit}]")
    ax.legend(fontsize=8)
axes[0].set_ylabel("density")
fig.suptitle(f"Fig. 3 from rdea.open: {field.n_done} realizations ({field.study['model']['particles']} particles)")
fig.tight_layout()
out = pathlib.Path(args.dir) / "fig3_from_python.png"
fig.savefig(out, dpi=110)
print(f"UCS {field.outputs['ucs'].mean() / 1e6:.3f} MPa (COV {field.statistics['ucs']['cov']:.3f}); "
      f"uniform sample {uniform.outputs['ucs'][0] / 1e6:.3f} MPa; wrote {out}")
