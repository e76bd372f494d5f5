#!/bin/bash
# Replays issue 43's write-safety, integrity and size-limit cases against a built rdea binary:
# symlinks planted at the names rdea writes, a file-size limit with SIGXFSZ at its default action,
# a full file system (a small tmpfs, where this user may mount one), a SIGKILL during a re-export,
# a journal line without its crc, a tampered calibration journal, an all-pairs correlation over too
# many variables and two /calibration/write files with one name; then (item 2 and the rest) a
# multi-fidelity level that loses half its samples, a calibration on the survivors of failures, a
# degenerate control variate, the physics guards and old messages at validate, 0xFF in --out, and
# an export of a results.h5 older than its journal.
#
# Usage: scripts/probe.sh [RDEA] (default build/release/apps/rdea). Prints one line per case
# (ok / FAIL / skip) and exits 1 if any case regressed. docs/reliability.md ("The probe").
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RDEA=$(realpath "${1:-$ROOT/build/release/apps/rdea}")
PY=/usr/bin/python3
[ -x "$RDEA" ] || { echo "probe.sh: no rdea binary at $RDEA" >&2; exit 2; }
WORK=$(mktemp -d /tmp/rdea-probe.XXXXXX)
DISK=""
cleanup() {
  [ -n "$DISK" ] && umount -l "$DISK" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK" || exit 2
failures=0

ok() { echo "ok    $1"; }
fail() { echo "FAIL  $1: $2"; failures=$((failures + 1)); }
skip() { echo "skip  $1: $2"; }

# study NAME SAMPLES [EXTRA-PYTHON]: NAME.json, analytic.linear into ./NAME (a curve per sample).
study() {
  $PY - "$1" "$2" "${3:-}" <<'EOF'
import json, sys
name, n, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3]
s = {"name": name, "seed": 12345,
     "parameters": {"x1": {"type": "normal", "mean": 1.0, "std": 2.0},
                    "x2": {"type": "uniform", "lower": 0.0, "upper": 3.0}},
     "sampler": {"type": "mc", "samples": n},
     "model": {"type": "analytic.linear", "intercept": 0.5, "coefficients": {"x1": 1.5, "x2": -2.0}},
     "output": {"dir": name, "figures": False}}
exec(extra)
json.dump(s, open(name + ".json", "w"))
EOF
}
CAL='s["calibration"] = {"parameters": [{"pointer": "/model/intercept", "lower": -10, "upper": 10}],
  "targets": [{"output": "y", "value": 3.0, "tolerance": 1e-3}], "max_evaluations": 12}'
run() { "$RDEA" run "$1.json" --no-figures --progress none "${@:2}"; }
# limited KB CMD...: CMD under RLIMIT_FSIZE with SIGXFSZ at its default action (env resets it
# even where this script's parent ignored it).
limited() { local kb=$1; shift; env --default-signal=XFSZ bash -c 'ulimit -f "$0"; exec "$@"' "$kb" "$@"; }
# A file outside every output directory that a planted symlink points to: it must never change
# (written afresh before each case, so one case's damage does not fail the next).
victim() { echo "not rdea's" > "$WORK/victim.txt"; }

# 1-3: symlinks in a study's output directory.
for name in series.bin journal.jsonl; do
  study "s_$name" 20 && mkdir "s_$name" && victim
  if [ "$name" = journal.jsonl ]; then ln -s "$WORK/absent.txt" "s_$name/$name"; else ln -s "$WORK/victim.txt" "s_$name/$name"; fi
  run "s_$name" > "s_$name.log" 2>&1; code=$?
  if [ $code -eq 1 ] && grep -q "symbolic link" "s_$name.log" && [ "$(cat victim.txt)" = "not rdea's" ] && [ ! -e absent.txt ]; then
    ok "symlink at $name refused"
  else fail "symlink at $name" "exit $code, victim.txt $(stat -c %s victim.txt) bytes (11 intact)"; fi
done
study summary 20 && mkdir summary && victim && ln -s "$WORK/victim.txt" summary/summary.json
run summary > summary.log 2>&1; code=$?
if [ $code -eq 0 ] && [ "$(cat victim.txt)" = "not rdea's" ] && [ ! -L summary/summary.json ]; then ok "symlink at summary.json replaced"
else fail "symlink at summary.json" "exit $code, victim.txt $(stat -c %s victim.txt) bytes (11 intact)"; fi

