#!/usr/bin/env bash
# The shipped lockstep pipeline (deploy/pipeline-lockstep.yaml: max_restarts 0, ingest restart: never) with one
# stage SIGKILLed mid-replay: the run cannot finish, so usvt-launch stops every stage and exits within a bounded
# time, naming the stage: 1, or 137 (the --exit-when stage's own status) for the tracker (it used to wait forever
# for the tracker and exit 0 on Ctrl-C). A killed tracker leaves its tracks file as a prefix of the undisturbed
# run's (usvt-run, byte for byte) that holds every frame whose tracks were published (it used to be empty).
# Usage: shipped_lockstep_fault.sh BUILD_DIR SOURCE_DIR DOMAIN_ID STAGE
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; stage=${4:?stage}
work=$(mktemp -d)
launch_pid= spy_pid=
cleanup() {
  for p in $spy_pid $launch_pid; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
frames=3000  # about 3 s of lockstep replay: the kill lands mid-run
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
fail() {
  echo "FAIL: $*"
  cat "$work/launch.log"
  for log in "$work"/logs/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 15 "$log"; }; done
  exit 1
}
# The event the kill waits for: 30 track lists on the bus.
"$build/services/tools/spy/usvt-spy" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --timeout-ms 60000 echo usvt/track/tracks --count 30 --field header.frame >"$work/spy.txt" 2>"$work/spy.log" &
spy_pid=$!
"$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline-lockstep.yaml" --exit-when track \
  --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level info --log-dir "$work/logs" \
  --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" 2>"$work/launch.log" &
launch_pid=$!
# wait_bounded PID SECONDS: the exit status; 124 (after SIGKILL) if the process outlives SECONDS.
wait_bounded() {
  local pid=$1 deadline=$((SECONDS + $2))
  while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
  if kill -0 "$pid" 2>/dev/null; then
    kill -9 "$pid"
    wait "$pid" 2>/dev/null || true
    return 124
  fi
  wait "$pid"
}
rc=0
wait_bounded "$spy_pid" 60 || rc=$?
spy_pid=
[ $rc -eq 0 ] || fail "no 30 track lists within 60 s (spy exit $rc)"
pid=$(sed -n "s/.*started $stage (pid \([0-9]*\)).*/\1/p" "$work/launch.log" | head -1)
[ -n "$pid" ] || fail "no pid of $stage in the launcher's log"
kill -9 "$pid"
killed_s=$SECONDS
rc=0
wait_bounded "$launch_pid" 60 || rc=$?
launch_pid=
took=$((SECONDS - killed_s))
expected=1
[ "$stage" = track ] && expected=137
[ $rc -ne 124 ] || fail "usvt-launch still ran 60 s after $stage was killed"
[ $rc -eq $expected ] || fail "usvt-launch exited $rc after $stage was killed (expected $expected)"
grep -q "stage '$stage' failed (killed by SIGKILL, " "$work/launch.log" || fail "the launcher did not name $stage"
grep -q "stage 'track' finished" "$work/launch.log" && fail "the replay ended before the kill"
grep -q "usvt-launch: summary" "$work/launch.log" || fail "no summary"
grep -q "lockstep mode" "$work/launch.log" || fail "the launcher does not say lockstep mode"
grep -q "live mode" "$work/launch.log" && fail "the launcher says live mode for a lockstep pipeline"
if [ "$stage" = track ]; then
  "$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
    --config-dir "$src/deploy/config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
  reference="$work/inproc/$seq_name.txt"
  size=$(stat -c %s "$work/tracks.txt")
  [ "$size" -gt 0 ] || fail "the killed tracker left an empty tracks file"
  cmp -n "$size" "$work/tracks.txt" "$reference" || fail "the tracks file is not a prefix of the undisturbed run's"
  seen=$(sed -n 's/^\([0-9][0-9]*\)$/\1/p' "$work/spy.txt" | sort -n | tail -1)
  [ -n "$seen" ] || fail "no frame numbers from the spy: $(head -3 "$work/spy.txt")"
  need=$(awk -F, -v f="$seen" '$1 + 0 <= f' "$reference" | wc -l)
  have=$(wc -l <"$work/tracks.txt")
  [ "$have" -ge "$need" ] || fail "$have rows on disk, but the $need rows up to frame $seen were published"
  echo "killed tracker: $have rows on disk (a prefix of the undisturbed run's $(wc -l <"$reference")), the $need" \
    "up to frame $seen seen on the bus among them"
fi
echo "shipped lockstep pipeline, SIGKILL to $stage: usvt-launch exit $rc after ${took} s:" \
  "$(grep -o "stage '$stage' failed.*" "$work/launch.log" | tail -1)"
