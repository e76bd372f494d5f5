#!/usr/bin/python3
"""Throws generated bad and extreme inputs at `rdea validate` and `rdea run` and fails on any crash,
hang, unbounded allocation or a run that exits 0 with a non-finite output.

Usage: /usr/bin/python3 scripts/probe.py [RDEA] [--cases N] [--seed S] [--keep DIR]
RDEA defaults to build/release/apps/rdea. Each case runs under a wall-clock timeout and an address
space limit (RLIMIT_AS 4 GiB): a timeout, a signal, an exit code other than 0/2 from validate
(1 is allowed only for run's I/O errors), or a run whose exit is 0 with a non-finite mean or std in
its summary is a failure. The cases:
- hand-written: deep nesting, odd files (/dev/zero, a directory, empty, binary, non-UTF-8), huge
  and tiny numbers, wrong types, implausible geometry (radii 1e150, porosity 0.999, aspect 1e-9,
  strain_step 1e-12), huge designs;
- mutations of every shipped study (studies/**/*.json): one number, string, list or object at a
  time replaced by an extreme or wrongly typed value (0, -1, 1e308, -1e308, 5e-324, 2**63, "x",
  [], {}, null, true), N drawn with a fixed seed;
- runs: the cheap shipped studies (analytic, bar) mutated the same way and run with 3 samples.
Prints one line per failure and a summary; exit 1 if anything failed. docs/reliability.md.
"""
import argparse
import copy
import json
import math
import os
import random
import resource
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTREMES = [0, -1, 1e308, -1e308, 5e-324, 2**63, "x", [], {}, None, True]
TIMEOUT_S = 60


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


def call(rdea, args, cwd):
    try:
        p = subprocess.run([rdea] + args, cwd=cwd, capture_output=True, timeout=TIMEOUT_S, preexec_fn=limit_memory)
    except subprocess.TimeoutExpired:
        return None, b"timeout"
    return p.returncode, p.stderr[-400:] + p.stdout[-200:]


def leaves(value, path=""):
    """(JSON pointer, value) of every node below the root."""
    if isinstance(value, dict):
        for k, v in value.items():
            p = path + "/" + k.replace("~", "~0").replace("/", "~1")
            yield p, v
            yield from leaves(v, p)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            p = f"{path}/{i}"
            yield p, v
            yield from leaves(v, p)


def set_at(doc, pointer, value):
    parts = [p.replace("~1", "/").replace("~0", "~") for p in pointer.split("/")[1:]]
    node = doc
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def shipped_studies():
    out = []
    for base, _, files in os.walk(os.path.join(ROOT, "studies")):
        for f in sorted(files):
            if f.endswith(".json"):
                with open(os.path.join(base, f)) as fh:
                    out.append((os.path.relpath(os.path.join(base, f), ROOT), json.load(fh)))
    return sorted(out)


