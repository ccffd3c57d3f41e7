# Sourced by bad_input_corpus.sh (LOADERS=gui): the bad-input corpus through
# the GUI's loaders. Not a test of its own (not *.sh): CTest runs it through
# bad_input_corpus_gui.sh. Uses fail, BAD, good, WORK and $WORK/render.
GUI="${GUI:-$(dirname "$CLI")/sightline}"
if ! [ -x "$GUI" ] || ! command -v xvfb-run >/dev/null; then
  echo "(GUI loaders skipped: no $GUI or no xvfb-run)"
  return 0 2>/dev/null || exit 0
fi
# On the display the test already has (CTest under xvfb-run), else one X server
# per run: xvfb-run -a run by several tests at once can race for a display.
if [ -n "${DISPLAY:-}" ]; then xrun=(); else xrun=(xvfb-run -a -s "-screen 0 1280x800x24"); fi
gui() {  # a GUI run: its stderr in $err (less Mesa / Qt noise that is not the program's), its status in $rc
  local e
  e=$(SIGHTLINE_NO_DIALOGS=1 timeout 60 "${xrun[@]}" "$GUI" --no-settings "$@" --quit-after-s 4 2>&1 >/dev/null); rc=$?
  err=$(printf '%s\n' "$e" | grep -v -e '^libEGL warning' -e '^MESA' -e '^QStandardPaths' -e '^$' || true)
}
# A recording folder whose poses.csv is the corpus file.
recording() {
  rm -rf "$WORK/rec"; mkdir -p "$WORK/rec"
  cp -r "$WORK/render/images" "$WORK/rec/images"
  cp "$good/camera.yaml" "$WORK/rec/camera.yaml"
  cp "$1" "$WORK/rec/poses.csv"
}
recording "$good/poses.csv"
gui --camera "$good/camera.yaml" --preset "$good/preset.json" --floor-model "$good/floor_model.yml" \
    --ground-lut "$good/ground_lut.json"
[ $rc -eq 0 ] || fail "GUI: the good files were refused (rc=$rc): $err"
gui --source "$WORK/rec"
[ $rc -eq 0 ] || fail "GUI: the good recording was refused (rc=$rc): $err"
g=0 torn=0
while IFS=$'\t' read -r file expect; do
  case "$file" in ''|'#'*) continue ;; esac
  path="$BAD/$file"
  kind=${file%%/*}
  case "$kind" in
    camera) args=(--camera "$path") ;;
    preset) args=(--preset "$path") ;;
    floor_model) args=(--floor-model "$path") ;;
    ground_lut) args=(--camera "$good/camera.yaml" --ground-lut "$path") ;;
    scenario) args=(--scenario "$path") ;;
    video) args=(--source "$path") ;;
    poses) recording "$path"; args=(--source "$WORK/rec")
           expect=${expect/$(basename "$file")/poses.csv} ;;  # the file is the recording's poses.csv now
    *) fail "unknown kind '$kind' in the manifest" ;;
  esac
  gui "${args[@]}"
  # A recording's poses.csv whose last line has no end is a recording killed
  # mid-row: the reader leaves that row out with a warning (a banner in the
  # window, not checked here) and the rest may well be good.
  if [ "$kind" = poses ] && [ -s "$path" ] && [ -n "$(tail -c1 "$path")" ] && [ $rc -eq 0 ]; then
    [ -z "$err" ] || fail "GUI $file: accepted but printed: $err"
    g=$((g + 1)); torn=$((torn + 1))
    continue
  fi
  [ $rc -ne 0 ] || fail "GUI $file: accepted (exit 0)"
  [ $rc -ne 124 ] || fail "GUI $file: hung (no answer within 60 s)"
  [ $rc -lt 128 ] || fail "GUI $file: crashed (rc=$rc): $err"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "GUI $file: expected one line on stderr, got: $err"
  case "$err" in "sightline: "*) ;; *) fail "GUI $file: not a 'sightline: ' line: $err" ;; esac
  case "$err" in *"$expect"*) ;; *) fail "GUI $file: expected '$expect' in: $err" ;; esac
  g=$((g + 1))
done < "$BAD/MANIFEST.tsv"
[ $g -ge 40 ] || fail "only $g GUI corpus runs (manifest unreadable?)"
echo "PASS ($g runs of the bad-input corpus through the GUI; $torn torn recording index accepted without its last row, as designed)"
