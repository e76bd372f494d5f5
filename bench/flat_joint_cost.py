#!/usr/bin/python3
"""The flat joint's cost against the parallel bond's per bonded contact (docs/accuracy-cost.md
"Flat joint: elements and cost"): rdea_dem_bench for the parallel bond and the flat joint at each
element layout, ROUNDS rounds one after another (so that load from other work on this shared
machine falls on every configuration alike), and the median of each configuration's rounds.
With --base BIN, the parallel bond (and the flat joint at 2 x 4) of another build too, alternating
with this one's in every round (the A/B of "the parallel bond's step time unchanged").
With --versus, each flat-joint run times a parallel-bond scene of the same packing in alternation
with its own (rdea_dem_bench --versus-parallel 1: --reps pairs of --steps each, so that both see the
same load of this shared machine) and the table gives the median over the rounds of each run's
median ratio, with the runs' range; --base BIN (a bench built with --versus-parallel) alternates with
this build in every round.
Usage: /usr/bin/python3 bench/flat_joint_cost.py [--bench build/release/bench/rdea_dem_bench]
         [--base BIN] [--rounds 3] [--layouts 1x3,1x4,2x4,2x8] [--threads 1,2] [--particles 5000]
         [--steps 200] [--reps 5] [--versus [--phases failing]]
"""
import argparse
import statistics
import subprocess

ap = argparse.ArgumentParser()
ap.add_argument("--bench", default="build/release/bench/rdea_dem_bench")
ap.add_argument("--base")
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--layouts", default="1x3,1x4,2x4,2x8")
ap.add_argument("--threads", default="1,2")
ap.add_argument("--particles", default="5000")
ap.add_argument("--steps", default="200")
ap.add_argument("--reps", default="5")
ap.add_argument("--versus", action="store_true")
ap.add_argument("--phases", default="intact,failing")
a = ap.parse_args()


def versus():
    """Each layout's flat joint against the parallel bond in one process, alternating (see above)."""
    builds = [("this", a.bench)] + ([("base", a.base)] if a.base else [])
    ratios = {}
    for _ in range(a.rounds):
        for layout in a.layouts.split(","):
            for build, binary in builds:
                cmd = ["nice", "-n", "10", binary, "--particles", a.particles, "--threads", a.threads, "--steps",
                       a.steps, "--reps", a.reps, "--phases", a.phases, "--bond-model", "flat_joint", "--fj-elements",
                       layout, "--versus-parallel", "1"]
                out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
                for line in out.splitlines():
                    cells = [c.strip() for c in line.strip().strip("|").split("|")]
                    if len(cells) >= 7 and ": ratio" in cells[1]:
                        phase = cells[1].split(":")[0]
                        ratios.setdefault((layout, build, phase, int(cells[2])), []).append(
                            float(cells[6].split()[0]))
    print("| flat joint | build | phase | threads | × parallel per bonded contact (median of rounds) | rounds' range | rounds |")
    print("|---|---|---|---|---|---|---|")
    for (layout, build, phase, threads), v in sorted(ratios.items(), key=lambda kv: (kv[0][2], kv[0][3], kv[0][0], kv[0][1])):
        print(f"| {layout} | {build} | {phase} | {threads} | {statistics.median(v):.2f} | {min(v):.2f}-{max(v):.2f} | {len(v)} |")


if a.versus:
    versus()
    raise SystemExit(0)


def run(binary, extra):
    cmd = ["nice", "-n", "10", binary, "--particles", a.particles, "--threads", a.threads, "--steps", a.steps,
           "--reps", a.reps] + extra
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    rows = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 12 or not cells[0].isdigit():
            continue
        # phase, threads -> (ns per bond update, ms per step, bond-phase ms)
        rows[(cells[1], int(cells[2]))] = (float(cells[6]), float(cells[5]), float(cells[8]))
    return rows


configs = [("parallel", "this", a.bench, [])]
if a.base:
    configs.append(("parallel", "base", a.base, []))
for layout in a.layouts.split(","):
    configs.append((f"flat joint {layout}", "this", a.bench, ["--bond-model", "flat_joint", "--fj-elements", layout]))
    if a.base and layout == "2x4":  # the base build's bench knows no --fj-elements: its 2 x 4
        configs.append((f"flat joint {layout}", "base", a.base, ["--bond-model", "flat_joint"]))

samples = {}
for r in range(a.rounds):
    for name, build, binary, extra in configs:
        for key, value in run(binary, extra).items():
            samples.setdefault((name, build) + key, []).append(value)

print(f"| bond | build | phase | threads | ns per bonded contact per step | × parallel (same build, phase, threads) "
      f"| ms/step | bond phase ms | rounds |")
print("|---|---|---|---|---|---|---|---|---|")
med = {k: [statistics.median(x[i] for x in v) for i in range(3)] for k, v in samples.items()}
for (name, build, phase, threads), (ns, ms, bond_ms) in sorted(med.items(), key=lambda kv: (kv[0][2], kv[0][3], kv[0][1], kv[0][0])):
    ref = med.get(("parallel", build, phase, threads))
    ratio = f"{ns / ref[0]:.2f}" if ref else "-"
    print(f"| {name} | {build} | {phase} | {threads} | {ns:.1f} | {ratio} | {ms:.3f} | {bond_ms:.3f} | "
          f"{len(samples[(name, build, phase, threads)])} |")