def handwritten(tmp):
    """(name, path of the study file) of the hand-written cases."""
    cases = []

    def write(name, data, mode="w"):
        path = os.path.join(tmp, name)
        with open(path, mode) as f:
            f.write(data)
        cases.append((name, path))

    write("deep_array.json", "[" * 100000 + "]" * 100000)
    write("deep_object.json", '{"a":' * 100000 + "1" + "}" * 100000)
    write("empty.json", "")
    write("binary.json", bytes(range(256)) * 40, "wb")
    write("non_utf8.json", b'{"name": "\xff\xfe\xfa", "model": {"type": "analytic.linear"}}', "wb")
    write("huge_number.json", json.dumps({"name": "x", "sampler": {"type": "mc", "samples": 10**30},
                                          "model": {"type": "analytic.linear"}}))
    write("nan_text.json", '{"name": "x", "seed": NaN, "model": {"type": "analytic.linear"}}')
    cases.append(("dev_zero", "/dev/zero"))
    cases.append(("directory", tmp))
    cases.append(("missing", os.path.join(tmp, "no_such_file.json")))
    ucs = {"name": "u", "sampler": {"type": "mc", "samples": 1}, "model": {"type": "dem.ucs", "particles": 50}}
    for key, value in [("radius_max", 1e150), ("radius_min", 1e150), ("porosity", 0.999), ("aspect", 1e-9),
                       ("strain_step", 1e-12), ("particles", 2e9), ("time_step", 1e-30), ("max_strain", 1e300),
                       ("bond_gap", 1e300), ("young_modulus", 1e-300), ("density", 1e308)]:
        d = copy.deepcopy(ucs)
        d["model"][key] = value
        write(f"ucs_{key}.json", json.dumps(d))
    for t in ["dem.tension", "dem.triaxial"]:
        for key, value in [("confining_stress", 1e300), ("end_trim", 1e300), ("grip_band", 1e-300),
                           ("servo_gain", 1e-300), ("settle_tolerance", 1e-300)]:
            d = copy.deepcopy(ucs)
            d["model"]["type"] = t
            d["model"][key] = value
            write(f"{t}_{key}.json", json.dumps(d))
    sweep = {"name": "s", "model": {"type": "analytic.linear"},
             "sweep": {"parameters": {"/model/intercept": list(range(1000)), "/seed": list(range(1000))}}}
    write("huge_sweep.json", json.dumps(sweep))
    field = {"name": "f", "fields": {"a": {"kernel": {"type": "squared_exponential", "theta": 1e-9},
                                           "marginal": {"type": "normal", "mean": 0, "std": 1}}},
             "model": {"type": "fields.probe", "lower": [0, 0, 0], "upper": [1, 1, 1], "n": [100000, 100000, 100000]}}
    write("huge_probe.json", json.dumps(field))
    return cases


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rdea", nargs="?", default=os.path.join(ROOT, "build/release/apps/rdea"))
    ap.add_argument("--cases", type=int, default=300, help="mutations of the shipped studies to validate")
    ap.add_argument("--runs", type=int, default=60, help="mutations of the cheap studies to run")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", help="keep the work directory here")
    a = ap.parse_args()
    rdea = os.path.abspath(a.rdea)
    tmp = a.keep or tempfile.mkdtemp(prefix="rdea-probe-")
    os.makedirs(tmp, exist_ok=True)
    # Studies name cache/packings relative to the working directory: share the checkout's packings
    # (generating a paper-size one takes ~20 s); a mutated cache_dir lands in the work directory.
    cache = os.path.join(ROOT, "cache")
    if os.path.isdir(cache) and not os.path.exists(os.path.join(tmp, "cache")):
        os.symlink(cache, os.path.join(tmp, "cache"))
    rng = random.Random(a.seed)
    failures, counts = [], {"validate": 0, "run": 0}

    def check_validate(name, path):
        counts["validate"] += 1
        code, out = call(rdea, ["validate", path], tmp)
        if code not in (0, 2):
            failures.append(f"validate {name}: exit {code}: {out.decode(errors='replace')[-300:]}")
        return code

    for name, path in handwritten(tmp):
        check_validate(name, path)

    studies = shipped_studies()
    mutations = []
    for rel, doc in studies:
        for pointer, _ in leaves(doc):
            if pointer.startswith("/output") or pointer.startswith("/description"):
                continue
            for value in EXTREMES:
                mutations.append((rel, doc, pointer, value))
    for rel, doc, pointer, value in rng.sample(mutations, min(a.cases, len(mutations))):
        d = copy.deepcopy(doc)
        set_at(d, pointer, value)
        d.setdefault("output", {})["dir"] = os.path.join(tmp, "out_v")
        path = os.path.join(tmp, "mutant.json")
        with open(path, "w") as f:
            json.dump(d, f)
        check_validate(f"{rel} {pointer} = {json.dumps(value)}", path)

    cheap = [(rel, doc) for rel, doc in studies if doc.get("model", {}).get("type") in ("analytic.linear", "analytic.ishigami", "bar.dynamic")]
    runs = []
    for rel, doc in cheap:
        for pointer, _ in leaves(doc):
            if pointer.startswith(("/output", "/description", "/execution", "/sampler")):
                continue
            for value in EXTREMES:
                runs.append((rel, doc, pointer, value))
    for k, (rel, doc, pointer, value) in enumerate(rng.sample(runs, min(a.runs, len(runs)))):
        d = copy.deepcopy(doc)
        set_at(d, pointer, value)
        d.pop("sweep", None)
        d.pop("convergence", None)
        d["sampler"] = {"type": "mc", "samples": 3}
        out = os.path.join(tmp, f"run_{k}")
        d["output"] = {"dir": out, "figures": False}
        path = os.path.join(tmp, f"run_{k}.json")
        with open(path, "w") as f:
            json.dump(d, f)
        counts["run"] += 1
        name = f"run {rel} {pointer} = {json.dumps(value)}"
        code, text = call(rdea, ["run", path, "--progress", "none"], tmp)
        if code not in (0, 1, 2, 3):
            failures.append(f"{name}: exit {code}: {text.decode(errors='replace')[-300:]}")
            continue
        if code == 0:
            try:
                with open(os.path.join(out, "summary.json")) as f:
                    summary = json.load(f)
            except (OSError, ValueError) as e:
                failures.append(f"{name}: exit 0 without a readable summary.json ({e})")
                continue
            for output, entry in summary.get("outputs", {}).items():
                for stat in ("mean", "std"):
                    v = entry.get(stat)
                    if entry.get("n", 0) > (1 if stat == "std" else 0) and not (isinstance(v, (int, float)) and math.isfinite(v)):
                        failures.append(f"{name}: exit 0 with {output}.{stat} = {v}")
    for f in failures:
        print("FAIL", f)
    print(f"probe: {counts['validate']} validate and {counts['run']} run cases, {len(failures)} failures")
    if not a.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
