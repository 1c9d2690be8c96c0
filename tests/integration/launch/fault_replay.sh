#!/usr/bin/env bash
# Kill one stage with SIGKILL mid-replay under usvt-launch: the launcher restarts it, the others neither crash nor
# hang, the run completes, track ids are never handed out twice, and the frames the fault cost are reported.
# Usage: fault_replay.sh BUILD_DIR SOURCE_DIR DOMAIN_ID STAGE [KILL_AT_S]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; stage=${4:?stage}; kill_at=${5:-3.5}
work=$(mktemp -d)
spy_pid=
cleanup() {
  [ -n "$spy_pid" ] && kill -TERM "$spy_pid" 2>/dev/null && wait "$spy_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
frames=150
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 640 --height 360 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)

# Rematch measurement: a spy reads the killed stage's output topic with each sample's source timestamp.
declare -A output_topic=([ingest]=usvt/camera/image [sync]=usvt/sync/frame [detect]=usvt/detect/detections
                         [cluster]=usvt/cluster/clusters [track]=usvt/track/tracks)
timeout 100 "$build/services/tools/spy/usvt-spy" --dds-config "$src/deploy/cyclonedds/loopback.xml" \
  --domain "$domain" --timeout-ms 60000 echo "${output_topic[$stage]}" --info --field header.seq \
  >"$work/output.jsonl" 2>"$work/spy.log" &
spy_pid=$!

set +e
timeout 90 "$build/services/tools/launch/usvt-launch" "$src/tests/integration/launch/faults.yaml" \
  --config-dir "$src/deploy/config" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --log-level warn --log-dir "$work/logs" --exit-when track --kill "$stage@$kill_at" \
  --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" 2>"$work/launch.log"
rc=$?
set -e
fail() {
  echo "FAIL: $*"
  cat "$work/launch.log"
  for log in "$work"/logs/*.log; do echo "--- $(basename "$log")"; tail -n 15 "$log"; done
  exit 1
}
[ $rc -eq 0 ] || fail "usvt-launch exited with $rc"
grep -q "SIGKILL to $stage" "$work/launch.log" || fail "the fault was not injected"
grep -Eq "^  $stage +restarts 1," "$work/launch.log" || fail "$stage was not restarted exactly once"
for other in sync detect cluster track ingest; do
  [ "$other" = "$stage" ] && continue
  grep -Eq "^  $other +restarts 0, last exit 0," "$work/launch.log" || fail "$other crashed or did not stop cleanly"
done
[ -s "$work/tracks.txt" ] || fail "no tracks written"
# Ids: no (frame, id) twice, frames never go back, and ids are handed out in increasing order of first use.
awk -F, -v frames=$frames -v stage="$stage" '
  { key = $1 "," $2; if (key in seen) { print "duplicate row " key; bad = 1 } seen[key] = 1
    if ($1 + 0 < last) { print "frame " $1 " after " last; bad = 1 } last = $1 + 0; covered[$1] = 1
    if (!($2 in first)) { first[$2] = NR; if ($2 + 0 < max_new) { print "id " $2 " handed out after " max_new; bad = 1 }
                          max_new = $2 + 0 } }
  END { n = 0; for (f in covered) n++
        printf "fault: SIGKILL to %s mid-replay cost %d of %d frames with tracks (%d covered)\n", stage, frames - n,
               frames, n
        if (n < frames / 2) { print "too few frames tracked"; bad = 1 }
        exit bad }' "$work/tracks.txt" || fail "track ids or frames inconsistent"

# Rematch bound: from the restarted process's start (the launcher's "started again" line) to the first sample on
# its output topic that a peer (the spy) received from it. An upper bound of the time its endpoints need to be
# matched again: the sample also waits for the stage's inputs.
kill -TERM "$spy_pid" 2>/dev/null && wait "$spy_pid" 2>/dev/null || true
spy_pid=
log_time_ns() {  # the spdlog timestamp of the first launch.log line matching $1, as ns since 1970
  local stamp
  stamp=$(grep -m1 "$1" "$work/launch.log" | sed -n 's/^\[\([0-9-]* [0-9:.]*\)\].*/\1/p')
  [ -n "$stamp" ] && date -d "$stamp" +%s%N
}
killed_ns=$(log_time_ns "SIGKILL to $stage" || true)
restart_ns=$(log_time_ns "$stage started again" || true)
sed -n 's/^{"source_timestamp_ns":\([0-9]*\),.*/\1/p' "$work/output.jsonl" >"$work/output_stamps.txt"
first_after=$(awk -v t="$restart_ns" '$1 > t { print; exit }' "$work/output_stamps.txt")
last_before=$(awk -v t="$killed_ns" '$1 <= t { last = $1 } END { print last }' "$work/output_stamps.txt")
if [ -z "$restart_ns" ] || [ -z "$first_after" ]; then
  echo "rematch: $stage: no ${output_topic[$stage]} sample after the restart was seen"
else
  awk -v stage="$stage" -v topic="${output_topic[$stage]}" -v rematch=$((first_after - restart_ns)) \
    -v outage=$((first_after - ${last_before:-$killed_ns})) \
    'BEGIN { printf "rematch: %s: first %s sample %.3f s after the restarted process started (output gap %.3f s)\n",
                    stage, topic, rematch / 1e9, outage / 1e9 }'
fi
