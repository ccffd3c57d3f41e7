#!/usr/bin/env bash
# `sightline` (the GUI) with no display: --help and --version work (arguments
# are parsed before any window system is touched), a wrong option is one clear
# line, and a plain start says there is no display instead of Qt aborting.
# Start-up errors name the thing once (no "source 'X': no such source 'X'").
set -u
fail() { echo "FAIL: $*"; exit 1; }
GUI="${GUI:-$(dirname "$CLI")/sightline}"
if [ ! -x "$GUI" ]; then echo "PASS (skipped: no GUI built at $GUI)"; exit 0; fi
nodisplay() { env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM "$GUI" "$@"; }
out=$(nodisplay --help 2>&1); rc=$?
[ $rc -eq 0 ] || fail "--help exited $rc: $out"
echo "$out" | grep -q -- "--record" || fail "--help does not list --record: $out"
echo "$out" | grep -q -- "--source" || fail "--help does not list --source"
out=$(nodisplay --version 2>&1); rc=$?
[ $rc -eq 0 ] || fail "--version exited $rc: $out"
echo "$out" | grep -Eq "^sightline [0-9]+\.[0-9]+" || fail "--version printed: $out"
out=$(nodisplay --no-such-option 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a wrong option exited $rc (expected 2): $out"
echo "$out" | grep -q "no-such-option" || fail "the wrong option is not named: $out"
out=$(nodisplay --mode sideways 2>&1); rc=$?
[ $rc -eq 2 ] || fail "--mode sideways exited $rc"
echo "$out" | grep -q -- "--mode" || fail "bad --mode not explained: $out"
out=$(nodisplay 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a start without a display exited $rc (expected 2): $out"
echo "$out" | grep -q "no display" || fail "no 'no display' message: $out"
# With a platform but a missing source: one message, the path named once, no crash.
out=$(QT_QPA_PLATFORM=offscreen "$GUI" --source "$WORK/missing-folder" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "a missing source exited $rc (expected 2): $out"
n=$(echo "$out" | grep -o "missing-folder" | wc -l)
[ "$n" -eq 1 ] || fail "the source is named $n times: $out"
echo "PASS"
