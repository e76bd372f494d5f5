"""A model written in Python under rdea's engine: Hoek–Brown peak strength of a rock whose intact
strength σ_ci and m_i are uncertain, sampled by rdea's Latin hypercube, journaled, resumable, with
rdea's statistics — here the share of samples weaker than a design stress, checked against
plain NumPy on the same inputs.

    /usr/bin/python3 examples/python/python_model.py [--samples 20000] [--out out/examples/python_model]
"""
import argparse

import numpy as np

import rdea

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--samples", type=int, default=20000)
parser.add_argument("--out", default="out/examples/python_model")
args = parser.parse_args()


def hoek_brown(x, fields, sample):
    """σ1 = σ3 + σ_ci (m_i σ3/σ_ci + 1)^0.5 at the model's confinement σ3 [Pa]."""
    s3 = sample.params["sigma3"]
    return {"sigma1": s3 + x["sigma_ci"] * np.sqrt(x["m_i"] * s3 / x["sigma_ci"] + 1.0)}


rdea.register_model("example.hoek_brown", hoek_brown, [("sigma1", "Pa", "peak axial stress")],
                    params={"sigma3": {"type": "number", "default": 5e6, "unit": "Pa", "min": 0.0}},
                    summary="Hoek–Brown intact-rock peak strength")

r = rdea.Study({
    "name": "hoek-brown strength",
    "seed": 2026,
    "sampler": {"type": "lhs", "samples": args.samples},
    "parameters": {"sigma_ci": {"type": "lognormal", "mean": 150e6, "cov": 0.25},
                   "m_i": {"type": "normal", "mean": 28.0, "std": 3.0}},
    "model": {"type": "example.hoek_brown", "sigma3": 10e6},
    "statistics": [{"type": "moments"}, {"type": "percentiles", "levels": [1, 5, 50]}],
    "output": {"dir": args.out, "figures": False},
}).run(progress=None, figures=False)

design_stress = 250e6
p = np.mean(r.outputs["sigma1"] < design_stress)
s = r.statistics["sigma1"]
print(f"{r.n_done} samples: mean σ1 {s['mean'] / 1e6:.1f} MPa, COV {s['cov']:.3f}, "
      f"1st percentile {s['percentiles']['1'] / 1e6:.1f} MPa; P(σ1 < 250 MPa) = {p:.4f}")
x = r.inputs
direct = 10e6 + x["sigma_ci"] * np.sqrt(x["m_i"] * 10e6 / x["sigma_ci"] + 1.0)
assert np.array_equal(direct, r.outputs["sigma1"]), "the engine's outputs are the function's"
