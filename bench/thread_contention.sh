#!/usr/bin/env bash
# Threads inside one realization under contention (docs/accuracy-cost.md, "Threads under load"):
# the uniform dem.ucs sample (PARTICLES, default 2000) run with /model/threads 1 and with
# automatic threads (0: both cores for the lone sample, adapted by dem/thread_tuner.hpp), each
# REPEAT times (default 3), on a quiet machine and beside one busy loop per core; prints the median
# wall time of each. Give several rdea binaries to compare them in one run (e.g. before/after).
#   [PARTICLES=N] [POROSITY=P] [REPEAT=K] bench/thread_contention.sh [RDEA ...]   (default build/release/apps/rdea)
# (fewer than ~1,000 particles need POROSITY 0.45: small packings jam at 0.42)
set -euo pipefail
cd "$(dirname "$0")/.."
binaries=("$@")
((${#binaries[@]})) || binaries=(build/release/apps/rdea)
particles=${PARTICLES:-2000}
repeat=${REPEAT:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"; kill "${busy[@]}" 2>/dev/null || true' EXIT
study() {  # $1: threads
  cat >"$out/study_$1.json" <<JSON
{"name": "contention", "seed": 1, "sampler": {"type": "mc", "samples": 1},
 "model": {"type": "dem.ucs", "particles": $particles, "threads": $1, "porosity": ${POROSITY:-0.42}, "store_alpha": false, "cache_dir": "$out/cache"},
 "output": {"figures": false}}
JSON
  echo "$out/study_$1.json"
}
median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
run() {  # binary threads
  local times=()
  for ((r = 0; r < repeat; ++r)); do
    rm -rf "$out/run"
    local t0 t1
    t0=$(date +%s.%N)
    "$1" run "$(study "$2")" --out "$out/run" --no-figures --progress none >/dev/null
    t1=$(date +%s.%N)
    times+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')")
  done
  printf '%s\n' "${times[@]}" | median
}
"${binaries[0]}" run "$(study 1)" --out "$out/warm" --no-figures --progress none >/dev/null  # packing cached
busy=()
printf '| rdea | load | threads 1 [s] | automatic [s] | automatic / 1 |\n|---|---|---|---|---|\n'
for load in none busy; do
  if [[ $load == busy ]]; then
    for ((i = 0; i < $(nproc); ++i)); do ( while :; do :; done ) & busy+=($!); done
  fi
  for b in "${binaries[@]}"; do
    one=$(run "$b" 1)
    auto=$(run "$b" 0)
    awk -v b="$b" -v l="$load" -v o="$one" -v a="$auto" 'BEGIN { printf "| %s | %s | %.2f | %.2f | %.2f |\n", b, l, o, a, a / o }'
  done
done
