#!/usr/bin/env bash
# calibrate: intrinsics from OpenCV's sample views (when Debian's opencv-doc is
# installed), a lookup table from the camera file, `process --ground-lut` with
# it; bad boards, too few views, unreadable inputs and a board that is not
# there give one clear message, a non-zero exit, and leave the output alone.
set -u
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"
expect_error() {  # expect_error "<grep pattern>" args...
  local pat=$1; shift
  out=$("$CLI" "$@" 2>&1); rc=$?
  [ $rc -ne 0 ] || fail "expected non-zero exit: $*"
  [ $rc -lt 128 ] || fail "crashed (rc=$rc): $*"
  echo "$out" | grep -qi -- "$pat" || fail "expected '$pat' in: $out"
}
"$CLI" calibrate --help | grep -q intrinsics || fail "calibrate --help"
for w in intrinsics mount lut; do "$CLI" calibrate $w --help >/dev/null || fail "calibrate $w --help"; done
expect_error "unknown calibration" calibrate focus

# A sentinel in place of every output: a failed calibration must not touch it.
echo sentinel > "$WORK/keep.yaml"
kept() { [ "$(cat "$WORK/keep.yaml")" = sentinel ] || fail "output overwritten by a failed run: $*"; }

"$CLI" render --scenario corridor --frames 2 --out "$WORK/r" >/dev/null || fail "render"
expect_error "does not exist" calibrate intrinsics --input "$WORK/none" --board chessboard:9x6:0.025 --out "$WORK/keep.yaml"
kept "missing input"
expect_error "COLSxROWS" calibrate intrinsics --input "$WORK/r/images" --board chessboard:9x6 --out "$WORK/keep.yaml"
kept "bad board"
expect_error "unknown ArUco dictionary" calibrate intrinsics --input "$WORK/r/images" \
  --board charuco:8x6:0.03:0.022:DICT_9X9_1 --out "$WORK/keep.yaml"
expect_error "must be smaller than the square" calibrate intrinsics --input "$WORK/r/images" \
  --board charuco:8x6:0.03:0.03:DICT_4X4_50 --out "$WORK/keep.yaml"
expect_error "intrinsics only" calibrate mount --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" \
  --board charuco:8x6:0.03:0.022:DICT_4X4_50 --board-centre 0.5,0 --out "$WORK/keep.yaml"
expect_error "only 0 usable board view" calibrate intrinsics --input "$WORK/r/images" \
  --board charuco:8x6:0.03:0.022:DICT_4X4_50 --out "$WORK/keep.yaml"
kept "bad or absent ChArUco board"
# No camera is attached here: a live input that cannot be opened is one message, nothing written.
expect_error "cannot open camera '99'" calibrate intrinsics --input camera:99 --board chessboard:9x6:0.025 \
  --out "$WORK/keep.yaml"
