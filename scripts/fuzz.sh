#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp) with clang in their own
# build directory and runs each for a bounded time (issue 3: "run for a bounded
# time in CI"). Needs the Debian packages clang and libclang-rt-14-dev.
#   FUZZ_BUILD_DIR (default build-fuzz), FUZZ_SECONDS per target (default 10).
# Exit status is non-zero if a target fails to build or finds a crash; the
# crashing input is left in $FUZZ_BUILD_DIR/fuzz-artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECS=${FUZZ_SECONDS:-10}
for tool in clang clang++; do
  command -v "$tool" >/dev/null || { echo "fuzz: $tool not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
done
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
  -DSIGHTLINE_BUILD_FUZZ=ON -DSIGHTLINE_BUILD_GUI=OFF -DSIGHTLINE_BUILD_BENCH=OFF \
  -DSIGHTLINE_FUZZ_SECONDS="$SECS" >/dev/null
targets=()
for f in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
ninja -C "$BUILD_DIR" -j"${FUZZ_JOBS:-2}" "${targets[@]}"
mkdir -p "$BUILD_DIR/fuzz-artifacts"
status=0
for t in "${targets[@]}"; do
  corpus="$BUILD_DIR/fuzz-corpus/$t"
  mkdir -p "$corpus"
  log="$BUILD_DIR/fuzz-artifacts/$t.log"
  if "$BUILD_DIR/tests/fuzz/$t" -max_total_time="$SECS" -rss_limit_mb=1024 -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$BUILD_DIR/fuzz-artifacts/$t-" "$corpus" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
    echo "fuzz: $t ok (${runs:-?} inputs in ${SECS} s, corpus $(find "$corpus" -type f | wc -l) entries)"
  else
    echo "fuzz: $t FAILED — last lines of $log:" >&2
    tail -n 30 "$log" >&2
    status=1
  fi
done
exit $status
