#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp) with clang, ASan and
# UBSan (undefined behaviour aborts) in their own build directory and runs each
# for a bounded time or number of inputs. Needs the Debian packages clang and
# libclang-rt-14-dev.
#
#   scripts/fuzz.sh [--seconds N] [--runs N] [target ...]
#     --seconds N   stop each target after N seconds (default 10; env FUZZ_SECONDS)
#     --runs N      stop each target after N inputs (env FUZZ_RUNS); with both,
#                   whichever comes first; --seconds 0 means no time limit
#     target        fuzz_camera_file or camera_file ... (default: every target)
#   FUZZ_BUILD_DIR (default build-fuzz), FUZZ_JOBS (build jobs, default 2).
#
# Each target starts from its committed seeds (tests/fuzz/corpus/<target>/,
# only read) and its working corpus ($FUZZ_BUILD_DIR/fuzz-corpus/<target>/,
# kept between runs). Exit status is non-zero if a target fails to build or
# finds a crash; the crashing input is left in $FUZZ_BUILD_DIR/fuzz-artifacts/
# and a line per target (inputs, seconds, corpus size, peak RSS) is printed.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECS=${FUZZ_SECONDS:-10}
RUNS=${FUZZ_RUNS:-}
want=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECS=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    -*) echo "fuzz: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) t=$1; [ "${t#fuzz_}" = "$t" ] && t="fuzz_$t"; want+=("$t"); shift ;;
  esac
done
[[ "$SECS" =~ ^[0-9]+$ ]] || { echo "fuzz: --seconds must be a whole number, got '$SECS'" >&2; exit 2; }
[[ -z "$RUNS" || "$RUNS" =~ ^[0-9]+$ ]] || { echo "fuzz: --runs must be a whole number, got '$RUNS'" >&2; exit 2; }
if [ "$SECS" = 0 ] && [ -z "$RUNS" ]; then echo "fuzz: --seconds 0 needs --runs" >&2; exit 2; fi

for tool in clang clang++; do
  command -v "$tool" >/dev/null || { echo "fuzz: $tool not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
done
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
# -gline-tables-only: file:line in the sanitizer's stack traces at a fraction of -g's build time.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
  -DSIGHTLINE_BUILD_FUZZ=ON -DSIGHTLINE_BUILD_GUI=OFF -DSIGHTLINE_BUILD_BENCH=OFF \
  -DSIGHTLINE_FUZZ_SECONDS="$SECS" >/dev/null

targets=()
for f in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
if [ ${#want[@]} -gt 0 ]; then
  for t in "${want[@]}"; do
    [ -f "tests/fuzz/$t.cpp" ] || { echo "fuzz: no target '$t' (have: ${targets[*]})" >&2; exit 2; }
  done
  targets=("${want[@]}")
fi
ninja -C "$BUILD_DIR" -j"${FUZZ_JOBS:-2}" "${targets[@]}"
mkdir -p "$BUILD_DIR/fuzz-artifacts"

limits=(-rss_limit_mb=1024 -timeout=10 -print_final_stats=1)
[ "$SECS" != 0 ] && limits+=(-max_total_time="$SECS")
[ -n "$RUNS" ] && limits+=(-runs="$RUNS")
# A figure from libFuzzer's -print_final_stats output.
finalStat() { grep -o "stat::$1: *[0-9]*" "$2" | grep -o '[0-9]*$' || true; }
status=0
for t in "${targets[@]}"; do
  corpus="$BUILD_DIR/fuzz-corpus/$t"
  seeds="tests/fuzz/corpus/$t"
  mkdir -p "$corpus"
  dirs=("$corpus")
  [ -d "$seeds" ] && dirs+=("$seeds")
  log="$BUILD_DIR/fuzz-artifacts/$t.log"
  start=$(date +%s)
  if "$BUILD_DIR/tests/fuzz/$t" "${limits[@]}" -artifact_prefix="$BUILD_DIR/fuzz-artifacts/$t-" "${dirs[@]}" \
      >"$log" 2>&1; then
    echo "fuzz: $t ok ($(finalStat number_of_executed_units "$log") inputs in $(( $(date +%s) - start )) s," \
         "corpus $(find "$corpus" -type f | wc -l) entries, peak RSS $(finalStat peak_rss_mb "$log") MB)"
  else
    echo "fuzz: $t FAILED — last lines of $log:" >&2
    tail -n 30 "$log" >&2
    status=1
  fi
done
exit $status
