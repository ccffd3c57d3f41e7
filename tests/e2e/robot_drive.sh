#!/usr/bin/env bash
# sightline-cli drive against sightline-cli sim-serve over loopback ARCOS:
#  1. the robot moves the commanded distance (within odometry noise) and is left stopped;
#  2. a client that goes silent mid-drive: the simulator's watchdog stops the robot in time;
#  3. a client killed mid-drive: the robot stops;
#  4. the server going away mid-drive: drive reports the loss with a non-zero exit;
#  5. nothing listening: drive fails within its connect timeout with a reason.
set -u
fail() { echo "FAIL: $*"; [ -n "${SRV:-}" ] && kill "$SRV" 2>/dev/null; exit 1; }
rm -rf "$WORK"; mkdir -p "$WORK"
field() { sed -n "s/.*\"$1\":\([-0-9.a-z]*\).*/\1/p" | tail -1; }  # last value of a numeric field
absdiff_lt() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a-b; if(d<0)d=-d; exit !(d<t)}'; }
lt() { awk -v a="$1" -v b="$2" 'BEGIN{exit !(a<b)}'; }

start_server() {  # start_server <log>
  "$CLI" sim-serve --scenario arena --port 0 --watchdog-ms 1000 --report-s 0.1 >"$1" 2>&1 &
  SRV=$!
  for _ in $(seq 100); do grep -q '"listening"' "$1" && break; sleep 0.1; done
  PORT=$(sed -n 's/.*"port":\([0-9]*\).*/\1/p' "$1" | head -1)
  [ -n "$PORT" ] || fail "sim-serve did not start: $(cat "$1")"
}

# 1. commanded distance, left stopped ------------------------------------------
start_server "$WORK/srv1.log"
x0=$(field x_m <"$WORK/srv1.log")
"$CLI" drive --link "tcp://127.0.0.1:$PORT" --protocol arcos --v 0.2 --w 0 --duration-s 2 >"$WORK/drive1.jsonl" 2>"$WORK/drive1.err" \
  || fail "drive exited $?: $(cat "$WORK/drive1.err")"
n=$(wc -l <"$WORK/drive1.jsonl")
[ "$n" -ge 15 ] || fail "expected ~10 odometry lines per second, got $n"
grep -q '^{"t_s":[-0-9.]*,"x_m":[-0-9.]*,"y_m":[-0-9.]*,"theta_rad":[-0-9.]*,"v_mps":[-0-9.]*,"w_radps":[-0-9.]*}$' "$WORK/drive1.jsonl" \
  || fail "odometry lines are not in the documented JSON form"
xo=$(field x_m <"$WORK/drive1.jsonl"); vo=$(field v_mps <"$WORK/drive1.jsonl")
absdiff_lt "$xo" 0.4 0.06 || fail "client odometry moved $xo m, commanded 0.2 m/s x 2 s = 0.4 m"
absdiff_lt "$vo" 0 0.005 || fail "client odometry still reports v=$vo after the stop"
sleep 0.5
x1=$(field x_m <"$WORK/srv1.log"); v1=$(field v_mps <"$WORK/srv1.log")
absdiff_lt "$(awk -v a="$x1" -v b="$x0" 'BEGIN{print a-b}')" 0.4 0.06 || fail "simulated robot moved $x0 -> $x1 m"
absdiff_lt "$v1" 0 0.001 || fail "simulated robot left moving at $v1 m/s"
echo "drive: client odometry $xo m, true motion $x0 -> $x1 m"

# 2. client goes silent (SIGSTOP): the watchdog stops the robot ------------------
"$CLI" drive --link "tcp://127.0.0.1:$PORT" --protocol arcos --v 0.3 --w 0 --duration-s 20 >"$WORK/drive2.jsonl" 2>&1 &
DRV=$!
sleep 1.5
kill -STOP "$DRV"
stopped_at=$(date +%s.%N)
for _ in $(seq 30); do
  sleep 0.1
  v=$(field v_mps <"$WORK/srv1.log")
  absdiff_lt "$v" 0 0.001 && break
done
elapsed=$(awk -v a="$(date +%s.%N)" -v b="$stopped_at" 'BEGIN{print a-b}')
absdiff_lt "$v" 0 0.001 || fail "robot still moving ($v m/s) 3 s after its client went silent"
lt "$elapsed" 2.5 || fail "watchdog (1 s) took ${elapsed} s to stop the robot"
[ "$(field watchdog_stops <"$WORK/srv1.log")" -ge 1 ] || fail "server did not count a watchdog stop"
kill -KILL "$DRV" 2>/dev/null; wait "$DRV" 2>/dev/null
echo "watchdog stopped the robot ${elapsed} s after the client went silent"

# 3. client killed mid-drive: the robot stops -----------------------------------
sleep 0.3
"$CLI" drive --link "tcp://127.0.0.1:$PORT" --protocol arcos --v 0.3 --w 0.2 --duration-s 20 >"$WORK/drive3.jsonl" 2>&1 &
DRV=$!
sleep 1.5
v=$(field v_mps <"$WORK/srv1.log")
lt 0.1 "$v" || fail "robot not moving during the third drive (v=$v)"
kill -KILL "$DRV"; wait "$DRV" 2>/dev/null
sleep 0.5
v=$(field v_mps <"$WORK/srv1.log")
absdiff_lt "$v" 0 0.001 || fail "robot still moving ($v m/s) after its client was killed"
grep -q '"client":false' <(tail -1 "$WORK/srv1.log") || fail "server still thinks a client is connected"

# 4. the server goes away: drive reports the loss --------------------------------
"$CLI" drive --link "tcp://127.0.0.1:$PORT" --protocol arcos --v 0.2 --w 0 --duration-s 20 >"$WORK/drive4.jsonl" 2>"$WORK/drive4.err" &
DRV=$!
sleep 1.5
kill -TERM "$SRV"; wait "$SRV" 2>/dev/null; SRV=
for _ in $(seq 30); do kill -0 "$DRV" 2>/dev/null || break; sleep 0.1; done
kill -0 "$DRV" 2>/dev/null && { kill -KILL "$DRV"; fail "drive did not notice the lost link within 3 s"; }
wait "$DRV"; rc=$?
[ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "drive exit code $rc after the link was lost"
grep -qi "lost" "$WORK/drive4.err" || fail "drive did not report the loss: $(cat "$WORK/drive4.err")"

# 5. nothing listening -------------------------------------------------------------
out=$("$CLI" drive --link "tcp://127.0.0.1:$PORT" --protocol arcos --v 0.1 --duration-s 1 --connect-timeout-s 2 2>&1); rc=$?
[ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "drive to a closed port: exit $rc"
echo "$out" | grep -qi "connect" || fail "no reason given: $out"
out=$("$CLI" drive --link "tcp://127.0.0.1" --protocol arcos --duration-s 1 2>&1); rc=$?
[ $rc -ne 0 ] && echo "$out" | grep -qi "port" || fail "malformed URI not refused clearly: $out"
out=$("$CLI" sim-serve --scenario no-such-world 2>&1); rc=$?
[ $rc -ne 0 ] && echo "$out" | grep -qi "scenario" || fail "bad scenario not refused clearly: $out"
"$CLI" drive --help >/dev/null || fail "drive --help"
"$CLI" sim-serve --help >/dev/null || fail "sim-serve --help"
echo "PASS"
