#!/usr/bin/env bash
# The CLI contract: --help and --version work; bad arguments and bad inputs
# give a non-zero exit and a one-line reason, never a crash.
set -u
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"
"$CLI" --version | grep -q "sightline-cli" || fail "--version"
for c in render process eval report learn-floor sim-serve drive; do
  "$CLI" $c --help >/dev/null || fail "$c --help"
done
expect_error() {  # expect_error "<grep pattern>" args...
  local pat=$1; shift
  out=$("$CLI" "$@" 2>&1); rc=$?
  [ $rc -ne 0 ] || fail "expected non-zero exit: $*"
  [ $rc -lt 128 ] || fail "crashed (rc=$rc): $*"
  echo "$out" | grep -qi -- "$pat" || fail "expected '$pat' in: $out"
}
expect_error "unknown command" frobnicate
expect_error "required" render --frames 3
expect_error "scenario" render --scenario no-such-scenario --frames 2 --out "$WORK/r"
expect_error "frames" render --scenario corridor --frames -3 --out "$WORK/r"
expect_error "camera" process --camera "$WORK/missing.yaml" --input "$WORK" --out "$WORK/p"
printf 'image_width: 640\nimage_height: 480\n' > "$WORK/bad.yaml"
expect_error "camera_name" process --camera "$WORK/bad.yaml" --input "$WORK" --out "$WORK/p"
"$CLI" render --scenario corridor --frames 2 --out "$WORK/r" >/dev/null || fail "render"
expect_error "unknown parameter" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p" --set nope.key=1
expect_error "outside" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p" --set edge.blur_passes=1000
mkdir -p "$WORK/empty"
expect_error "no image files" process --camera "$WORK/r/camera.yaml" --input "$WORK/empty" --out "$WORK/p"
echo '{ broken' > "$WORK/bad_preset.json"
expect_error "preset" process --camera "$WORK/r/camera.yaml" --input "$WORK/r/images" --out "$WORK/p" --preset "$WORK/bad_preset.json"
expect_error "contacts.csv" eval --pred "$WORK/empty" --gt "$WORK/r"
# An unreadable image in a folder is skipped with a warning, the rest processed.
cp -r "$WORK/r/images" "$WORK/imgs"; echo "not a png" > "$WORK/imgs/000000_bad.png"
out=$("$CLI" process --camera "$WORK/r/camera.yaml" --input "$WORK/imgs" --out "$WORK/p2" 2>&1) || fail "process with one bad image: $out"
echo "$out" | grep -q "warning" || fail "expected a warning for the bad image"
[ -f "$WORK/p2/masks/000001.png" ] || fail "good frames were not processed"
echo "PASS"
