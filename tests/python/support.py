"""What the Python tests share: the rdea CLI of this build, scratch directories, small studies."""
import json
import os
import pathlib
import subprocess
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("RDEA_EXE", str(ROOT / "build/release/apps/rdea"))


def scratch(name):
    """A fresh directory under the build's test tmp (or the system's)."""
    base = pathlib.Path(os.environ.get("RDEA_TEST_TMP", tempfile.gettempdir())) / "python"
    base.mkdir(parents=True, exist_ok=True)
    return pathlib.Path(tempfile.mkdtemp(prefix=name + "_", dir=base))


def cli(*args, check=True):
    return subprocess.run([CLI, *map(str, args)], check=check, capture_output=True, text=True, cwd=ROOT)


def write_study(document, directory, name="study.json"):
    path = pathlib.Path(directory) / name
    path.write_text(json.dumps(document, indent=1))
    return path


def linear_study(samples=200, out="out/unused", sampler="lhs"):
    """analytic.linear over two parameters, with its series output."""
    return {
        "name": "linear",
        "seed": 7,
        "sampler": {"type": sampler, "samples": samples},
        "parameters": {"x1": {"type": "normal", "mean": 1.0, "std": 0.5},
                       "x2": {"type": "uniform", "lower": -1.0, "upper": 3.0}},
        "model": {"type": "analytic.linear", "intercept": 2.0, "coefficients": {"x1": 3.0, "x2": -1.5}},
        "statistics": [{"type": "moments"}, {"type": "percentiles", "levels": [5, 50, 95]}],
        "output": {"dir": str(out), "figures": False},
    }


def small_ucs_study(out="out/unused", samples=3):
    """studies/quick.json's plain part on 300 particles (porosity 0.45): a DEM study that runs in seconds."""
    quick = json.loads((ROOT / "studies/quick.json").read_text())
    quick.pop("sweep")
    quick["model"]["particles"] = 300
    quick["model"]["porosity"] = 0.45  # 300 spheres do not pack at 0.42
    quick["model"].pop("damage_zone_bounds")
    quick["sampler"]["samples"] = samples
    quick["output"] = {"dir": str(out), "figures": False}
    quick["execution"] = {"samples_at_once": 1}
    return quick


def same_bits(a, b):
    """Arrays equal bit for bit (NaN where NaN)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.view(np.uint64).tolist() == b.view(np.uint64).tolist()
