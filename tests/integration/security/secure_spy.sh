#!/usr/bin/env bash
# usvt-spy with the tools identity (make-pki) against the five stage processes with DDS Security on, each with
# its own identity (deploy/pipeline-lockstep-secure.yaml, run in real time here so that data flows while the spy
# looks). Checks:
#   - echo usvt/track/tracks, hz usvt/health and health --once receive data (the spy used to wait out its whole
#     --timeout-ms in a look-up of the remote topic, which needs topic discovery, off on a secure bus, and saw
#     nothing of a short run);
#   - an echo of a running topic is quick (well under its --timeout-ms);
#   - --timeout-ms holds when nothing comes: a topic nobody publishes, and echo --once of a topic whose writer
#     publishes nothing meanwhile (the end-of-sequence marker) exit 1 within the timeout and a margin.
# Usage: secure_spy.sh BUILD_DIR SOURCE_DIR WORK_DIR DOMAIN_ID
# Exit 77 (skipped) when openssl or the Cyclone security plugins are missing.
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; work=${3:?work dir}; domain=${4:?domain}
frames=900  # 30 s at 30 Hz: the pipeline runs for every check below
timeout_ms=2000
margin_ms=2500  # start-up and teardown of a secure participant on a loaded machine

. "$(dirname "${BASH_SOURCE[0]}")/require_security.sh"

rm -rf "$work"
mkdir -p "$work"
pki="$work/pki"
"$src/deploy/security/make-pki" --out "$pki" --days 2
launch_pid=
ok=0
cleanup() {
  if [ -n "$launch_pid" ]; then
    # Ctrl-C twice: the second SIGKILLs the stages still running.
    kill -INT "$launch_pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$launch_pid" 2>/dev/null || break; sleep 0.1; done
    kill -INT "$launch_pid" 2>/dev/null || true
    wait "$launch_pid" 2>/dev/null || true
  fi
  if [ $ok -eq 0 ]; then
    for log in "$work"/*.log "$work"/logs/*.log; do
      [ -s "$log" ] && { echo "--- ${log#"$work"/}"; tail -n 20 "$log"; }
    done
  fi
  return 0
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  echo "--- what the tools identity sees now (usvt-spy ps):"
  spy ps --wait-ms 2000 2>&1 || true
  exit 1
}
now_ms() { echo $(( ${EPOCHREALTIME/./} / 1000 )); }
# spy ARGS...: the spy with the tools identity, killed (exit 137) if it outlives 60 s.
spy() {
  timeout --signal=KILL 60 "$build/services/tools/spy/usvt-spy" --dds-config "$pki/tools/cyclonedds.xml" \
    --domain "$domain" "$@"
}

"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 320 --height 180 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
# The secure pipeline in real time: without --lockstep.
sed 's/, --lockstep\]/]/' "$src/deploy/pipeline-lockstep-secure.yaml" >"$work/pipeline.yaml"
! grep -q -- --lockstep "$work/pipeline.yaml" || fail "could not drop --lockstep from the secure pipeline"
"$build/services/tools/launch/usvt-launch" "$work/pipeline.yaml" --config-dir "$src/deploy/config" \
  --dds-config "$pki/launch/cyclonedds.xml" --domain "$domain" --log-level info --log-dir "$work/logs" \
  --exit-when track --no-table --var security_dir="$pki" --var dataset="$work/data" --var seq="$seq_name" \
  --var out="$work/tracks.txt" 2>"$work/launch.log" &
launch_pid=$!

# The event the checks wait for: track lists on the bus, read by the spy with the tools identity.
rc=0
spy --timeout-ms 40000 echo usvt/track/tracks --count 5 --field header.frame >"$work/first.txt" \
  2>"$work/first.log" || rc=$?
[ $rc -eq 0 ] || fail "echo usvt/track/tracks: exit $rc, $(tail -1 "$work/first.log")"
[ "$(grep -Ec '^[0-9]+$' "$work/first.txt")" -eq 5 ] || fail "echo printed no 5 frame numbers: $(head -5 "$work/first.txt")"

# echo of a running topic: quick, within the timeout.
start=$(now_ms)
rc=0
spy --timeout-ms 10000 echo usvt/track/tracks --count 5 --field header.frame >"$work/echo.txt" \
  2>"$work/echo.log" || rc=$?
took=$(( $(now_ms) - start ))
[ $rc -eq 0 ] || fail "echo usvt/track/tracks: exit $rc, $(tail -1 "$work/echo.log")"
[ "$(grep -Ec '^[0-9]+$' "$work/echo.txt")" -eq 5 ] || fail "echo printed no 5 frame numbers"
[ $took -lt 5000 ] || fail "echo of 5 track lists took $took ms"
echo "echo usvt/track/tracks --count 5: $took ms, frames $(tr '\n' ' ' <"$work/echo.txt")"

rc=0
spy --timeout-ms 10000 hz usvt/health --duration-s 2.5 --period-s 1 >"$work/hz.txt" 2>"$work/hz.log" || rc=$?
[ $rc -eq 0 ] || fail "hz usvt/health: exit $rc, $(tail -1 "$work/hz.log")"
grep -q "^usvt/health: rate " "$work/hz.txt" || fail "hz usvt/health measured no rate: $(cat "$work/hz.txt")"
echo "hz usvt/health: $(grep "^usvt/health: rate " "$work/hz.txt" | tail -1)"

rc=0
spy --timeout-ms 10000 health --once --wait-ms 1500 >"$work/health.txt" 2>"$work/health.log" || rc=$?
[ $rc -eq 0 ] || fail "health --once: exit $rc, $(tail -1 "$work/health.log")"
for stage in ingest sync detect cluster track; do
  grep -Eq "^$stage +[^ ]+ +[0-9]+ +STAGE_RUNNING" "$work/health.txt" ||
    fail "health --once shows no running $stage: $(cat "$work/health.txt")"
done
echo "health --once: every stage running"

# Nothing comes: the timeout holds.
check_timeout() {
  local what=$1 expect=$2 start took rc=0
  shift 2
  start=$(now_ms)
  spy --timeout-ms $timeout_ms "$@" >"$work/none.txt" 2>"$work/none.log" || rc=$?
  took=$(( $(now_ms) - start ))
  [ $rc -eq 1 ] || fail "$what: exit $rc (expected 1): $(cat "$work/none.txt" "$work/none.log")"
  grep -q "$expect" "$work/none.log" || fail "$what: no '$expect' in: $(cat "$work/none.log")"
  [ $took -le $((timeout_ms + margin_ms)) ] || fail "$what: exit after $took ms, --timeout-ms $timeout_ms"
  echo "$what: exit 1 after $took ms (--timeout-ms $timeout_ms): $(tail -1 "$work/none.log")"
}
check_timeout "echo of a topic nobody publishes" "not found" echo usvt/nothing
check_timeout "echo --once of the end-of-sequence marker mid-run" "no sample" \
  echo usvt/control/end_of_sequence --once
grep -q "stage 'track' finished" "$work/launch.log" && fail "the pipeline ended before the checks were done"
ok=1
