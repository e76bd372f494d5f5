"""Morris screening of rdea's DEM: the `morris` sampler's one-at-a-time trajectories over four
micro-parameters and the `morris` statistic's elementary effects μ*, σ of the UCS and Young's
modulus (docs/theory.md "Morris screening"), one rdea study run from Python.

    /usr/bin/python3 examples/python/morris_screening.py [--particles 300] [--trajectories 3]

r trajectories of k + 1 points on a 4-level grid of each parameter's range (its [0.5 %, 99.5 %]
quantiles), one parameter moved by Δ = 2/3 of that range per step: r (k + 1) DEM runs.
"""
import argparse
import sys

import rdea

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--particles", type=int, default=300)
parser.add_argument("--trajectories", type=int, default=3)
parser.add_argument("--out", default="out/examples/morris")
args = parser.parse_args()

factors = {  # parameter: (model key, lower, upper of a uniform law); an output's name is not a parameter's
    "E_particle": ("young_modulus", 2.0e9, 4.0e9),
    "bond_strength": ("bond_strength", 8e6, 18e6),
    "tan_phi": ("tan_phi", 0.3, 1.0),
    "friction": ("friction", 0.3, 0.9),
}
study = {
    "name": "morris screening of dem.ucs",
    "seed": 1,
    "parameters": {k: {"type": "uniform", "lower": lo, "upper": hi} for k, (_, lo, hi) in factors.items()},
    "sampler": {"type": "morris", "trajectories": args.trajectories},
    "model": {"type": "dem.ucs", "particles": args.particles, "porosity": 0.45,
              "from_parameters": {key: k for k, (key, _, _) in factors.items()}},
    "statistics": [{"type": "morris", "bootstrap": 200}],
    "output": {"dir": args.out, "figures": False},
}
r = rdea.Study(study).run(progress=None, figures=False)
print(f"Morris design: {args.trajectories} trajectories x {len(factors) + 1} points = {r.n_done} DEM runs")
ranking = {}
for output in ("ucs", "young_modulus"):
    m = r.statistics[output]["morris"]
    print(f"\n{output}: elementary effects per unit range [{r.statistics[output].get('unit', '')}]")
    for name in factors:
        e = m["inputs"][name]
        print(f"  {name:16s} mu* {e['mu_star']:10.4g}   sigma {e['sigma']:10.4g}")
    ranking[output] = m["ranking"]

# What the physics says: E is set by the particles' modulus, the UCS by the bond's strength.
ok = ranking["young_modulus"][0] == "E_particle" and ranking["ucs"][0] in ("bond_strength", "tan_phi")
sys.exit(0 if ok else 1)
