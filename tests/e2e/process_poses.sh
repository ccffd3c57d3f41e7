#!/usr/bin/env bash
# process --poses: each frame carries its odometry pose from render's poses.csv;
# a short or malformed poses file is refused with a message naming the line.
set -u
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"
"$CLI" render --scenario corridor --frames 3 --out "$WORK/r" >/dev/null || fail "render"
"$CLI" process --help | grep -q -- "--poses" || fail "--poses missing from process --help"
"$CLI" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p" \
  --poses "$WORK/r/poses.csv" >/dev/null || fail "process --poses"
grep -q '"frames_with_pose": 3' "$WORK/p/summary.json" || fail "expected 3 frames with a pose: $(cat "$WORK/p/summary.json")"
# --diagnostics: one JSON line per frame with its pose and the colour model's figures.
[ ! -e "$WORK/p/diagnostics.jsonl" ] || fail "diagnostics.jsonl written without --diagnostics"
"$CLI" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/pd" \
  --poses "$WORK/r/poses.csv" --diagnostics >/dev/null || fail "process --diagnostics"
[ "$(wc -l < "$WORK/pd/diagnostics.jsonl")" -eq 3 ] || fail "expected 3 lines in diagnostics.jsonl"
tail -n 1 "$WORK/pd/diagnostics.jsonl" | grep -q '"frame":2' || fail "last line is not frame 2: $(tail -n 1 "$WORK/pd/diagnostics.jsonl")"
tail -n 1 "$WORK/pd/diagnostics.jsonl" | grep -q '"pose":\[' || fail "no pose in diagnostics.jsonl"
tail -n 1 "$WORK/pd/diagnostics.jsonl" | grep -q '"colour":{[^}]*"model_valid":1' || fail "no colour model figures in diagnostics.jsonl"
expect_error() {  # expect_error "<grep pattern>" args...
  local pat=$1; shift
  out=$("$CLI" "$@" 2>&1); rc=$?
  [ $rc -ne 0 ] || fail "expected non-zero exit: $*"
  [ $rc -lt 128 ] || fail "crashed (rc=$rc): $*"
  echo "$out" | grep -qi -- "$pat" || fail "expected '$pat' in: $out"
}
head -n 3 "$WORK/r/poses.csv" > "$WORK/short.csv"   # header + 2 poses for 3 frames
expect_error "line 4" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p2" --poses "$WORK/short.csv"
sed '3s/.*/1,0.1,oops,0,0/' "$WORK/r/poses.csv" > "$WORK/bad.csv"
expect_error "line 3" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p3" --poses "$WORK/bad.csv"
expect_error "cannot open" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p4" --poses "$WORK/none.csv"
echo "PASS"
