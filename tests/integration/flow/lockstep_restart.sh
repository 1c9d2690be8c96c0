#!/usr/bin/env bash
# SIGKILL to the tracker mid-replay in lockstep with flow control (usvt-launch restarts it): ingest is never
# deadlocked by credits that will not come. The frames in flight at the killed tracker are settled when the new
# tracker matches (or by the credit timeout); the replay completes, every stage but the tracker exits cleanly,
# and the restarted tracker publishes tracks again with ids never handed out twice.
# Usage: lockstep_restart.sh BUILD_DIR SOURCE_DIR DOMAIN_ID [KILL_AT_S]
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; kill_at=${4:-1.8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Long enough (about 3 s of lockstep replay here) for the kill at KILL_AT_S to land mid-replay.
frames=3000
"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
fail() {
  echo "FAIL: $*"
  cat "$work/launch.log"
  for log in "$work"/logs/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 15 "$log"; }; done
  exit 1
}
set +e
timeout 110 "$build/services/tools/launch/usvt-launch" "$src/tests/integration/flow/lockstep_faults.yaml" \
  --config-dir "$src/deploy/config" --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" \
  --log-level info --log-dir "$work/logs" --exit-when ingest --kill "track@$kill_at" \
  --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" 2>"$work/launch.log"
rc=$?
set -e
[ $rc -eq 0 ] || fail "usvt-launch exited with $rc (ingest did not complete)"
grep -q "SIGKILL to track" "$work/launch.log" || fail "the fault was not injected (the replay ended first?)"
grep -Eq "^  track +restarts 1," "$work/launch.log" || fail "track was not restarted exactly once"
for other in sync detect cluster ingest; do
  grep -Eq "^  $other +restarts 0, last exit 0," "$work/launch.log" || fail "$other crashed or did not stop cleanly"
done
summary=$(grep -h "flow control: window" "$work/logs/ingest.log" | tail -1)
[ -n "$summary" ] || fail "ingest printed no flow-control summary"
grep -q "published $frames camera frames" "$work/logs/ingest.log" || fail "ingest did not publish every frame"
[[ $summary =~ ([0-9]+)\ credit\ timeouts.*\ ([0-9]+)\ tracker\ changes ]] || fail "unreadable summary: $summary"
[ "${BASH_REMATCH[1]}" -gt 0 ] || [ "${BASH_REMATCH[2]}" -gt 0 ] ||
  fail "the kill did not land while frames were in flight (neither a tracker change nor a credit timeout): $summary"
# The restarted tracker appends to the file: no (frame, id) twice, ids handed out in increasing order.
awk -F, '{ key = $1 "," $2; if (key in seen) { print "duplicate row " key; bad = 1 } seen[key] = 1
           if (!($2 in first)) { first[$2] = 1; if ($2 + 0 < max_id) { print "id " $2 " after " max_id; bad = 1 }
                                 max_id = $2 + 0 } last = $1 }
         END { printf "tracks up to frame %d of %d\n", last, '"$frames"'; exit bad }' "$work/tracks.txt" ||
  fail "track ids inconsistent"
echo "lockstep tracker kill: replay completed; ingest ${summary#*flow control: }"
