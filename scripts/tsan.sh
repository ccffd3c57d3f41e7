#!/usr/bin/env bash
# Builds Sightline with ThreadSanitizer (gcc, -fsanitize=thread) in its own build
# directory and runs the two multi-threaded products for a bounded time:
#   - the GUI on the built-in simulator in autonomous mode (under Xvfb), and
#   - `sightline-cli run` (the headless loop: session, pipeline worker, link),
#     once over the ARCOS loopback link (sockets, the link's reader thread).
# Every report goes to $TSAN_BUILD_DIR/tsan-logs[-gui|-run]/<what>.<pid>; the exit status is
# non-zero when any report was written. Suppressions (third-party code only,
# each explained) are in tests/tsan/suppressions.txt.
#
#   scripts/tsan.sh [--minutes M] [--run-minutes S] [--only gui|run]
#   M: the GUI's wall minutes (default 10; env TSAN_MINUTES); S: run's simulated
#   minutes (default M; under TSan one simulated minute of the ARCOS loop took
#   10-15 wall minutes on the shared 2-core machine). --only gui / --only run may be
#   started side by side (separate log folders).
#   TSAN_BUILD_DIR (default build-tsan), TSAN_JOBS (build jobs, default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
MIN=${TSAN_MINUTES:-10}
ONLY=
RUNMIN=
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MIN=$2; shift 2 ;;
    --only) ONLY=$2; shift 2 ;;
    --run-minutes) RUNMIN=$2; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "tsan: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$MIN" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "tsan: --minutes must be a number, got '$MIN'" >&2; exit 2; }
RUNMIN=${RUNMIN:-$MIN}
[[ "$RUNMIN" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "tsan: --run-minutes must be a number, got '$RUNMIN'" >&2; exit 2; }
case "$ONLY" in ''|gui|run) ;; *) echo "tsan: --only takes gui or run, got '$ONLY'" >&2; exit 2 ;; esac
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG" -DSIGHTLINE_TSAN=ON \
  -DSIGHTLINE_BUILD_TESTS=OFF -DSIGHTLINE_BUILD_BENCH=OFF >/dev/null
ninja -C "$BUILD_DIR" -j"${TSAN_JOBS:-2}" sightline sightline-cli
logs="$BUILD_DIR/tsan-logs${ONLY:+-$ONLY}"  # --only gui and --only run may run side by side
rm -rf "$logs"; mkdir -p "$logs"
supp="$PWD/tests/tsan/suppressions.txt"
secs=$(awk -v m="$MIN" 'BEGIN { printf "%d", m * 60 }')
opts="suppressions=$supp print_suppressions=1 history_size=4 second_deadlock_stack=1"
# Mesa's software GL under Xvfb (llvmpipe) rasterises on threads of its own and
# keeps a shader-cache thread; both synchronise inside uninstrumented Mesa code.
# With these it draws on the calling thread (the GUI thread) and caches
# nothing: Sightline's own code runs exactly as before, Mesa starts no thread.
mesa=(LP_NUM_THREADS=0 MESA_SHADER_CACHE_DISABLE=true)

if [ "$ONLY" != run ]; then
  echo "tsan: GUI on the simulator, autonomous, ${secs} s"
  env "${mesa[@]}" TSAN_OPTIONS="$opts log_path=$logs/gui" SIGHTLINE_NO_DIALOGS=1 \
    xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD_DIR/app/sightline" --mode autonomous \
    --quit-after-s "$secs" >"$logs/gui.out" 2>&1 || echo "tsan: the GUI exited with status $?" >&2
fi

if [ "$ONLY" != gui ]; then
  echo "tsan: sightline-cli run over the ARCOS loopback link, ${RUNMIN} simulated minutes"
  TSAN_OPTIONS="$opts log_path=$logs/run" \
    "$BUILD_DIR/app/sightline-cli" run --scenario corridor --minutes "$RUNMIN" --link arcos \
    --out "$BUILD_DIR/tsan-run" >"$logs/run.out" 2>&1 || echo "tsan: run exited with status $?" >&2
fi

# A log file also holds the matched-suppression counts (print_suppressions):
# only WARNING blocks are reports.
logfiles=$(find "$logs" -name 'gui.*' -o -name 'run.*' | grep -v '\.out$' || true)
n=0
if [ -n "$logfiles" ]; then
  n=$(cat $logfiles | grep -c '^WARNING: ThreadSanitizer' || true)
  if grep -qh '^ThreadSanitizer: Matched' $logfiles; then
    echo "tsan: suppressed reports (hits, entry in tests/tsan/suppressions.txt):"
    grep -h -A20 '^ThreadSanitizer: Matched' $logfiles | grep -E '^[0-9]+ [a-z_]+:' |
      awk '{ hits[$2] += $1 } END { for (e in hits) printf "  %6d %s\n", hits[e], e }'
  fi
fi
if [ "$n" -gt 0 ]; then
  echo "tsan: $n report(s):" >&2
  grep -h '^WARNING: ThreadSanitizer\|^SUMMARY' $logfiles | sort | uniq -c >&2
  exit 1
fi
echo "tsan: 0 reports (logs in $logs)"
