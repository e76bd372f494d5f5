#!/usr/bin/env bash
# Sets up, builds and tests rdea: Debian packages (scripts/setup.sh), a release build with
# -Wall -Wextra -Wpedantic -Werror and the unit, verification, validation, MPI and Python tests
# (the module for Debian's python3, docs/python.md); then a
# clang build with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer coverage) running
# the unit and verification tests and a short fuzz of each fuzz target; then the threaded tests
# under ThreadSanitizer. Exit status 0 only if all of it passes. docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/setup.sh

echo "== release build (warnings are errors) [at ${SECONDS} s]"
cmake --preset release -DRDEA_WERROR=ON >/dev/null
cmake --build --preset release -j "$jobs"

echo "== unit, verification, validation, MPI and Python tests [at ${SECONDS} s]"
ctest --preset release -j "$jobs" -L 'unit|verification|validation|mpi|python'

echo "== unit and verification tests under ASan + UBSan (clang, preset fuzz) [at ${SECONDS} s]"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs" --target rdea rdea_unit_tests rdea_verification_tests \
  rdea_fuzz_study rdea_fuzz_geo rdea_fuzz_results_h5
# Left out here: the bitwise thread-count comparison of a whole dem.ucs realization (160 s under
# this build; the release run above has it, and the DEM's threaded path runs here and under TSan
# in the shorter determinism test), and the two full realizations of the loading-protocol
# comparison (220 s here; the release run has it, and the fast-start path runs here in the
# estimate test of the same file). Also left out: the sensitivity-figures test (17 + 16 small
# realizations and the Python figures: >600 s under this build; its C++ paths — control
# variates, from_parameters — run here in their own fast tests) and the two whole-study
# from_parameters / alpha_mean comparisons (60-80 s each here; the release run has them). And
# (stop 24, to keep CI under 25 min on 2 cores) the three next-heaviest, each with a lighter twin
# here: the reference integrator's UCS loading (71 s; its pair, cluster and refusal tests run
# here), the 100,000-point field hard case (58 s; the other hard cases run here) and the
# 600-particle cost-probe test (85 s; the fast-start estimate test runs here). And (stop
# 27) dem.brazilian's two discs loaded to failure (70 s here; its elastic-branch twin runs here).
# And (stop 28) "every study shipped validates": validating a DEM study generates its packing, and
# on a clean clone this build generated every shipped study's (~180 s; 58 s with the cache); the
# release run has it, and the validator's paths run here in the bad-studies tests and the fuzzer.
# And the exact check of the default generators' average variance (3,925-point implied
# covariances, 23 s in release; the generators' implied covariances are checked here on the
# 216-point set). And the two packing-generator loops (a jamming target run to its sweep budget,
# 20 s here, and the same packing made twice, 16 s): bad study 60 reaches the same PackingError
# here, and every DEM test here generates packings. And (stop 29) the two multi-fidelity studies over
# many runs — 12 seeds of analytic.linear, bar.dynamic against plain Monte Carlo (2 s in release):
# the driver's paths run here in the fields.probe and MLMC studies, the estimators in the
# simulated-studies tests. And (stop 31, for margin under 25 min) the two heaviest left once the
# numeric kernels lost their fuzz coverage hooks: the kronecker / fft / mlem realizations' implied
# covariance (35 s here; every generator runs here in the fields.probe, DEM and hard-case tests) and
# the noisy-objective calibration's interval coverage (19 s; the calibration driver runs here in the
# kill/resume and other calibration tests). And (stop 52) subset simulation's two 200-run coverage
# checks (19 s in release, ~3x here; the algorithm's paths run here in the level-0, stop, resume and
# study tests of the same file). And (stop 53, CI was 38 min) the three heaviest flat-joint and
# metamodel runs (265 s here): the flat joint's 1/2/3-thread comparison (its threaded path is
# then checked in release only; the parallel bond's twin runs here and under TSan), its three lab
# tests run to failure (its UCS runs to failure here in the fast-path test) and the Ishigami PCE /
# kriging accuracy check (PCE's fit runs here in the linear-model test, both statistics' checks in
# the refusal test; kriging's GP is the Bayesian calibration's, which runs here).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset fuzz -j "$jobs" -L 'unit|verification' -E '^dem.ucs: automatic threads|^dem.ucs loading protocol: 4x|^sensitivity studies write|^dem.ucs from_parameters: each sample|^dem.ucs alpha_mean|^reference integrator: the elastic part|^hard case: 100,000 points|^dem.ucs cost probe: the faster loading|^dem.brazilian: a study runs|^cli: every study shipped in studies/ validates|^field average: the default generators|^packing: a target the method cannot reach|^packing: same spec gives a bitwise|^multi-fidelity study \(mfmc, analytic.linear\)|^multi-fidelity study \(mlmc, bar.dynamic\)|^realizations of kronecker, fft and mlem|^calibration: with a noisy objective|^subset simulation: a linear limit state|^subset simulation: outside the hypersphere|^flat joint: a failing UCS scene is bitwise|^flat joint in dem.triaxial, dem.brazilian|^pce and kriging: Ishigami'

echo "== fuzzing: study validator, .geo reader, results.h5 reader (10 s each) [at ${SECONDS} s]"
./scripts/fuzz.sh 10

echo "== threaded tests under ThreadSanitizer (clang + libomp with Archer) [at ${SECONDS} s]"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target rdea rdea_thread_tests
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so \
  ctest --preset tsan -j "$jobs" -L threads

echo "== all tests passed [at ${SECONDS} s]"
