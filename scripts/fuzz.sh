#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang, coverage + ASan + UBSan in every library) and
# fuzzes each for SECONDS (default 20) from fuzz/corpus/TARGET. A crash, hang (> 10 s per input),
# leak or sanitizer report fails the script and leaves the input under build/fuzz/findings/ —
# copy it to fuzz/regressions/TARGET/ once fixed (tests/unit/fuzz_replay_test.cpp replays them).
# `--update-corpus` merges what the run found into fuzz/corpus/ (minimised: only inputs that add coverage).
#   scripts/fuzz.sh [SECONDS] [--update-corpus]      (FUZZ_SEED: libFuzzer's seed, default 1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=20
update=0
for arg in "$@"; do
  case "$arg" in
    --update-corpus) update=1 ;;
    *) seconds="$arg" ;;
  esac
done
jobs=$(nproc 2>/dev/null || echo 2)

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs" --target rdea_fuzz_study rdea_fuzz_geo rdea_fuzz_results_h5

findings=build/fuzz/findings
mkdir -p "$findings"
status=0
for target in study geo results_h5; do
  work=$(mktemp -d)
  log="$findings/$target.log"
  extra=()
  leaks=1
  null=0
  # libhdf5 (not instrumented) loops on some crafted files, leaks on the error paths of others
  # and asks malloc for absurd sizes on yet others (docs/reliability.md, fuzz/known_libhdf5/).
  # Fork mode goes on past hangs and crashes of that target, keeping each input under
  # build/fuzz/findings/ to look at; they do not fail the script, as libhdf5's are not rdea's.
  if [[ $target == results_h5 ]]; then
    # (fork mode still ends with the last hang's exit code: those are set to 0 here)
    extra=(-fork=1 -ignore_timeouts=1 -ignore_crashes=1 -timeout=3 -timeout_exitcode=0 -error_exitcode=0)
    leaks=0
    null=1  # libhdf5 asks for absurd sizes on some files: malloc returns NULL, as without ASan
  fi
  # New inputs go to $work (first directory); the repository's corpus is only read.
  if ASAN_OPTIONS=detect_leaks=$leaks:allocator_may_return_null=$null UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     "build/fuzz/fuzz/rdea_fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -seed="${FUZZ_SEED:-1}" -detect_leaks=$leaks -artifact_prefix="$findings/$target-" -print_final_stats=1 "${extra[@]}" \
       "$work" "fuzz/corpus/$target" >"$log" 2>&1; then
    echo "fuzz $target: $(grep -aE '^#[0-9]+.*(DONE|pulse|NEW|REDUCE)|cov: [0-9]+ ft' "$log" | tail -1 | sed 's/  */ /g')"
    kept=$(find "$findings" -name "$target-*" | wc -l)
    ((kept == 0)) || echo "fuzz $target: $kept inputs kept in $findings (libhdf5 hangs or crashes: see docs/reliability.md)"
    if ((update)); then
      "build/fuzz/fuzz/rdea_fuzz_$target" -merge=1 "fuzz/corpus/$target" "$work" >/dev/null 2>&1
      echo "fuzz $target: corpus now $(ls "fuzz/corpus/$target" | wc -l) inputs"
    fi
  else
    echo "fuzz $target: FAILED — last lines of $log:"
    tail -40 "$log"
    status=1
  fi
  rm -rf "$work"
done
exit $status
