#!/usr/bin/env bash
# Soak runs (issue 12; not part of CI): the GUI on the built-in simulator in
# autonomous mode for M wall minutes, and `sightline-cli run` for M simulated
# minutes, each sampled every 10 s. Prints, per run, the resident memory at the
# end of the first 5 minutes and at the end (growth must stay below 10 MB) and,
# for the GUI, the mean frame rate of the first and last 5 minutes (within 10 %).
#
#   scripts/soak.sh [--minutes M] [--scenario NAME] [--build DIR] [--out DIR] [--only gui|run]
#   defaults: 60 minutes, corridor, build, build-soak (ignored by git), both runs
# The run's memory is compared between its first minute of wall time (the map
# filled, about 10 simulated minutes) and its end.
set -euo pipefail
cd "$(dirname "$0")/.."
MIN=60; SCEN=corridor; BUILD=build; OUT=build-soak; ONLY=
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MIN=$2; shift 2 ;;
    --scenario) SCEN=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --only) ONLY=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "soak: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$MIN" =~ ^[0-9]+$ && "$MIN" -ge 6 ]] || { echo "soak: --minutes must be a whole number >= 6, got '$MIN'" >&2; exit 2; }
case "$ONLY" in ''|gui|run) ;; *) echo "soak: --only takes gui or run, got '$ONLY'" >&2; exit 2 ;; esac
for b in "$BUILD/app/sightline" "$BUILD/app/sightline-cli"; do
  [ -x "$b" ] || { echo "soak: $b not built (scripts/build.sh)" >&2; exit 1; }
done
mkdir -p "$OUT"
secs=$((MIN * 60))
status=0

# Resident memory (MB) of pid every 10 s into file, until it exits.
sample() {
  local pid=$1 file=$2 t0
  t0=$(date +%s)
  echo "t_s,rss_mb" >"$file"
  while kill -0 "$pid" 2>/dev/null; do
    awk -v t=$(( $(date +%s) - t0 )) '/VmRSS/ { printf "%d,%.1f\n", t, $2 / 1024 }' "/proc/$pid/status" >>"$file" 2>/dev/null || true
    sleep 10
  done
}
# "first last growth" of column col in a CSV (first = last row with t <= warm-up s, 300 by default).
summarise() {
  awk -F, -v col="$2" -v warm="${3:-300}" 'NR > 1 && $1 <= warm { first = $col } NR > 1 { last = $col }
       END { printf "%.1f %.1f %.1f\n", first, last, last - first }' "$1"
}

if [ "$ONLY" != run ]; then
echo "soak: GUI, $SCEN, autonomous, $MIN min (stats in $OUT/gui_stats.csv)"
rm -f "$OUT/gui_stats.csv"
SIGHTLINE_NO_DIALOGS=1 xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD/app/sightline" --scenario "$SCEN" \
  --no-settings --mode autonomous --quit-after-s "$secs" --stats-log "$OUT/gui_stats.csv" >"$OUT/gui.log" 2>&1 || {
  echo "soak: the GUI exited with status $?" >&2; status=1; }
read -r first last growth < <(summarise "$OUT/gui_stats.csv" 4)
fps=$(awk -F, -v end="$secs" 'NR > 1 && $1 <= 300 { a += $2; na++ } NR > 1 && $1 > end - 300 { b += $2; nb++ }
      END { printf "%.2f %.2f", na ? a / na : 0, nb ? b / nb : 0 }' "$OUT/gui_stats.csv")
echo "soak: GUI rss ${first} MB at 5 min, ${last} MB at the end (growth ${growth} MB); fps first/last 5 min: $fps"
awk -v g="$growth" 'BEGIN { exit !(g < 10) }' || { echo "soak: GUI memory grew ${growth} MB" >&2; status=1; }
fi
[ "$ONLY" != gui ] || exit $status

echo "soak: run, $SCEN, $MIN simulated min"
"$BUILD/app/sightline-cli" run --scenario "$SCEN" --minutes "$MIN" --out "$OUT/run" >"$OUT/run.log" 2>&1 &
pid=$!
sample "$pid" "$OUT/run_rss.csv"
wait "$pid" || { echo "soak: run exited with status $?" >&2; status=1; }
read -r first last growth < <(summarise "$OUT/run_rss.csv" 2 60)
echo "soak: run rss ${first} MB after 1 min, ${last} MB at the end (growth ${growth} MB); $(tail -1 "$OUT/run.log")"
awk -v g="$growth" 'BEGIN { exit !(g < 10) }' || { echo "soak: run memory grew ${growth} MB" >&2; status=1; }
exit $status
