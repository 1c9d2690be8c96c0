#!/usr/bin/env bash
# Lockstep flow control through the five processes under usvt-launch (deploy/pipeline-lockstep.yaml): ingest
# never has more than WINDOW camera frames in flight beyond the tracker's last output (its health counter
# max_frames_in_flight, printed by usvt-launch), no credit ever times out, nothing is dropped, and the tracks
# are byte-identical to the in-process runner's. Optional LOOP_PASSES: replay the sequence that many times in
# one lockstep stream and check every pass is tracked.
# Usage: flow_window.sh BUILD_DIR SOURCE_DIR DOMAIN_ID WINDOW [LOOP_PASSES]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; window=${4:?window}; passes=${5:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
frames=120
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 640 --height 360 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
config="$src/deploy/config"
fail() {
  echo "FAIL: $*"
  cat "$work/launch.log"
  for log in "$work"/logs/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 15 "$log"; }; done
  exit 1
}

pipeline="$src/deploy/pipeline-lockstep.yaml"
if [ "$passes" -gt 1 ]; then
  # The same pipeline with ingest looping (continued stream, one end-of-sequence after the last pass).
  sed "s/--flow-window, \"{flow_window}\"/--flow-window, \"{flow_window}\", --passes, \"$passes\"/" \
    "$pipeline" >"$work/pipeline.yaml"
  grep -q -- "--passes" "$work/pipeline.yaml" || fail "could not add --passes to the pipeline file"
  pipeline="$work/pipeline.yaml"
fi
set +e
timeout 100 "$build/services/tools/launch/usvt-launch" "$pipeline" --config-dir "$config" \
  --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level info --log-dir "$work/logs" \
  --exit-when track --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" \
  --var flow_window="$window" 2>"$work/launch.log"
rc=$?
set -e
[ $rc -eq 0 ] || fail "usvt-launch exited with $rc"
line=$(grep -E "^  ingest " "$work/launch.log") || fail "no summary line for ingest"
[[ $line =~ flow\ window\ ([0-9]+)\ frames:\ max\ ([0-9]+)\ in\ flight,\ ([0-9]+)\ credit\ timeouts,\ ([0-9]+)\ uncredited ]] ||
  fail "ingest reported no flow-control counters: $line"
reported=${BASH_REMATCH[1]} max=${BASH_REMATCH[2]} timeouts=${BASH_REMATCH[3]} uncredited=${BASH_REMATCH[4]}
[ "$reported" -eq "$window" ] || fail "window $reported reported, $window asked for"
[ "$max" -ge 1 ] && [ "$max" -le "$window" ] || fail "$max frames in flight with a window of $window"
[ "$timeouts" -eq 0 ] || fail "$timeouts credit timeouts"
[ "$uncredited" -eq 0 ] || fail "$uncredited frames went out without credit"
# The sum of the stages' drop counters (a summary line without one is an error, not a zero).
drops=$(grep -E "^  " "$work/launch.log" | sed -E 's/.*dropped ([0-9]+),.*/\1/' |
  awk '/^[0-9]+$/ { sum += $1; next } { exit 1 } END { print sum + 0 }') ||
  fail "a summary line without a drop counter"
[ "$drops" -eq 0 ] || fail "$drops samples dropped"

if [ "$passes" -eq 1 ]; then
  "$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
    --config-dir "$config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
  cmp "$work/inproc/$seq_name.txt" "$work/tracks.txt" || fail "lockstep tracks differ from usvt-run"
else
  # Every pass tracked: the frame index goes back to a low value once per pass boundary, ids never repeat
  # within a frame, and ids are handed out in increasing order.
  awk -F, -v passes="$passes" '
    $1 + 0 < last { wraps++ } { last = $1 + 0; key = wraps "," $1 "," $2; if (key in seen) { print "duplicate " key; bad = 1 }
      seen[key] = 1; if (!($2 in first)) { first[$2] = 1; if ($2 + 0 < max_id) { print "id " $2 " after " max_id; bad = 1 }
      max_id = $2 + 0 } }
    END { if (wraps + 1 != passes) { print wraps + 1 " passes in the tracks, " passes " replayed"; bad = 1 } exit bad }' \
    "$work/tracks.txt" || fail "looped tracks inconsistent"
fi
echo "flow window $window (passes $passes): at most $max frames in flight, 0 credit timeouts, 0 dropped$(
  [ "$passes" -eq 1 ] && echo ", tracks identical to usvt-run")"
