#!/usr/bin/env bash
# The shipped real-time pipeline (deploy/pipeline.yaml) with one stage SIGKILLed mid-replay: usvt-launch restarts
# it, the tracker ends the sequence, and the tracks file has no (frame, id) twice, no frame going back and no id
# handed out again (a restarted tracker resumes from its state file and appends). Prints what the fault cost.
# A restarted ingest skips what it missed (--wall-epoch-ns). VARIANT without-epoch drops that flag from the
# pipeline: the restarted ingest replays from frame 1 and the tracker must refuse the frames going backwards.
# VARIANT stop: SIGSTOP for 5 s, then SIGCONT, instead of SIGKILL (no restart); the launcher's summary must show
# the samples the stopped stage lost, as its health counted them (for ingest: what its readers lost), at least as
# many losses as frames missing from the tracks, the health table the stopped stage as silent (its health
# stopped coming) and sync's status while it processes the sequence.
# Usage: shipped_realtime_fault.sh BUILD_DIR SOURCE_DIR DOMAIN_ID STAGE [FRAMES] [VARIANT]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; stage=${4:?stage}; frames=${5:-300}
variant=${6:-shipped}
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
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames "$frames" --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
pipeline="$src/deploy/pipeline.yaml"
if [ "$variant" = without-epoch ]; then
  sed 's/--wall-epoch-ns, "{replay_epoch_ns}", //' "$pipeline" >"$work/pipeline.yaml"
  ! grep -q -- --wall-epoch-ns "$work/pipeline.yaml" || fail "could not drop --wall-epoch-ns from the pipeline"
  pipeline="$work/pipeline.yaml"
fi
# The event the kill waits for: 60 track lists on the bus (about 2 s into the replay).
"$build/services/tools/spy/usvt-spy" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --timeout-ms 60000 echo usvt/track/tracks --count 60 --field header.frame >"$work/spy.txt" 2>"$work/spy.log" &
spy_pid=$!
table=(--no-table)
[ "$variant" = stop ] && table=(--health-period 1)  # the health table, for sync's status line
"$build/services/tools/launch/usvt-launch" "$pipeline" "${table[@]}" --config-dir "$src/deploy/config" \
  --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level info --log-dir "$work/logs" \
  --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" 2>"$work/launch.log" &
launch_pid=$!
rc=0
wait_for_spy "$spy_pid" "$launch_pid" 60 || rc=$?
spy_pid=
[ $rc -eq 0 ] || fail "no 60 track lists within 60 s (spy exit $rc)"
pid=$(stage_pid "$stage")
[ -n "$pid" ] || fail "no pid of $stage in the launcher's log"
fault=kill
[ "$variant" = stop ] && fault=stop
inject_fault $fault "$pid"
# The end: the tracker's "end of sequence" (it gives up frames still missing 2 s after the input went quiet).
deadline=$((SECONDS + 90))
until grep -q "end of sequence" "$work/logs/track.log" 2>/dev/null || [ $SECONDS -ge $deadline ]; do sleep 0.1; done
grep -q "end of sequence" "$work/logs/track.log" || fail "the tracker did not end the sequence within 90 s"
kill -INT "$launch_pid"
rc=0
wait_bounded "$launch_pid" 60 || rc=$?
launch_pid=
[ $rc -eq 0 ] || fail "usvt-launch exited $rc on Ctrl-C after the sequence"
if [ "$variant" = stop ]; then
  grep -q "$stage started again" "$work/launch.log" && fail "$stage was restarted after SIGSTOP"
  summary_losses "$stage" >/dev/null
  grep -Eq "^sync +[0-9]+ running .* synchronising $seq_name\$" "$work/launch.log" ||
    fail "sync's status in the health table never said it was synchronising $seq_name"
  # While it was stopped, its health stopped coming: the table must say so (it used to show it running).
  grep -Eq "^$stage +$pid running +0 silent [0-9]+s " "$work/launch.log" ||
    fail "the health table never showed $stage silent while it was stopped"
else
  grep -q "$stage started again" "$work/launch.log" || fail "$stage was not restarted"
