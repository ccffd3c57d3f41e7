#!/usr/bin/env bash
# Builds the test programs with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, -DSIGHTLINE_SANITIZE=ON: -fsanitize=address,undefined) in their own
# build directory and runs ctest on the unit label (and, with --e2e, the e2e
# label without the GUI's tests: the GUI is not built). Any report fails its
# test: ASan stops at the first error, UBSan prints a stack and aborts
# (halt_on_error=1), LeakSanitizer reports leaks at exit. Suppressions (third-party
# code only, each explained) are in tests/asan/.
#
#   scripts/asan.sh [--e2e | --e2e-only] [--build-only] [-R REGEX]
#     --e2e         also build sightline-cli and the e2e programs and run label e2e
#     --e2e-only    the same, but run label e2e alone
#     --build-only  configure and build, run nothing
#     -R REGEX      run only the tests whose names match (ctest -R)
#   ASAN_BUILD_DIR (default build-asan), ASAN_JOBS (build jobs, default 2),
#   ASAN_CTEST_JOBS (tests run side by side, default 1).
#
# Prints one line per failed test, a count of sanitizer reports (from ctest's
# log) and exits non-zero when a test failed or a report was written.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
E2E=0
UNIT=1
BUILD_ONLY=0
REGEX=
while [ $# -gt 0 ]; do
  case "$1" in
    --e2e) E2E=1; shift ;;
    --e2e-only) E2E=1; UNIT=0; shift ;;
    --build-only) BUILD_ONLY=1; shift ;;
    -R) [ $# -ge 2 ] || { echo "asan: -R needs a regular expression" >&2; exit 2; }
        REGEX=$2; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "asan: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in ASAN_JOBS ASAN_CTEST_JOBS; do
  val=${!v:-1}
  [[ "$val" =~ ^[1-9][0-9]*$ ]] || { echo "asan: $v must be a positive whole number, got '$val'" >&2; exit 2; }
done
command -v cmake >/dev/null || { echo "asan: cmake not found" >&2; exit 1; }
command -v ninja >/dev/null || { echo "asan: ninja not found" >&2; exit 1; }

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
# gcc (the control module does not build with the fuzzers' clang 14). -O1 keeps
# the run fast enough; -g1 gives file:line in the stacks at a fraction of -g's
# build time. NDEBUG as in the shipped build, so the tests see the same code.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  -DSIGHTLINE_SANITIZE=ON -DSIGHTLINE_BUILD_GUI=OFF -DSIGHTLINE_BUILD_BENCH=OFF \
  -DSIGHTLINE_BUILD_FUZZ=OFF -DSIGHTLINE_BUILD_TESTS=ON >/dev/null

targets=()
for d in tests/unit/*/; do
  m=$(basename "$d")
  ls "$d"*.cpp >/dev/null 2>&1 && targets+=("test_$m")
done
if [ "$E2E" = 1 ]; then targets+=(sightline-cli test_e2e test_serial_faults); fi
ninja -C "$BUILD_DIR" -j"${ASAN_JOBS:-2}" "${targets[@]}"
[ "$BUILD_ONLY" = 1 ] && { echo "asan: built ${targets[*]} in $BUILD_DIR"; exit 0; }

supp="$PWD/tests/asan"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0:print_suppressions=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan_suppressions.txt"
export LSAN_OPTIONS="suppressions=$supp/lsan_suppressions.txt:print_suppressions=1"
labels=unit
[ "$E2E" = 1 ] && labels='unit|e2e'
[ "$UNIT" = 0 ] && labels=e2e
ctestArgs=(--test-dir "$BUILD_DIR" -L "^($labels)\$" --output-on-failure -j"${ASAN_CTEST_JOBS:-1}")
# The GUI's e2e scripts need the GUI, which this build leaves out.
[ "$E2E" = 1 ] && ctestArgs+=(-E 'gui')
[ -n "$REGEX" ] && ctestArgs+=(-R "$REGEX")
start=$(date +%s)
status=0
ctest "${ctestArgs[@]}" >"$BUILD_DIR/asan-ctest.log" 2>&1 || status=$?
log="$BUILD_DIR/Testing/Temporary/LastTest.log"
reports=0
if [ -f "$log" ]; then
  reports=$(grep -cE '^==[0-9]+==ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:' "$log" || true)
fi
grep -E '^[0-9]+% tests passed|Total Test time' "$BUILD_DIR/asan-ctest.log" || true
grep -E '^\s+[0-9]+ - .*\((Failed|SEGFAULT|Subprocess aborted|Timeout|Not Run|Exception)' \
  "$BUILD_DIR/asan-ctest.log" >&2 || true
echo "asan: $reports sanitizer report(s) in $(( $(date +%s) - start )) s (ctest log: $BUILD_DIR/asan-ctest.log)"
if [ "$reports" -gt 0 ]; then
  grep -E '^==[0-9]+==ERROR|^SUMMARY|runtime error:' "$log" | sort | uniq -c >&2
  exit 1
fi
exit $status
