#!/usr/bin/env bash
# learn-floor: a floor model learned from floor-only views is written, bad
# inputs are refused with a reason, and `process --floor-model` with it fixes
# the wall-close case (a wall fills the safe region from the first frame).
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
"$CLI" learn-floor --help >/dev/null || fail "learn-floor --help"

# Floor only: wall-close's tiled floor in a room so large that its walls stay
# at the horizon (the lower half of every view is floor).
floor_json() {  # floor_json <camera-json-or-empty>
  cat <<EOF
{
  "name": "tiles-only",
  "description": "The tiled floor of wall-close and corridor, nothing on it.",
  "floor": {"texture": "tiles", "colour": [0.74, 0.72, 0.68], "colour2": [0.42, 0.40, 0.38], "scale_m": 0.30},
  "walls": [
    {"a": [-20, -20], "b": [20, -20], "height_m": 0.8},
    {"a": [20, -20], "b": [20, 20], "height_m": 0.8},
    {"a": [20, 20], "b": [-20, 20], "height_m": 0.8},
    {"a": [-20, 20], "b": [-20, -20], "height_m": 0.8}
  ]$1
}
EOF
}
floor_json "" > "$WORK/tiles.json"
floor_json ', "camera": {"width": 160, "height": 120}' > "$WORK/tiles_small.json"
"$CLI" render --scenario "$WORK/tiles.json" --frames 6 --fps 2 --out "$WORK/floor" >/dev/null || fail "render floor"

out=$("$CLI" learn-floor --input "$WORK/floor/images" --out "$WORK/model.yml" --camera "$WORK/floor/camera.yaml" 2>&1) \
  || fail "learn-floor: $out"
echo "$out" | grep -q "from 6 images" || fail "expected 6 images used: $out"
grep -q "sightline-floor-model" "$WORK/model.yml" || fail "model file lacks its format tag"
"$CLI" learn-floor --input "$WORK/floor/images" --out "$WORK/model2.yml" --space hs --region trapezoid --modes 2 \
  >/dev/null 2>&1 || fail "learn-floor --space hs --region trapezoid --modes 2"
grep -q "modes_k: 2" "$WORK/model2.yml" || fail "modes not written"

# Bad inputs.
mkdir -p "$WORK/empty"
expect_error "no image files" learn-floor --input "$WORK/empty" --out "$WORK/m.yml"
expect_error "does not exist" learn-floor --input "$WORK/missing" --out "$WORK/m.yml"
expect_error "region" learn-floor --input "$WORK/floor/images" --out "$WORK/m.yml" --region sky
expect_error "camera" learn-floor --input "$WORK/floor/images" --out "$WORK/m.yml" --camera "$WORK/missing.yaml"
"$CLI" render --scenario "$WORK/tiles_small.json" --frames 1 --out "$WORK/small" >/dev/null || fail "render small"
expect_error "camera model is" learn-floor --input "$WORK/small/images" --out "$WORK/m.yml" --camera "$WORK/floor/camera.yaml"
mkdir -p "$WORK/mixed"; cp "$WORK/floor/images/000000.png" "$WORK/mixed/a.png"; cp "$WORK/small/images/000000.png" "$WORK/mixed/b.png"
expect_error "one size" learn-floor --input "$WORK/mixed" --out "$WORK/m.yml"
mkdir -p "$WORK/junk"; echo "not a png" > "$WORK/junk/a.png"
expect_error "no floor image could be read" learn-floor --input "$WORK/junk" --out "$WORK/m.yml"
cp "$WORK/floor/images/000001.png" "$WORK/junk/b.png"
out=$("$CLI" learn-floor --input "$WORK/junk" --out "$WORK/m.yml" 2>&1) || fail "one unreadable file should be skipped: $out"
echo "$out" | grep -q "warning" || fail "expected a warning for the unreadable file: $out"
expect_error "cannot write" learn-floor --input "$WORK/floor/images" --out "$WORK/no/such/dir/m.yml"
echo "not a model" > "$WORK/bad_model.yml"
expect_error "floor model" process --camera "$WORK/floor/camera.yaml" --input "$WORK/floor/images" --out "$WORK/p" \
  --floor-model "$WORK/bad_model.yml"

# Wall-close with and without the learned model: the wall must not be called floor
# (without a model the safe-region check finds it; with one it is not floor-coloured),
# and without the check or a model it is learned as floor.
"$CLI" render --scenario wall-close --frames 3 --fps 2 --out "$WORK/wc" >/dev/null || fail "render wall-close"
"$CLI" process --camera "$WORK/wc/camera.yaml" --input "$WORK/wc/images" --out "$WORK/p0" >/dev/null 2>&1 \
  || fail "process without model"
"$CLI" process --camera "$WORK/wc/camera.yaml" --input "$WORK/wc/images" --out "$WORK/p1" \
  --floor-model "$WORK/model.yml" >/dev/null 2>&1 || fail "process with model"
ocf() { "$CLI" eval --pred "$1" --gt "$WORK/wc" | sed -n 's/^obstacle called floor *//p'; }
without=$(ocf "$WORK/p0"); with=$(ocf "$WORK/p1")
[ -n "$without" ] && [ -n "$with" ] || fail "eval gave no obstacle-called-floor rate"
"$CLI" process --camera "$WORK/wc/camera.yaml" --input "$WORK/wc/images" --out "$WORK/p2" \
  --set colour.region_check=0 >/dev/null 2>&1 || fail "process without the check"
unchecked=$(ocf "$WORK/p2")
awk -v a="$with" -v b="$without" -v c="$unchecked" 'BEGIN { exit !(a < 0.05 && b < 0.05 && c > 0.5) }' \
  || fail "the wall should be found with the model ($with) and by the check ($without), not without both ($unchecked)"
echo "PASS (wall-close obstacle called floor: without model $without, with model $with)"
