#!/usr/bin/python3
"""What a model written in Python costs per sample under rdea's engine, and what threads give it.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_model_overhead.py [--samples 100000] [--reps 3]

Rows (medians of --reps runs, journal and results.h5 included, figures off):
  - analytic.linear (C++): the engine's own per-sample cost, through the same Python call;
  - a Python model returning one number (threads 1 and 2): the Python call's overhead;
  - a Python model holding the GIL for ~1 ms of pure-Python work (threads 1, 2);
  - a Python model spending ~1 ms in NumPy with the GIL released (threads 1, 2).
Prints a Markdown table (docs/python.md).
"""
import argparse
import statistics
import tempfile
import time

import numpy as np

import rdea

parser = argparse.ArgumentParser()
parser.add_argument("--samples", type=int, default=100_000)
parser.add_argument("--heavy-samples", type=int, default=2000)
parser.add_argument("--reps", type=int, default=3)
args = parser.parse_args()


def trivial(x, fields, sample):
    return {"y": x["a"]}


def python_loop(x, fields, sample):
    s = 0.0
    for i in range(20_000):  # ~1 ms of bytecode, GIL held
        s += i * x["a"]
    return {"y": s}


M = np.random.default_rng(0).standard_normal((20_000,))


def numpy_work(x, fields, sample):
    return {"y": float(np.sort(M * x["a"])[0])}  # ~1 ms in C; NumPy's sort releases the GIL


for name, f in [("bench.trivial", trivial), ("bench.python_loop", python_loop), ("bench.numpy", numpy_work)]:
    rdea.register_model(name, f, ["y"])


def timed(model, samples, threads):
    doc = {"name": "overhead", "seed": 1, "sampler": {"type": "mc", "samples": samples},
           "parameters": {"a": {"type": "uniform", "lower": 0.0, "upper": 1.0}}, "model": model,
           "execution": {"threads": threads}, "output": {"dir": "", "figures": False}}
    walls = []
    for _ in range(args.reps):
        with tempfile.TemporaryDirectory() as d:
            doc["output"]["dir"] = d
            study = rdea.Study(doc)
            t = time.perf_counter()
            r = study.run(progress=None, figures=False)
            walls.append(time.perf_counter() - t)
            assert r.n_done == samples
    return statistics.median(walls)


rows = [
    ("analytic.linear (C++)", {"type": "analytic.linear", "coefficients": {"a": 1.0}}, args.samples, 1),
    ("Python, returns x (GIL held)", {"type": "bench.trivial"}, args.samples, 1),
    ("Python, returns x (GIL held)", {"type": "bench.trivial"}, args.samples, 2),
    ("Python, ~1 ms pure-Python loop", {"type": "bench.python_loop"}, args.heavy_samples, 1),
    ("Python, ~1 ms pure-Python loop", {"type": "bench.python_loop"}, args.heavy_samples, 2),
    ("Python, ~1 ms NumPy (GIL released)", {"type": "bench.numpy"}, args.heavy_samples, 1),
    ("Python, ~1 ms NumPy (GIL released)", {"type": "bench.numpy"}, args.heavy_samples, 2),
]
print("| model | samples | threads | wall [s] | per sample [µs] |")
print("|---|---|---|---|---|")
for label, model, n, threads in rows:
    wall = timed(model, n, threads)
    print(f"| {label} | {n} | {threads} | {wall:.3f} | {1e6 * wall / n:.1f} |", flush=True)
