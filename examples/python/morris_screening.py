"""Morris screening of rdea's DEM: a Morris design (SALib's, where SALib is installed; otherwise the
same one-at-a-time trajectories built here, Morris 1991) run through rdea as one zip sweep, and the
elementary effects μ*, σ of the UCS and Young's modulus over four micro-parameters.

    /usr/bin/python3 examples/python/morris_screening.py [--particles 300] [--trajectories 3]

SALib is not packaged in Debian 12 (pip install SALib to use its sampler and analyzer); the design
built here has the same structure: r trajectories of k + 1 points on a p-level grid, one factor
moved by Δ = p / (2(p − 1)) per step.
"""
import argparse
import sys

import numpy as np

import rdea

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--particles", type=int, default=300)
parser.add_argument("--trajectories", type=int, default=3)
parser.add_argument("--out", default="out/examples/morris")
args = parser.parse_args()

factors = {  # JSON pointer: (lower, upper)
    "/model/young_modulus": (2.0e9, 4.0e9),
    "/model/bond_strength": (8e6, 18e6),
    "/model/tan_phi": (0.3, 1.0),
    "/model/friction": (0.3, 0.9),
}
names, bounds = list(factors), np.array(list(factors.values()))
k, levels = len(names), 4

try:
    from SALib.sample import morris as salib_sample
    problem = {"num_vars": k, "names": names, "bounds": bounds.tolist()}
    X = salib_sample.sample(problem, args.trajectories, num_levels=levels, seed=1)
    source = "SALib"
except ImportError:
    def trajectories(r, rng):
        delta = levels / (2 * (levels - 1))
        grid = np.arange(levels // 2) / (levels - 1)  # starts from which +Δ stays in [0, 1]
        out = []
        for _ in range(r):
            x = rng.choice(grid, size=k)
            flip = rng.random(k) < 0.5  # start high and step down for these factors
            x = np.where(flip, x + delta, x)
            points = [x.copy()]
            for i in rng.permutation(k):
                x[i] += -delta if flip[i] else delta
                points.append(x.copy())
            out.extend(points)
        return np.array(out)
    unit = trajectories(args.trajectories, np.random.default_rng(1))
    X = bounds[:, 0] + unit * (bounds[:, 1] - bounds[:, 0])
    source = "built here (SALib not installed)"

study = {
    "name": "morris screening of dem.ucs",
    "seed": 1,
    "sampler": {"type": "mc", "samples": 1},
    "model": {"type": "dem.ucs", "particles": args.particles, "porosity": 0.45},
    "sweep": {"design": "zip", "parameters": {p: X[:, j].tolist() for j, p in enumerate(names)}},
    "output": {"dir": args.out, "figures": False},
}
r = rdea.Study(study).run(progress=None, figures=False)
Y = {o: np.array([point.outputs[o][0] for point in r.points]) for o in ("ucs", "young_modulus")}

print(f"Morris design ({source}): {args.trajectories} trajectories x {k + 1} points = {len(X)} DEM runs")
mu_star = {}
for output, y in Y.items():
    scaled = (X - bounds[:, 0]) / (bounds[:, 1] - bounds[:, 0])
    effects = [[] for _ in range(k)]
    for t in range(args.trajectories):
        rows = slice(t * (k + 1), (t + 1) * (k + 1))
        xs, ys = scaled[rows], y[rows]
        for s in range(k):
            step = xs[s + 1] - xs[s]
            i = int(np.argmax(np.abs(step)))
            effects[i].append((ys[s + 1] - ys[s]) / step[i])
    effects = np.array(effects)
    mu_star[output] = np.abs(effects).mean(axis=1)
    print(f"\n{output}: elementary effects per unit range [{r.points[0].units.get(output, '')}]")
    for i, name in enumerate(names):
        print(f"  {name:24s} mu* {mu_star[output][i]:10.4g}   sigma {effects[i].std(ddof=1):10.4g}")

# What the physics says: E is set by the particles' modulus, the UCS by the bond's strength.
ok = np.argmax(mu_star["young_modulus"]) == 0 and np.argmax(mu_star["ucs"]) in (1, 2)
sys.exit(0 if ok else 1)
