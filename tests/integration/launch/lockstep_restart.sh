#!/usr/bin/env bash
# The shipped lockstep pipeline (deploy/pipeline-lockstep.yaml) with restarts allowed (max_restarts 3 instead of
# 0) and one stage SIGKILLed mid-replay: usvt-launch restarts it and the run completes (the tracker ends the
# sequence and exits 0) within a bound. A restarted sync ends its streams from the end-of-sequence marker and the
# writers' sequence numbers (it used to wait for its own count of samples, which it never reaches, so the last
# frames never came and the tracker never exited). The tracks file has no (frame, id) twice and no frame going
# back; after a tracker restart no id is handed out again. The frames the fault cost (missing from the tracks
# file, or tracked differently, against usvt-run's undisturbed run) are printed and bounded by MAX_MISSING.
# Usage: lockstep_restart.sh BUILD_DIR SOURCE_DIR DOMAIN_ID STAGE MAX_MISSING
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; stage=${4:?stage}
max_missing=${5:?bound on the frames missing}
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
frames=3000  # about 3 s of lockstep replay: the kill lands mid-run
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
sed 's/^  max_restarts: 0$/  max_restarts: 3/' "$src/deploy/pipeline-lockstep.yaml" >"$work/pipeline.yaml"
grep -q '^  max_restarts: 3$' "$work/pipeline.yaml" || fail "could not allow restarts in the lockstep pipeline"
# The event the kill waits for: 30 track lists on the bus.
"$build/services/tools/spy/usvt-spy" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --timeout-ms 60000 echo usvt/track/tracks --count 30 --field header.frame >"$work/spy.txt" 2>"$work/spy.log" &
spy_pid=$!
"$build/services/tools/launch/usvt-launch" "$work/pipeline.yaml" --exit-when track --no-table \
  --config-dir "$src/deploy/config" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --log-level info --log-dir "$work/logs" --var dataset="$work/data" --var seq="$seq_name" \
  --var out="$work/tracks.txt" 2>"$work/launch.log" &
launch_pid=$!
rc=0
wait_for_spy "$spy_pid" "$launch_pid" 60 || rc=$?
spy_pid=
[ $rc -eq 0 ] || fail "no 30 track lists within 60 s (spy exit $rc)"
pid=$(stage_pid "$stage")
[ -n "$pid" ] || fail "no pid of $stage in the launcher's log"
kill -9 "$pid"
killed_s=$SECONDS
rc=0
wait_bounded "$launch_pid" 90 stop_launcher || rc=$?
launch_pid=
took=$((SECONDS - killed_s))
[ $rc -ne 124 ] || fail "usvt-launch still ran 90 s after $stage was killed (the sequence never ended)"
[ $rc -eq 0 ] || fail "usvt-launch exited $rc after $stage was killed and restarted (expected 0)"
grep -q "stage 'track' finished" "$work/launch.log" && grep -q "$stage started again" "$work/launch.log" ||
  fail "$stage was not restarted before the tracker finished"
grep -Eq "^  $stage +restarts 1," "$work/launch.log" || fail "$stage was not restarted exactly once"
[ -s "$work/tracks.txt" ] || fail "no tracks written"
# After a tracker restart: every id written before frame F (where it resumed) is at most K (its last id at
# resume), and ids at most K seen after F continue tracks alive shortly before F, or are tentative tracks of the
# snapshot (never written before F) confirmed within 30 frames of the first frame written after F.
last_id=0 resume_frame=0
if [ "$stage" = track ]; then
  line=$(grep -m1 "resumed from" "$work/logs/track.log") || fail "the restarted tracker did not resume"
  [[ $line =~ last\ id\ ([0-9]+) ]] && last_id=${BASH_REMATCH[1]}
  line=$(grep -m1 "appending to" "$work/logs/track.log") || fail "the restarted tracker does not append"
  [[ $line =~ after\ frame\ ([0-9]+) ]] && resume_frame=${BASH_REMATCH[1]}
fi
"$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
  --config-dir "$src/deploy/config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
reference="$work/inproc/$seq_name.txt"
awk -F, -v stage="$stage" -v K="$last_id" -v F="$resume_frame" -v max_missing="$max_missing" \
    -v took="$took" -v ref="$reference" '
  BEGIN { while ((getline line < ref) > 0) { split(line, cols, ","); want[cols[1] + 0] = want[cols[1] + 0] line "\n" } }
  { key = $1 "," $2; if (key in seen) { print "duplicate row " key; bad = 1 } seen[key] = 1
    if ($1 + 0 < last) { print "frame " $1 " after " last; bad = 1 } last = $1 + 0; got[$1 + 0] = got[$1 + 0] $0 "\n"
    if (F > 0 && $1 + 0 > F && R == 0) R = $1 + 0
    if (F > 0 && $1 + 0 > F && $2 + 0 <= K && !($2 in checked)) {
      checked[$2] = 1
      # Never written before F: a tentative track of the snapshot, confirmed on the first frames after the resume.
      if (($2 in last_before) ? $1 - last_before[$2] > 60 : $1 - R > 30) {
        print "id " $2 " (<= last id " K ") at frame " $1 " after the resume at " F ", last seen at " last_before[$2]
        bad = 1 } }
    if ($1 + 0 <= F) { last_before[$2] = $1 + 0; if ($2 + 0 > max_before) max_before = $2 + 0 } }
  END { frames = 0; missing = 0; differ = 0
        for (f in want) { frames++; if (!(f in got)) missing++; else if (got[f] != want[f]) differ++ }
        if (F > 0 && max_before > K) { print "id " max_before " written before the resume but last id " K; bad = 1 }
        printf "fault: SIGKILL to %s in the lockstep pipeline with restarts: %d of the undisturbed run'"'"'s %d frames" \
               " with tracks missing, %d tracked differently; the run ended %d s after the kill%s\n", stage, missing,
               frames, differ, took, (F > 0 ? " (resumed after frame " F ", last id " K ")" : "")
        if (missing > max_missing) { print missing " frames missing, more than " max_missing; bad = 1 }
        exit bad }' "$work/tracks.txt" || fail "track rows inconsistent"
grep -E "^  $stage +restarts" "$work/launch.log"