# 4: evaluations.csv of a calibration.
study cal 20 "$CAL" && mkdir cal && victim && ln -s "$WORK/victim.txt" cal/evaluations.csv
"$RDEA" calibrate cal.json --no-figures --progress none > cal.log 2>&1; code=$?
if [ $code -eq 0 ] && [ "$(cat victim.txt)" = "not rdea's" ] && [ ! -L cal/evaluations.csv ]; then ok "symlink at evaluations.csv replaced"
else fail "symlink at evaluations.csv" "exit $code, victim.txt $(stat -c %s victim.txt) bytes (11 intact)"; fi

# 5: csv/samples.csv of an export.
study exp 20 && run exp > /dev/null 2>&1 && mkdir -p exp/csv && victim && ln -s "$WORK/victim.txt" exp/csv/samples.csv
"$RDEA" export exp --csv > exp.log 2>&1; code=$?
if [ $code -eq 0 ] && [ "$(cat victim.txt)" = "not rdea's" ] && [ ! -L exp/csv/samples.csv ]; then ok "symlink at csv/samples.csv replaced"
else fail "symlink at csv/samples.csv" "exit $code, victim.txt $(stat -c %s victim.txt) bytes (11 intact)"; fi

# 6-7: a file-size limit of 64 KiB (run) and 32 KiB (a re-export over a complete one).
study big 4000
limited 64 "$RDEA" run big.json --no-figures --progress none > big.log 2>&1; code=$?
if [ $code -eq 1 ] && grep -q "cannot write" big.log; then ok "RLIMIT_FSIZE run: exit 1, cannot write"
else fail "RLIMIT_FSIZE run" "exit $code (153 = SIGXFSZ): $(tail -c 200 big.log)"; fi
run big --resume > /dev/null 2>&1 && "$RDEA" export big --csv > /dev/null 2>&1 && cp -r big/csv before
limited 32 "$RDEA" export big --csv > bigx.log 2>&1; code=$?
if [ $code -eq 1 ] && grep -q "cannot write" bigx.log && diff -r -x '*.tmp' before big/csv > /dev/null; then ok "RLIMIT_FSIZE export: exit 1, previous export kept"
else fail "RLIMIT_FSIZE export" "exit $code, previous export $(diff -rq -x '*.tmp' before big/csv > /dev/null && echo kept || echo CHANGED)"; fi

# 8: an export onto a full tmpfs (needs mount rights: root in a container).
mkdir disk
if mount -t tmpfs -o size=256k tmpfs disk 2>/dev/null; then
  DISK="$WORK/disk"
  "$RDEA" export big --csv --to disk/csv > full.log 2>&1; code=$?
  if [ $code -ne 0 ] && grep -q "No space left" full.log && [ ! -e disk/csv/samples.csv ]; then ok "full tmpfs: exit $code, no truncated samples.csv"
  else fail "full tmpfs" "exit $code, samples.csv $(stat -c %s disk/csv/samples.csv 2>/dev/null) bytes: $(tail -c 200 full.log)"; fi
  umount -l disk; DISK=""
else skip "full tmpfs" "mount -t tmpfs not allowed here (the RLIMIT_FSIZE cases stand in)"; fi

# 9: SIGKILL during a re-export, on observed progress (its temporary or samples.csv changing).
study huge 20000 && run huge > /dev/null 2>&1 && "$RDEA" export huge --csv > /dev/null 2>&1 && cp -r huge/csv huge_before
size=$(stat -c %s huge/csv/samples.csv)
"$RDEA" export huge --csv > /dev/null 2>&1 & pid=$!
while kill -0 $pid 2>/dev/null && [ ! -s huge/csv/.samples.csv.tmp ] && [ "$(stat -c %s huge/csv/samples.csv 2>/dev/null)" = "$size" ]; do :; done
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
if diff -r -x '*.tmp' huge_before huge/csv > /dev/null; then ok "SIGKILL during a re-export: previous export intact"
else fail "SIGKILL during a re-export" "the previous export changed"; fi

