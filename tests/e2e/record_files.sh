#!/usr/bin/env bash
# Recordings are what `render` writes: `process --poses` reads them. Crash
# safety: `run --record` killed with SIGKILL mid-run leaves a recording whose
# every image has its pose row (all but the rows still queued). And the GUI's
# `--record DIR` on the simulator (under xvfb-run when there is one).
set -u
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"
check_recording() {  # check_recording DIR MIN_FRAMES
  local dir=$1 min=$2
  for f in camera.yaml poses.csv commands.csv link.jsonl params.json; do
    [ -f "$dir/$f" ] || fail "$dir has no $f"
  done
  local images; images=$(ls "$dir/images" | grep -c '\.png$')
  [ "$images" -ge "$min" ] || fail "$dir: $images images, expected at least $min"
  local poses; poses=$(($(wc -l < "$dir/poses.csv") - 1))
  [ "$poses" -ge "$images" ] || fail "$dir: $poses pose rows for $images images"
  "$CLI" process --camera "$dir/camera.yaml" --input "$dir/images" --poses "$dir/poses.csv" --out "$dir.out" \
    >/dev/null 2>"$WORK/process.err" || fail "process could not read $dir: $(cat "$WORK/process.err")"
  grep -q "\"frames_with_pose\": $images" "$dir.out/summary.json" || fail "not every frame had a pose: $(cat "$dir.out/summary.json")"
  echo "$dir: $images frames, $poses pose rows, $(($(wc -l < "$dir/commands.csv") - 1)) command rows"
}

# 1. SIGKILL in the middle of a headless run.
"$CLI" run --scenario corridor --minutes 5 --width 320 --height 240 --out "$WORK/run" --record "$WORK/killed" \
  >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$WORK/killed/poses.csv" ] && [ "$(wc -l < "$WORK/killed/poses.csv")" -gt 30 ] && break
  sleep 0.1
done
kill -9 $pid 2>/dev/null || fail "the run ended before it could be killed"
wait $pid 2>/dev/null
[ ! -f "$WORK/killed/recording.json" ] || fail "recording.json exists: the run was not killed mid-way"
check_recording "$WORK/killed" 30

# 2. The GUI's --record on the simulator.
GUI="${GUI:-$(dirname "$CLI")/sightline}"
if [ -x "$GUI" ] && command -v xvfb-run >/dev/null; then
  SIGHTLINE_NO_DIALOGS=1 xvfb-run -a -s "-screen 0 1600x1000x24" "$GUI" --record "$WORK/gui" --quit-after-s 6 \
    >/dev/null 2>"$WORK/gui.err" || fail "sightline --record failed: $(cat "$WORK/gui.err")"
  [ -f "$WORK/gui/recording.json" ] || fail "the GUI did not finish its recording (recording.json)"
  check_recording "$WORK/gui" 5
  # A folder that holds a recording is refused, with a message naming it.
  out=$(SIGHTLINE_NO_DIALOGS=1 xvfb-run -a "$GUI" --record "$WORK/gui" --quit-after-s 3 2>&1); rc=$?
  [ $rc -ne 0 ] || fail "recording twice into one folder was accepted"
  echo "$out" | grep -q "already holds a recording" || fail "no clear message: $out"
else
  echo "(GUI part skipped: no sightline or xvfb-run)"
fi
echo "PASS"
