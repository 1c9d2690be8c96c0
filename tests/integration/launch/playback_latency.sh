#!/usr/bin/env bash
# A played-back run reports its own processing latency, not the recording's age. The shipped real-time pipeline
# replays a simulated sequence while usvt-record records what ingest publishes; then the pipeline without ingest
# (sync, detect, cluster, track) runs again on the same domain and usvt-play plays the recording into it. The
# recorded samples carry the first run's source stamps (usvt-play keeps their bytes), seconds old by then; the
# stages measure from when usvt-play wrote them, so every stage's latency in the launcher's summary must be well
# under a second (it used to be the recording's age).
# MODE lockstep: the replay goes into the lockstep pipeline without ingest (deploy/pipeline-lockstep.yaml) with
# `usvt-play --lockstep`, and the run ends when the tracker has tracked the sequence.
# Usage: playback_latency.sh BUILD_DIR SOURCE_DIR DOMAIN_ID [MODE: realtime (default) | lockstep]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; mode=${4:-realtime}
work=$(mktemp -d)
launch_pid= record_pid= play_pid=
# shellcheck source=common.sh
source "$(dirname "$0")/common.sh"
cleanup() {
  for p in $play_pid $record_pid; do kill -9 "$p" 2>/dev/null || true; done
  [ -n "$launch_pid" ] && stop_launcher "$launch_pid"
  rm -rf "$work"
}
trap cleanup EXIT
dds=(--dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain")
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames 150 --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
# wait_for_log FILE PATTERN SECONDS: until PATTERN is in FILE.
wait_for_log() {
  local deadline=$((SECONDS + $3))
  until grep -q "$2" "$1" 2>/dev/null || [ $SECONDS -ge $deadline ]; do sleep 0.1; done
  grep -q "$2" "$1" 2>/dev/null || fail "no '$2' in $(basename "$1") within $3 s"
}

# 1. The recording: what ingest publishes during a real-time run of the shipped pipeline.
topics='usvt/(camera|radar|gps|imu)/.*|usvt/control/(sequence|end_of_sequence)'
"$build/services/tools/record/usvt-record" --regex "$topics" --out "$work/run.mcap" "${dds[@]}" \
  >"$work/record.txt" 2>&1 &
record_pid=$!
recorded_at=$(date +%s%N)
mkdir -p "$work/logs"
"$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline.yaml" --no-table \
  --config-dir "$src/deploy/config" "${dds[@]}" --log-level info --log-dir "$work/logs" --var dataset="$work/data" --var seq="$seq_name" \
  --var out="$work/tracks1.txt" 2>"$work/launch.log" &
launch_pid=$!
wait_for_log "$work/logs/track.log" "end of sequence" 60
kill -INT "$launch_pid"
rc=0
wait_bounded "$launch_pid" 60 stop_launcher || rc=$?
launch_pid=
[ $rc -eq 0 ] || fail "usvt-launch exited $rc after the recorded run"
kill -INT "$record_pid"
rc=0
wait_bounded "$record_pid" 30 || rc=$?
record_pid=
[ $rc -eq 0 ] || { cat "$work/record.txt"; fail "usvt-record exited $rc"; }
"$build/services/tools/record/usvt-record" info "$work/run.mcap" >"$work/info.txt" ||
  { cat "$work/info.txt"; fail "usvt-record info failed"; }
grep -q "usvt/camera/image" "$work/info.txt" || { cat "$work/info.txt"; fail "no camera images recorded"; }

# 2. The replay: the pipeline without ingest, fed by usvt-play.
pipeline="$src/deploy/pipeline.yaml" launch_args=(--no-table) play_args=()
if [ "$mode" = lockstep ]; then
  pipeline="$src/deploy/pipeline-lockstep.yaml" launch_args=(--exit-when track) play_args=(--lockstep)
fi
sed -e 's/^  order: \[sync, detect, cluster, track, ingest\]$/  order: [sync, detect, cluster, track]/' \
  -e '/^    ingest:$/,$d' "$pipeline" >"$work/pipeline.yaml"
grep -q "order: \[sync, detect, cluster, track\]$" "$work/pipeline.yaml" &&
  ! grep -q "usvt-ingest" "$work/pipeline.yaml" || fail "could not take ingest out of the pipeline"
mv "$work/launch.log" "$work/launch1.log"
rm -rf "$work/logs"
"$build/services/tools/launch/usvt-launch" "$work/pipeline.yaml" "${launch_args[@]}" \
  --config-dir "$src/deploy/config" "${dds[@]}" --log-level info --log-dir "$work/logs" --var dataset="$work/data" --var seq="$seq_name" \
  --var out="$work/tracks2.txt" 2>"$work/launch.log" &
launch_pid=$!
for stage in sync detect cluster track; do wait_for_log "$work/logs/$stage.log" "DDS domain $domain" 30; done
played_at=$(date +%s%N)
"$build/services/tools/record/usvt-play" "$work/run.mcap" "${play_args[@]}" "${dds[@]}" --wait-readers 10 \
  >"$work/play.txt" 2>&1 &
play_pid=$!
rc=0
wait_bounded "$play_pid" 60 || rc=$?
play_pid=
[ $rc -eq 0 ] || { cat "$work/play.txt"; fail "usvt-play exited $rc"; }
wait_for_log "$work/logs/track.log" "end of sequence" 30
[ "$mode" = lockstep ] || kill -INT "$launch_pid"  # lockstep: the launcher ends with the tracker
rc=0
wait_bounded "$launch_pid" 60 stop_launcher || rc=$?
launch_pid=
[ $rc -eq 0 ] || fail "usvt-launch exited $rc after the replay"
[ -s "$work/tracks2.txt" ] || fail "the replay gave no tracks"
# The age of the recording's first samples when they were played: at least the time from the start of the
# recording to the start of the replay.
age_ms=$(((played_at - recorded_at) / 1000000))
[ "$age_ms" -ge 3000 ] || fail "the recording is only $age_ms ms old: too young to tell its age from a latency"
bad=0
for stage in sync detect cluster track; do
  line=$(grep -E "^  $stage +restarts" "$work/launch.log") || fail "no summary line for $stage"
  [[ $line =~ processed\ ([0-9]+), ]] && [ "${BASH_REMATCH[1]}" -gt 0 ] || fail "$stage processed nothing: $line"
  [[ $line =~ latency\ p50\ ([0-9.]+)\ ms\ p99\ ([0-9.]+)\ ms ]] || fail "no latency for $stage: $line"
  p50=${BASH_REMATCH[1]} p99=${BASH_REMATCH[2]}
  echo "played back ($mode, $age_ms ms after the recording started): $stage latency p50 $p50 ms, p99 $p99 ms"
  # Well under a second (the recording is at least 3 s old). Lockstep: usvt-play waits for every sample's
  # acknowledgement and sync holds a frame until the samples after it came, so about 200 ms more.
  bound50=250 bound99=750
  [ "$mode" = lockstep ] && bound50=400 bound99=800
  awk -v a="$p50" -v b="$p99" -v c="$bound50" -v d="$bound99" 'BEGIN { exit !(a < c && b < d) }' || {
    echo "$stage: latency p50 $p50 ms p99 $p99 ms: not the processing latency"
    bad=1
  }
done
[ $bad -eq 0 ] || fail "a played-back run reports more than its processing latency"
