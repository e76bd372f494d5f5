#!/usr/bin/env bash
# Runs the release test suites (or the ctest arguments given) while both cores are saturated by
# another job: one CPU-bound process per core, at the same priority as the tests. Proves that no
# test depends on how fast the machine is (docs/reliability.md, "A busy machine").
#   scripts/test_busy.sh                       # unit, verification, validation and mpi labels
#   scripts/test_busy.sh -R 'faults|mpi: 5'    # only these tests, still under load
# Needs a release build (cmake --preset release && cmake --build --preset release).
set -euo pipefail
cd "$(dirname "$0")/.."
cores=$(nproc 2>/dev/null || echo 2)
pids=()
for ((i = 0; i < cores; ++i)); do
  ( while :; do :; done ) &
  pids+=($!)
done
trap 'kill "${pids[@]}" 2>/dev/null || true' EXIT
echo "test_busy.sh: $cores busy loops running (pids ${pids[*]}); load average: $(cut -d' ' -f1-3 /proc/loadavg)"
if (($# == 0)); then set -- -L 'unit|verification|validation|mpi'; fi
start=$(date +%s)
status=0
ctest --preset release -j "$cores" --output-on-failure "$@" || status=$?
echo "test_busy.sh: ctest exit $status after $(($(date +%s) - start)) s; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $status
