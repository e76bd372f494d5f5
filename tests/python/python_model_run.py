"""Runs (or with --resume continues) 10⁵ samples of a Python model into DIR: the kill/resume test's child."""
import sys

import numpy as np

import rdea


def strength(x, fields, sample):
    s3, sci = x["sigma3"], x["sigma_ci"]
    return {"sigma1": s3 + sci * np.sqrt(16.0 * s3 / sci + 1.0)}


rdea.register_model("test.hoek_brown_child", strength, {"sigma1": "Pa"})
out, resume = sys.argv[1], "--resume" in sys.argv
doc = {"name": "hb100k", "seed": 11, "sampler": {"type": "mc", "samples": 100_000},
       "parameters": {"sigma3": {"type": "uniform", "lower": 0.0, "upper": 20e6},
                      "sigma_ci": {"type": "normal", "mean": 100e6, "std": 10e6}},
       "model": {"type": "test.hoek_brown_child"}, "execution": {"samples_at_once": 1},
       "output": {"dir": out, "figures": False}}
r = rdea.Study(doc).run(resume=resume, progress=None)
print(r.n_done, r.outputs["sigma1"].mean())
