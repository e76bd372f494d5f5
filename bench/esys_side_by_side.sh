#!/usr/bin/env bash
# Per-step cost of ESyS-Particle 2.3.5 and rdea on the same GenGeo packing with ESyS' physics
# (rest length r1 + r2, tan phi 1, local damping 0.01), in alternating runs (this machine is shared
# and noisy: only pairs taken close together compare). One ESyS worker = `mpirun -np 2` (the
# master rank also spins on a core); rdea on one thread (RDEA_THREADS=2: on both of the cores that
# `mpirun -np 2` occupies). Prints each pair and the medians. rdea times RDEA_REPS repetitions of
# STEPS steps (default 10, about ESyS' own wall time for the run) and gives their median: a pair's
# two numbers then sample the host over similar spans (a 1 s rdea run against a 15 s ESyS run let a
# burst of the host's load decide the pair).
# Usage: bench/esys_side_by_side.sh PAIRS ESYS_DIR GEO [STEPS]
#   ESYS_DIR: a scratch copy of ../shared/peers/esys (ucs_esys.py); GEO: its make_geo.py output (mm).
#   Needs `apt-get install esys-particle python3-gengeo` and build/release/bench/rdea_dem_bench.
set -euo pipefail
pairs=$1 esys_dir=$2 geo=$3 steps=${4:-300}
bench=${RDEA_DEM_BENCH:-build/release/bench/rdea_dem_bench}
threads=${RDEA_THREADS:-1}
reps=${RDEA_REPS:-10}
out=$(mktemp -d)
for p in $(seq "$pairs"); do
  e=$(cd "$esys_dir" && mpirun --allow-run-as-root -np 2 esysparticle ucs_esys.py --geo "$geo" --steps "$steps" \
        --save_every "$steps" --out "$out/run$p" 2>/dev/null | grep '^RESULT' | sed 's/^RESULT //' |
      /usr/bin/python3 -c 'import json, sys; print(1e3 * json.load(sys.stdin)["s_per_step"])')
  r=$("$bench" --geo "$geo" --esys --phases intact --threads "$threads" --steps "$steps" --reps "$reps" | grep '| intact |' |
      awk -F'|' '{print $7}')
  echo "pair $p: ESyS $e ms/step, rdea $r ms/step" >&2
  echo "$e $r"
done | /usr/bin/python3 -c "
import statistics as st, sys
r = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
print('ms/step: ESyS %.2f  rdea %.3f  median ESyS/rdea %.1f (range %.1f-%.1f)' % (
    st.median(x[0] for x in r), st.median(x[1] for x in r), st.median(x[0] / x[1] for x in r),
    min(x[0] / x[1] for x in r), max(x[0] / x[1] for x in r)))
"
rm -rf "$out"