fi
grep -q "lockstep mode" "$work/launch.log" && fail "the launcher says lockstep mode for a real-time pipeline"
[ -s "$work/tracks.txt" ] || fail "no tracks written"
# After a tracker restart: every id written before frame F (where it resumed) is at most K (its last id at
# resume), so no id is handed out again; ids at most K seen after F continue tracks alive shortly before F, or
# are tentative tracks of the snapshot (never written before F) confirmed within 30 frames of the first frame
# written after F.
last_id=0 resume_frame=0
if [ "$stage" = track ] && [ "$variant" != stop ]; then
  line=$(grep -m1 "resumed from" "$work/logs/track.log") || fail "the restarted tracker did not resume"
  [[ $line =~ last\ id\ ([0-9]+) ]] && last_id=${BASH_REMATCH[1]}
  line=$(grep -m1 "appending to" "$work/logs/track.log") || fail "the restarted tracker does not append"
  [[ $line =~ after\ frame\ ([0-9]+) ]] && resume_frame=${BASH_REMATCH[1]}
fi
"$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
  --config-dir "$src/deploy/config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
reference=$(cut -d, -f1 "$work/inproc/$seq_name.txt" | sort -u | wc -l)
fault=SIGKILL
[ "$variant" = stop ] && fault="SIGSTOP 5 s"
awk -F, -v frames="$reference" -v stage="$stage" -v fault="$fault" -v K="$last_id" -v F="$resume_frame" \
    -v missing_file="$work/missing" '
  { key = $1 "," $2; if (key in seen) { print "duplicate row " key; bad = 1 } seen[key] = 1
    if ($1 + 0 < last) { print "frame " $1 " after " last; bad = 1 } last = $1 + 0; covered[$1] = 1
    if (F > 0 && $1 + 0 > F && R == 0) R = $1 + 0
    if (F > 0 && $1 + 0 > F && $2 + 0 <= K && !($2 in checked)) {
      checked[$2] = 1
      # Never written before F: a tentative track of the snapshot, confirmed on the first frames after the resume.
      if (($2 in last_before) ? $1 - last_before[$2] > 60 : $1 - R > 30) {
        print "id " $2 " (<= last id " K ") at frame " $1 " after the resume at " F ", last seen at " last_before[$2]
        bad = 1 } }
    if ($1 + 0 <= F) { last_before[$2] = $1 + 0; if ($2 + 0 > max_before) max_before = $2 + 0 } }
  END { n = 0; for (f in covered) n++
        if (F > 0 && max_before > K) { print "id " max_before " written before the resume but last id " K; bad = 1 }
        printf "fault: %s to %s in the shipped real-time pipeline: %d of the undisturbed run'"'"'s %d frames with" \
               " tracks missing%s\n", fault, stage, frames - n, frames, (F > 0 ? " (resumed after frame " F ", last id " K ")" : "")
        print frames - n > missing_file
        exit bad }' "$work/tracks.txt" || fail "track rows inconsistent"
if [ "$stage" = ingest ] && [ "$variant" = shipped ]; then
  grep -q "skipping what was missed" "$work/logs/ingest.log" || fail "the restarted ingest did not skip ahead"
fi
if [ "$stage" = ingest ] && [ "$variant" = without-epoch ]; then
  grep -q "refused, frames go backwards" "$work/logs/track.log" || fail "the tracker did not refuse old frames"
  echo "tracker: $(grep "refused, frames go backwards" "$work/logs/track.log" | tail -1 | sed 's/.*\] //')"
fi
grep -E "^  $stage +restarts" "$work/launch.log"
if [ "$variant" = stop ]; then
  # What the stop cost must show in the summary: the stopped stage's inputs overflowed while it was stopped (its
  # own `lost`; ingest has no inputs: its readers lost the burst it wrote after SIGCONT), and every frame missing
  # from the tracks is among the losses the summary counts.
  missing=$(cat "$work/missing") lost=$(summary_lost_total)
  own=$(summary_losses "$stage")
  echo "SIGSTOP 5 s to $stage: the summary shows $own for $stage, $lost lost in all (each stage's lost and the" \
    "tracker's frames missing at the end) for $missing frames missing"
  sed -n '/usvt-launch: summary/,$p' "$work/launch.log" | grep -E "^  [a-z]+ +restarts" | sed 's/, latency.*//'
  [ "$lost" -gt 0 ] || fail "the summary shows no loss after a 5 s SIGSTOP of $stage"
  [ "$stage" = ingest ] || [[ $own =~ ^lost\ [1-9] ]] || fail "the summary shows no loss for $stage: $own"
  [ "$missing" -le "$lost" ] || fail "$missing frames missing, but the summary shows only $lost lost"
fi
