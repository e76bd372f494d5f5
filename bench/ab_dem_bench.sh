#!/usr/bin/env bash
# A/B of two rdea_dem_bench binaries in alternating runs (this machine is shared and noisy: only
# medians of pairs taken close together compare). Prints the medians of ms/step and of one phase
# column for the intact sample (31,400 particles unless AB_SCENE says) on one thread, and the median
# of the B/A ratios.
# Usage: bench/ab_dem_bench.sh PAIRS BENCH_A BENCH_B [COLUMN]
#   COLUMN: the markdown column of the phase (10 bonds ms, 11 neighbours, 12 contacts,
#   13 integrate+other; default 10). Build A first, copy it aside, change, build B.
#   AB_SCENE: the bench's scene options (default "--particles 31400"; e.g. "--geo FILE.geo --esys").
set -euo pipefail
pairs=$1 a=$2 b=$3 col=${4:-10}
scene=${AB_SCENE:---particles 31400}
# shellcheck disable=SC2086  # the scene is a list of options
row() { "$1" $scene --phases intact --threads 1 --steps 100 --reps 3 2>&1 | grep "| intact | 1 |" | awk -F'|' -v c="$col" '{print $7, $c}'; }
for _ in $(seq "$pairs"); do echo "$(row "$a") $(row "$b")"; done | /usr/bin/python3 -c "
import statistics as st, sys
r = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
print('ms/step: A %.3f  B %.3f  median B/A %.3f' % (st.median(x[0] for x in r), st.median(x[2] for x in r), st.median(x[2] / x[0] for x in r)))
print('column $col: A %.3f  B %.3f  median B/A %.3f' % (st.median(x[1] for x in r), st.median(x[3] for x in r), st.median(x[3] / x[1] for x in r)))
"
