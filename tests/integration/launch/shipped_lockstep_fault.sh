#!/usr/bin/env bash
# The shipped lockstep pipeline (deploy/pipeline-lockstep.yaml: max_restarts 0, ingest restart: never) with one
# stage SIGKILLed mid-replay: the run cannot finish, so usvt-launch stops every stage and exits within a bounded
# time, naming the stage: 1, or 137 (the --exit-when stage's own status) for the tracker (it used to wait forever
# for the tracker and exit 0 on Ctrl-C). A killed tracker leaves its tracks file as a prefix of the undisturbed
# run's (usvt-run, byte for byte) that holds every frame whose tracks were published (it used to be empty).
# FAULT stop: SIGSTOP for 5 s, then SIGCONT, instead of SIGKILL. Lockstep back-pressure holds the others while
# the stage is stopped, so the run completes (exit 0, no restart) and the tracks equal the undisturbed run's frame
# for frame: no frame lost, none twice, and the launcher's summary shows no loss either.
# Usage: shipped_lockstep_fault.sh BUILD_DIR SOURCE_DIR DOMAIN_ID STAGE [FAULT: kill (default) | stop]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; stage=${4:?stage}; fault=${5:-kill}
work=$(mktemp -d)
launch_pid= spy_pid=
# shellcheck source=common.sh
source "$(dirname "$0")/common.sh"
cleanup() {
  [ -n "$spy_pid" ] && kill -9 "$spy_pid" 2>/dev/null
  [ -n "$launch_pid" ] && stop_launcher "$launch_pid"
  rm -rf "$work"
}
trap cleanup EXIT
frames=3000  # about 3 s of lockstep replay: the fault lands mid-run
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
# The event the fault waits for: 30 track lists on the bus.
"$build/services/tools/spy/usvt-spy" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --timeout-ms 60000 echo usvt/track/tracks --count 30 --field header.frame >"$work/spy.txt" 2>"$work/spy.log" &
spy_pid=$!
"$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline-lockstep.yaml" --exit-when track \
  --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level info --log-dir "$work/logs" \
  --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" 2>"$work/launch.log" &
launch_pid=$!
rc=0
wait_for_spy "$spy_pid" "$launch_pid" 60 || rc=$?
spy_pid=
[ $rc -eq 0 ] || fail "no 30 track lists within 60 s (spy exit $rc)"
pid=$(stage_pid "$stage")
[ -n "$pid" ] || fail "no pid of $stage in the launcher's log"
inject_fault "$fault" "$pid"
fault_s=$SECONDS
rc=0
bound=60
[ "$fault" = stop ] && bound=120  # the rest of the replay
wait_bounded "$launch_pid" $bound stop_launcher || rc=$?
launch_pid=
took=$((SECONDS - fault_s))
grep -q "usvt-launch: summary" "$work/launch.log" || fail "no summary"
grep -q "lockstep mode" "$work/launch.log" || fail "the launcher does not say lockstep mode"
grep -q "live mode" "$work/launch.log" && fail "the launcher says live mode for a lockstep pipeline"
if [ "$fault" = stop ]; then
  [ $rc -ne 124 ] || fail "usvt-launch still ran $bound s after $stage was stopped 5 s (the run never ended)"
  [ $rc -eq 0 ] || fail "usvt-launch exited $rc after $stage was stopped 5 s (expected 0)"
  grep -q "stage 'track' finished" "$work/launch.log" || fail "the tracker did not finish"
  grep -q "$stage started again" "$work/launch.log" && fail "$stage was restarted after SIGSTOP"
  "$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
    --config-dir "$src/deploy/config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
  lost=$(summary_lost_total)
  awk -F, -v stage="$stage" -v took="$took" -v ref="$work/inproc/$seq_name.txt" -v lost="$lost" '
    BEGIN { while ((getline line < ref) > 0) { split(line, c, ","); want[c[1] + 0] = want[c[1] + 0] line "\n" } }
    { key = $1 "," $2; if (key in seen) { print "duplicate row " key; bad = 1 } seen[key] = 1
      if ($1 + 0 < last) { print "frame " $1 " after " last; bad = 1 }
      last = $1 + 0; got[$1 + 0] = got[$1 + 0] $0 "\n" }
    END { frames = 0; missing = 0; differ = 0
          for (f in want) { frames++; if (!(f in got)) missing++; else if (got[f] != want[f]) differ++ }
          for (f in got) if (!(f in want)) { print "frame " f " is not in the undisturbed run"; bad = 1 }
          printf "fault: SIGSTOP 5 s to %s in the shipped lockstep pipeline: %d of the undisturbed run'"'"'s %d" \
                 " frames with tracks missing, %d tracked differently; the run ended %d s after SIGCONT;" \
                 " the summary shows %d lost\n", stage, missing, frames, differ, took, lost
          if (missing + differ > 0) { print "lockstep lost or changed frames to a SIGSTOP"; bad = 1 }
          if (lost > 0) { print "the summary shows losses, but no frame was lost"; bad = 1 }
          exit bad }' "$work/tracks.txt" || fail "track rows inconsistent"
  echo "summary: $stage $(summary_losses "$stage")"
  exit 0
fi
expected=1
[ "$stage" = track ] && expected=137
[ $rc -ne 124 ] || fail "usvt-launch still ran 60 s after $stage was killed"
[ $rc -eq $expected ] || fail "usvt-launch exited $rc after $stage was killed (expected $expected)"
grep -q "stage '$stage' failed (killed by SIGKILL, " "$work/launch.log" || fail "the launcher did not name $stage"
grep -q "stage 'track' finished" "$work/launch.log" && fail "the replay ended before the kill"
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