# 10: a journal result line without its crc.
study crc 30 && run crc > /dev/null 2>&1
$PY - crc/journal.jsonl <<'EOF'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
k = next(n for n, l in enumerate(lines) if n > 3 and '"crc":' in l)
v = json.loads(lines[k]); del v["crc"]; v["out"][0] += 1.0
lines[k] = json.dumps(v, separators=(",", ":"))
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
EOF
run crc --resume > crc.log 2>&1; code=$?
if [ $code -eq 0 ] && grep -q "does not match its checksum" crc.log; then ok "journal line without crc not used"
else fail "journal line without crc" "exit $code, $(tail -c 200 crc.log)"; fi

# 11: a tampered calibration journal line (an objective changed, still valid JSON).
study cal2 20 "$CAL" && "$RDEA" calibrate cal2.json --no-figures --progress none > /dev/null 2>&1
$PY - cal2/calibration.jsonl <<'EOF'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
v = json.loads(lines[3]); v["objective"] = v["objective"] * 0.5 - 1.0
lines[3] = json.dumps(v)
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
EOF
"$RDEA" calibrate cal2.json --resume --no-figures --progress none > cal2.log 2>&1; code=$?
if [ $code -eq 0 ] && grep -q "line 4 of .* does not match its checksum" cal2.log; then ok "tampered calibration journal line not used"
else fail "tampered calibration journal line" "exit $code, $(grep -c journaled cal2.log) evaluations replayed"; fi

# 12: the all-pairs correlation over 323 variables (52,003 pairs).
study wide 5 'for k in range(320):
    s["parameters"]["p%d" % k] = {"type": "uniform", "lower": 0, "upper": 1}; s["model"]["coefficients"]["p%d" % k] = 1.0
s["statistics"] = [{"type": "correlation"}]'
"$RDEA" validate wide.json > wide.log 2>&1; code=$?
if [ $code -eq 2 ] && grep -q "/statistics/0.*pairs, above the limit" wide.log; then ok "correlation bound refused at validate"
else fail "correlation bound" "exit $code: $(tail -c 200 wide.log)"; fi