kept "absent camera"
[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "absent camera: more than one line: $out"
expect_error "a live camera is an input of" calibrate mount --camera "$WORK/r/camera.yaml" --input camera:0 \
  --board chessboard:8x5:0.05 --board-centre 0.5,0 --out "$WORK/keep.yaml"
expect_error "only 0 usable board view" calibrate intrinsics --input "$WORK/r/images" --board chessboard:9x6:0.025 \
  --out "$WORK/keep.yaml"
kept "no board"
expect_error "no chessboard:8x5:0.05 board found" calibrate mount --camera "$WORK/r/camera.yaml" \
  --input "$WORK/r/images" --board chessboard:8x5:0.05 --board-centre 0.5,0 --out "$WORK/keep.yaml"
kept "mount without a board"
expect_error "board-centre" calibrate mount --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" \
  --board chessboard:8x5:0.05 --board-centre 0.5 --out "$WORK/keep.yaml"
expect_error "cannot open camera file" calibrate lut --camera "$WORK/none.yaml" --out "$WORK/keep.yaml"
kept "lut without camera"
expect_error "cannot open placements file" calibrate lut --boards "$WORK/none.csv" --board chessboard:8x5:0.05 \
  --out "$WORK/keep.yaml"
img=$(ls "$WORK/r/images" | head -n 1)
printf 'image,centre_x_m,centre_y_m\nimages/%s,0.5\n' "$img" > "$WORK/r/short.csv"
expect_error "line 2: expected image,centre_x_m" calibrate lut --boards "$WORK/r/short.csv" --board chessboard:8x5:0.05 \
  --out "$WORK/keep.yaml"
printf 'images/%s,0.5,0\n' "$img" > "$WORK/r/noboard.csv"
expect_error "line 1: no board found" calibrate lut --boards "$WORK/r/noboard.csv" --board chessboard:8x5:0.05 \
  --out "$WORK/keep.yaml"
expect_error "needs --board" calibrate lut --boards "$WORK/r/noboard.csv" --out "$WORK/keep.yaml"
kept "lut from boards"

SAMPLES=/usr/share/doc/opencv-doc/examples/data
if [ -f "$SAMPLES/left01.jpg" ]; then
  mkdir -p "$WORK/left" "$WORK/few"
  cp "$SAMPLES"/left0[1-9].jpg "$SAMPLES"/left1[0-4].jpg "$WORK/left/" 2>/dev/null
  echo "not an image" > "$WORK/left/left99.jpg"   # unreadable: reported, not fatal
  cp "$SAMPLES"/left01.jpg "$SAMPLES"/left02.jpg "$WORK/few/"
  expect_error "only 2 usable board view" calibrate intrinsics --input "$WORK/few" --board chessboard:9x6:0.025 \
    --out "$WORK/keep.yaml"
  kept "too few views"
  out=$("$CLI" calibrate intrinsics --input "$WORK/left" --board chessboard:9x6:0.025 --out "$WORK/left.yaml" \
        --camera-name left 2>&1) || fail "intrinsics: $out"
  echo "$out" | grep -q "left99.*unreadable" || fail "the unreadable file is not reported: $out"
  echo "$out" | grep -q "^coverage" || fail "no coverage line: $out"
  fx=$(echo "$out" | sed -n 's/^RMS .* fx \([0-9.]*\) .*/\1/p')
  awk -v f="$fx" 'BEGIN { exit !(f > 530.56 && f < 541.28) }' || fail "fx '$fx' not within 1 % of 535.92: $out"
  grep -q "camera_name: left" "$WORK/left.yaml" || fail "camera file: $(cat "$WORK/left.yaml")"
  # --views K stops the same capture loop a camera uses once K views are kept.
  out=$("$CLI" calibrate intrinsics --input "$WORK/left" --board chessboard:9x6:0.025 --views 6 \
        --out "$WORK/left6.yaml" 2>&1) || fail "intrinsics --views 6: $out"
  echo "$out" | grep -q "enough views kept: kept 6," || fail "--views 6 did not stop at 6 kept views: $out"
  echo "$out" | grep -q "RMS .* over 6 views" || fail "--views 6 did not calibrate from 6 views: $out"
  "$CLI" calibrate lut --camera "$WORK/left.yaml" --out "$WORK/left_lut.json" >/dev/null || fail "lut from left.yaml"
else
  echo "note: $SAMPLES/left01.jpg not found (Debian opencv-doc); intrinsics on real views not run"
fi

# The lookup table of the render's own camera drives `process`.
out=$("$CLI" calibrate lut --camera "$WORK/r/camera.yaml" --out "$WORK/lut.json" 2>&1) || fail "lut: $out"
echo "$out" | grep -q "nodes see the floor" || fail "lut output: $out"
"$CLI" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p" \
  --ground-lut "$WORK/lut.json" >/dev/null || fail "process --ground-lut"
grep -q '"ground.model": "lut"' "$WORK/p/summary.json" || fail "ground.model is not lut: $(cat "$WORK/p/summary.json")"
# A table made for another image size is refused.
sed 's/^image_width: .*/image_width: 320/' "$WORK/r/camera.yaml" > "$WORK/narrow.yaml"
"$CLI" calibrate lut --camera "$WORK/narrow.yaml" --out "$WORK/narrow_lut.json" >/dev/null || fail "lut narrow"
expect_error "is for 320x" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p3" \
  --ground-lut "$WORK/narrow_lut.json"
expect_error "not valid JSON" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" \
  --out "$WORK/p2" --ground-lut "$WORK/r/camera.yaml"
expect_error "not a ground lookup table" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" \
  --out "$WORK/p2" --ground-lut "$WORK/p/summary.json"
# `run` takes the table too (checked against the scenario camera's size first).
"$CLI" run --scenario corridor --minutes 0.01 --ground-lut "$WORK/lut.json" --out "$WORK/run" >/dev/null 2>&1 ||
  fail "run --ground-lut"
expect_error "is for 320x" run --scenario corridor --minutes 0.01 --ground-lut "$WORK/narrow_lut.json" --out "$WORK/run2"
# Li's four spots on file: written by `four-spot`, read back by it and by `process --four-spot`;
# a bad file is one line and leaves the output folder unmade.
out=$("$CLI" four-spot --table 2 --write-spots "$WORK/spots.json" 2>&1) || fail "four-spot --write-spots: $out"
grep -q '"format": "sightline-four-spot"' "$WORK/spots.json" || fail "spots file: $(cat "$WORK/spots.json")"
out=$("$CLI" four-spot --table 2 --spots "$WORK/spots.json" 2>&1) || fail "four-spot --spots: $out"
echo "$out" | grep -q "(from file)" || fail "four-spot --spots did not use the file: $out"
"$CLI" four-spot --write-scenarios "$WORK/li" >/dev/null || fail "four-spot --write-scenarios"
"$CLI" render --scenario "$WORK/li/li_rig.json" --frames 2 --out "$WORK/li/r" >/dev/null 2>&1 || fail "render li_rig"
"$CLI" process --camera "$WORK/li/r/camera.yaml" --input "$WORK/li/r/images" --out "$WORK/li/p" \
  --four-spot "$WORK/spots.json" >/dev/null || fail "process --four-spot"
grep -q '"ground.model": "four_spot"' "$WORK/li/p/summary.json" || fail "ground.model is not four_spot"
printf '{"format": "sightline-four-spot", "version": 1}\n' > "$WORK/short_spots.json"
expect_error "short_spots.json: field 'image_width'" process --camera "$WORK/li/r/camera.yaml" \
  --input "$WORK/li/r/images" --out "$WORK/li/p2" --four-spot "$WORK/short_spots.json"
[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "bad four-spot file: more than one line: $out"
[ ! -e "$WORK/li/p2" ] || fail "a bad four-spot file still made the output folder"
expect_error "cannot open four-spot file" four-spot --table 2 --spots "$WORK/none.json"
echo "PASS"
