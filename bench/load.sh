#!/usr/bin/env bash
# Load test (docs/reliability.md "Load"): a 100,000-sample study of analytic.linear and a
# 10,000-sample fields.probe study storing every field value (16 x 16 x 32 = 8,192 points per
# realization), each timed with its peak RSS, journal, series.bin and results.h5 sizes.
#   bench/load.sh [OUT_DIR]   (default build/load; needs build/release/apps/rdea)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/load}
rdea=build/release/apps/rdea
mkdir -p "$out"
rm -rf "$out/analytic" "$out/probe"

cat >"$out/analytic.json" <<JSON
{"name": "load_analytic", "seed": 1,
 "parameters": {"x1": {"type": "normal", "mean": 1, "std": 2}, "x2": {"type": "uniform", "lower": 0, "upper": 3}},
 "sampler": {"type": "mc", "samples": 100000},
 "model": {"type": "analytic.linear", "intercept": 0.5, "coefficients": {"x1": 1.5, "x2": -2}},
 "statistics": [{"type": "moments"}, {"type": "percentiles", "levels": [5, 50, 95]}],
 "output": {"dir": "$out/analytic", "figures": false}}
JSON
cat >"$out/probe.json" <<JSON
{"name": "load_probe", "seed": 2, "sampler": {"type": "mc", "samples": 10000},
 "fields": {"alpha": {"kernel": {"type": "squared_exponential", "theta": 0.01}, "generator": {"type": "kronecker"},
            "marginal": {"type": "beta", "a": 1.86, "b": 3.78, "mean": 1.0, "cov": 0.3}}},
 "model": {"type": "fields.probe", "lower": [0, 0, 0], "upper": [0.058, 0.058, 0.117], "n": [16, 16, 32]},
 "statistics": [{"type": "moments"}],
 "output": {"dir": "$out/probe", "figures": false}}
JSON

printf '| study | samples | wall [s] | samples/s | peak RSS [MB] | journal [MB] | series.bin [MB] | results.h5 [MB] |\n|---|---|---|---|---|---|---|---|\n'
for study in analytic probe; do
  /usr/bin/time -f "%e %M" -o "$out/$study.time" "$rdea" run "$out/$study.json" --progress none --no-figures >/dev/null
  read -r wall rss_kb <"$out/$study.time"
  samples=$(grep -o '"samples": [0-9]*' "$out/$study.json" | head -1 | grep -o '[0-9]*$')
  mb() { awk -v b="$(stat -c %s "$1" 2>/dev/null || echo 0)" 'BEGIN { printf "%.1f", b / 1e6 }'; }
  awk -v s="$study" -v n="$samples" -v w="$wall" -v r="$rss_kb" -v j="$(mb "$out/$study/journal.jsonl")" \
      -v b="$(mb "$out/$study/series.bin")" -v h="$(mb "$out/$study/results.h5")" \
      'BEGIN { printf "| %s | %d | %.1f | %.0f | %.0f | %s | %s | %s |\n", s, n, w, n / w, r / 1024, j, b, h }'
done