# 13: two /calibration/write files with one basename.
mkdir -p a b && cp exp.json a/s.json && cp exp.json b/s.json
study dup 20 "$CAL
s[\"calibration\"][\"write\"] = [\"a/s.json\", \"b/s.json\"]"
"$RDEA" validate dup.json > dup.log 2>&1; code=$?
if [ $code -eq 2 ] && grep -q "/calibration/write/1" dup.log; then ok "duplicate /calibration/write name refused"
else fail "duplicate /calibration/write name" "exit $code: $(tail -c 200 dup.log)"; fi

# 14-16: estimates from failed samples (docs/reliability.md "Estimates from failed samples").
$PY - <<'EOF2'
import json
mf = {"name": "mf", "seed": 7, "sampler": {"type": "mc", "samples": 1},
      "parameters": {"x1": {"type": "normal", "mean": 1.0, "std": 1.0}, "x2": {"type": "normal", "mean": 2.0, "std": 1.0}},
      "model": {"type": "analytic.linear", "coefficients": {"x1": 1.0, "x2": 0.5}},
      "multifidelity": {"pilot_samples": 40, "target": {"output": "y", "equivalent_samples": 200},
                        "levels": [{"set": {"/model/coefficients": {"x1": 1.0, "x2": 0.0}, "/model/fail_above": 1.0}, "cost_s": 0.01},
                                   {"set": {}, "cost_s": 1.0}]},
      "execution": {"samples_at_once": 1}, "output": {"dir": "mf", "figures": False}}
json.dump(mf, open("mf.json", "w"))
EOF2
run mf > mf.log 2>&1; code=$?
if grep -q "refused: run level_0 (level 0) lost" mf.log; then ok "multi-fidelity level losing half its samples: estimate refused"
else fail "multi-fidelity losses" "exit $code: $(tail -c 300 mf.log)"; fi
study surv 20 's["model"]["fail_above"] = 0.0
s["calibration"] = {"parameters": [{"pointer": "/model/intercept", "lower": -10, "upper": 10}],
  "targets": [{"output": "y", "value": -1.0, "tolerance": 0.05}], "max_evaluations": 30}'
"$RDEA" calibrate surv.json --no-figures --progress none > surv.log 2>&1; code=$?
if [ $code -eq 0 ] && grep -q "below min_sample_share" surv.log && $PY -c 'import json,sys; s=json.load(open("surv/calibration.json")); sys.exit(0 if "samples_used" in s["best"]["targets"][0] else 1)'; then
  ok "calibration target on the survivors of failures not met"
else fail "calibration on survivors" "exit $code: $(tail -c 300 surv.log)"; fi
study cv 100 's["statistics"] = [{"type": "control_variate", "outputs": ["y"], "control": "y", "control_mean": 7.0}]
s["convergence"] = {"targets": [{"output": "y", "half_width": 0.05, "relative": False, "control": "y", "control_mean": -1.0}], "min_samples": 20, "batch": 20}'
run cv > cv.log 2>&1; code=$?
if [ $code -eq 0 ] && grep -q "warning: control_variate_y of 'y': degenerate" cv.log && ! grep -q "^converged:" cv.log; then ok "degenerate control variate flagged, /convergence not stopped on it"
else fail "degenerate control variate" "exit $code: $(tail -c 300 cv.log)"; fi

# 17-21: validate refuses what run would, and the old messages made right.
cat > loose.json <<'EOF2'
{"name": "loose", "seed": 1, "sampler": {"type": "mc", "samples": 1}, "model": {"type": "dem.ucs", "particles": 400, "porosity": 0.9}}
EOF2
cat > sigma.json <<'EOF2'
{"name": "sigma", "seed": 1, "sampler": {"type": "mc", "samples": 1}, "model": {"type": "dem.triaxial", "particles": 600, "porosity": 0.45, "confining_stress": 1e9}}
EOF2
cat > disc.json <<'EOF2'
{"name": "disc", "seed": 1, "sampler": {"type": "mc", "samples": 1}, "model": {"type": "dem.brazilian", "particles": 200, "porosity": 0.5}}
EOF2
cat > pdir.json <<'EOF2'
{"name": "pdir", "seed": 1, "sampler": {"type": "mc", "samples": 1}, "model": {"type": "dem.ucs", "packing_file": "/tmp"}}
EOF2
cat > seed.json <<'EOF2'
{"name": "seed", "seed": 18446744073709551616, "sampler": {"type": "mc", "samples": 1}, "model": {"type": "analytic.linear", "coefficients": {}}}
EOF2
for c in "loose:/model/porosity: .*not a bonded solid" "sigma:/model/confining_stress: .*more than its pore space" \
         "disc:/model/particles: .*mean particle diameters" "pdir:/model/packing_file: .*not a regular file" \
         "seed:/seed: must be below 2^64"; do
  f=${c%%:*}; want=${c#*:}
  "$RDEA" validate $f.json > $f.log 2>&1; code=$?
  if [ $code -eq 2 ] && grep -q -- "$want" $f.log; then ok "validate refuses $f.json"
  else fail "validate $f.json" "exit $code: $(tail -c 200 $f.log)"; fi
done

# 22: 0xFF in --out refused before anything is created.
study ff 5
"$RDEA" run ff.json --no-figures --progress none --out "$(printf 'x\377')" > ff.log 2>&1; code=$?
if [ $code -eq 2 ] && grep -q "is not UTF-8" ff.log && [ -z "$(ls -d x* 2>/dev/null)" ]; then ok "0xFF in --out refused, nothing created"
else fail "0xFF in --out" "exit $code: $(tail -c 200 ff.log)"; fi

# 23: export of a study whose journal holds more than results.h5 (killed after a checkpoint).
study stale 20 && run stale > /dev/null 2>&1 && cp stale/results.h5 stale_checkpoint.h5
run stale --resume --samples 40 > /dev/null 2>&1 && cp stale_checkpoint.h5 stale/results.h5
"$RDEA" export stale > stale.log 2>&1; code=$?
if [ $code -eq 2 ] && grep -q "holds 40 finished samples" stale.log; then ok "export of a stale results.h5 refused"
else fail "export of a stale results.h5" "exit $code: $(tail -c 200 stale.log)"; fi

echo "probe.sh: $failures failed"
[ $failures -eq 0 ]
