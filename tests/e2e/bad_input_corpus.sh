#!/usr/bin/env bash
# The bad-input corpus (issue 12, tests/data/bad/MANIFEST.tsv): every file goes
# through the CLI loader that reads it — camera, preset, floor model and poses
# through `process`, scenarios through `run` (a preset also through `run`),
# corrupt videos through `process --input`.
# Each must give a non-zero exit without a signal, exactly one line on stderr
# that says "error:" and names the field or the file, and must leave an output
# folder that already exists untouched (no file written, none overwritten),
# all within 60 s (OpenCV's YAML reader once looped for ever on a NUL byte).
# The GUI's loaders (LOADERS=gui, CTest e2e.bad_input_corpus_gui): the same
# files through `sightline --camera/--preset/--floor-model/--scenario`, videos
# through --source, pose files as the poses.csv of a recording folder given to
# --source, under xvfb-run with SIGHTLINE_NO_DIALOGS=1 and --no-settings. Each
# must exit non-zero without a signal within 60 s with one line on stderr,
# "sightline: ...", naming the field or the file.
# Usage: CLI=... SOURCE_DIR=... WORK=... [LOADERS="cli gui"] bash bad_input_corpus.sh
#   LOADERS: cli (default), gui, or both; GUI=path (default: sightline beside CLI)
set -u
LOADERS=${LOADERS:-cli}
fail() { echo "FAIL: $*"; exit 1; }
BAD="$SOURCE_DIR/tests/data/bad"
rm -rf "$WORK"; mkdir -p "$WORK/input"
good="$BAD/good"

# The output folder of every run holds files a real run writes; they must survive.
make_out() {
  rm -rf "$WORK/out"; mkdir -p "$WORK/out/masks"
  for f in contacts.csv summary.json masks/000000.png run.json; do echo "keep $f" > "$WORK/out/$f"; done
}
check_out() {
  local f
  for f in contacts.csv summary.json masks/000000.png run.json; do
    [ "$(cat "$WORK/out/$f")" = "keep $f" ] || fail "$1: '$f' in the output folder was overwritten"
  done
  [ "$(find "$WORK/out" -type f | wc -l)" -eq 4 ] || fail "$1: new files in the output folder: $(find "$WORK/out" -type f)"
}

# The good files pass the same loaders (so a failure below is the bad file's).
"$CLI" render --scenario wall-close --frames 2 --out "$WORK/render" >/dev/null 2>&1 || fail "render"
case " $LOADERS " in *" gui "*) . "$(dirname "$0")/bad_input_gui.bash" ;; esac
case " $LOADERS " in *" cli "*) ;; *) exit 0 ;; esac
out=$("$CLI" process --camera "$good/camera.yaml" --preset "$good/preset.json" --floor-model "$good/floor_model.yml" \
      --ground-lut "$good/ground_lut.json" --poses "$good/poses.csv" --input "$WORK/render/images" --out "$WORK/good_out" 2>&1) || fail "good files refused: $out"

n=0
while IFS=$'\t' read -r file expect; do
  case "$file" in ''|'#'*) continue ;; esac
  path="$BAD/$file"
  [ -f "$path" ] || fail "manifest names a missing file: $file"
  kind=${file%%/*}
  case "$kind" in
    camera) args=(process --camera "$path" --input "$WORK/input" --out "$WORK/out") ;;
    preset) args=(process --camera "$good/camera.yaml" --preset "$path" --input "$WORK/input" --out "$WORK/out") ;;
    floor_model) args=(process --camera "$good/camera.yaml" --floor-model "$path" --input "$WORK/input" --out "$WORK/out") ;;
    ground_lut) args=(process --camera "$good/camera.yaml" --ground-lut "$path" --input "$WORK/input" --out "$WORK/out") ;;
    poses) args=(process --camera "$good/camera.yaml" --poses "$path" --input "$WORK/input" --out "$WORK/out") ;;
    scenario) args=(run --scenario "$path" --minutes 0.01 --out "$WORK/out") ;;
    video) args=(process --camera "$good/camera.yaml" --input "$path" --out "$WORK/out") ;;  # no codec-library noise either
    *) fail "unknown kind '$kind' in the manifest" ;;
  esac
  for attempt in 1 2; do
    if [ $attempt = 2 ]; then
      [ "$kind" = preset ] || break
      args=(run --scenario wall-close --minutes 0.01 --preset "$path" --out "$WORK/out")  # the other loader of presets
    fi
    make_out
    err=$(timeout 60 "$CLI" "${args[@]}" 2>&1 >/dev/null); rc=$?
    [ $rc -ne 0 ] || fail "$file: accepted (exit 0)"
    [ $rc -ne 124 ] || fail "$file: hung (no answer within 60 s)"
    [ $rc -lt 128 ] || fail "$file: crashed (rc=$rc): $err"
    [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "$file: expected one line on stderr, got: $err"
    case "$err" in *"error:"*) ;; *) fail "$file: no 'error:' in: $err" ;; esac
    case "$err" in *"$expect"*) ;; *) fail "$file: expected '$expect' in: $err" ;; esac
    check_out "$file"
    n=$((n + 1))
  done
done < "$BAD/MANIFEST.tsv"
[ $n -ge 40 ] || fail "only $n corpus runs (manifest unreadable?)"
echo "PASS ($n runs of the bad-input corpus)"
