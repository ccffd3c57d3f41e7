#!/usr/bin/env bash
# Builds Sightline with ThreadSanitizer (gcc, -fsanitize=thread) in its own build
# directory and runs the two multi-threaded products for a bounded time:
#   - the GUI on the built-in simulator in autonomous mode (under Xvfb), and
#   - `sightline-cli run` (the headless loop: session, pipeline worker, link),
#     once over the ARCOS loopback link (sockets, the link's reader thread).
# Every report goes to $TSAN_BUILD_DIR/tsan-logs/<what>.<pid>; the exit status is
# non-zero when any report was written. Suppressions (third-party code only,
# each explained) are in tests/tsan/suppressions.txt.
#
#   scripts/tsan.sh [--minutes M]      (default 10; env TSAN_MINUTES)
#   TSAN_BUILD_DIR (default build-tsan), TSAN_JOBS (build jobs, default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
MIN=${TSAN_MINUTES:-10}
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MIN=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "tsan: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$MIN" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "tsan: --minutes must be a number, got '$MIN'" >&2; exit 2; }
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG" -DSIGHTLINE_TSAN=ON \
  -DSIGHTLINE_BUILD_TESTS=OFF -DSIGHTLINE_BUILD_BENCH=OFF >/dev/null
ninja -C "$BUILD_DIR" -j"${TSAN_JOBS:-2}" sightline sightline-cli
logs="$BUILD_DIR/tsan-logs"
rm -rf "$logs"; mkdir -p "$logs"
supp="$PWD/tests/tsan/suppressions.txt"
secs=$(awk -v m="$MIN" 'BEGIN { printf "%d", m * 60 }')
opts="suppressions=$supp history_size=4 second_deadlock_stack=1"

echo "tsan: GUI on the simulator, autonomous, ${secs} s"
TSAN_OPTIONS="$opts log_path=$logs/gui" SIGHTLINE_NO_DIALOGS=1 \
  xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD_DIR/app/sightline" --mode autonomous \
  --quit-after-s "$secs" >"$logs/gui.out" 2>&1 || echo "tsan: the GUI exited with status $?" >&2

echo "tsan: sightline-cli run over the ARCOS loopback link, ${MIN} simulated minutes"
TSAN_OPTIONS="$opts log_path=$logs/run" \
  "$BUILD_DIR/app/sightline-cli" run --scenario corridor --minutes "$MIN" --link arcos \
  --out "$BUILD_DIR/tsan-run" >"$logs/run.out" 2>&1 || echo "tsan: run exited with status $?" >&2

reports=$(find "$logs" -name 'gui.*' -o -name 'run.*' | grep -v '\.out$' || true)
if [ -n "$reports" ]; then
  n=$(cat $reports | grep -c '^WARNING: ThreadSanitizer' || true)
  echo "tsan: $n report(s):" >&2
  grep -h '^WARNING: ThreadSanitizer\|^SUMMARY' $reports | sort | uniq -c >&2
  exit 1
fi
echo "tsan: 0 reports (logs in $logs)"
