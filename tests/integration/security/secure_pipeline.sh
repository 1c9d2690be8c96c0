#!/usr/bin/env bash
# The five real stage processes with DDS Security on, each with its own identity (make-pki), in lockstep under
# usvt-launch (deploy/pipeline-lockstep-secure.yaml) on a small simulated sequence. Checks:
#   - the tracks file is byte-identical to that of the same pipeline without security (deploy/pipeline-lockstep.yaml,
#     domain PLAIN_DOMAIN_ID), run afterwards on the same sequence (the plain five-process run is compared with
#     usvt-run by the pipeline_replay_identical tests);
#   - during the run a reader with the tools identity receives every TrackList (positive control), while a
#     reader without security and a reader whose tools identity comes from another CA match no writer and
#     receive nothing;
#   - a participant with the detector's identity creates its own detections writer but is refused the tracks
#     topic (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY).
# Usage: secure_pipeline.sh BUILD_DIR SOURCE_DIR PEER WORK_DIR DOMAIN_ID PLAIN_DOMAIN_ID
# Exit 77 (skipped) when openssl or the Cyclone security plugins are missing.
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; peer=${3:?secure peer}; work=${4:?work dir}; domain=${5:?domain}
plain_domain=${6:?domain of the run without security}
frames=60
run_timeout=45  # bound on the launcher; ctest's TIMEOUT is above it

. "$(dirname "${BASH_SOURCE[0]}")/require_security.sh"

rm -rf "$work"
mkdir -p "$work"
pki="$work/pki"
"$src/deploy/security/make-pki" --out "$pki" --days 2
"$src/deploy/security/make-pki" --out "$work/other-ca" --days 2  # same identity names, another CA
plain="$src/deploy/cyclonedds/loopback.xml"

declare -A pid_of in_fd out_fd
ok=0
cleanup() {
  local name
  for name in "${!pid_of[@]}"; do kill -TERM "${pid_of[$name]}" 2>/dev/null || true; done
  if [ $ok -eq 0 ]; then
    for log in "$work"/*.log "$work"/logs/*.log "$work"/plain-logs/*.log; do
      [ -s "$log" ] && { echo "--- ${log#"$work"/}"; tail -n 20 "$log"; }
    done
  fi
  return 0
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}

# closed_fds COMMAND...: runs COMMAND without the script's ends of the observers' FIFOs (an observer sees the
# end of its stdin only when every copy of the write end is closed).
closed_fds() {
  local fd
  for fd in "${in_fd[@]}" "${out_fd[@]}"; do eval "exec $fd>&-"; done
  exec "$@"
}
# start_observer NAME CONFIG expect|refuse: a tracks reader that runs until its stdin is closed. Its stdin and
# stdout are FIFOs, so the script waits for its "ready" line and, at the end, for its result line.
start_observer() {
  local name=$1 config=$2 expectation=$3 fd
  mkfifo "$work/$name.in" "$work/$name.out"
  (closed_fds "$peer" observe "$domain" "$config" "$expectation") <"$work/$name.in" >"$work/$name.out" \
    2>"$work/$name.log" &
  pid_of[$name]=$!
  exec {fd}>"$work/$name.in"
  in_fd[$name]=$fd
  exec {fd}<"$work/$name.out"
  out_fd[$name]=$fd
  local line=""
  read -r -t 30 -u "${out_fd[$name]}" line || true
  [ "$line" = ready ] || fail "observer $name did not get ready (read '$line')"
}
# stop_observer NAME: closes its stdin, prints its result line, returns its exit status.
stop_observer() {
  local name=$1 line="" rc=0
  eval "exec ${in_fd[$name]}>&-"
  unset "in_fd[$name]"
  read -r -t 30 -u "${out_fd[$name]}" line || true
  eval "exec ${out_fd[$name]}<&-"
  unset "out_fd[$name]"
  wait "${pid_of[$name]}" || rc=$?
  unset "pid_of[$name]"
  echo "$name: ${line:-no result line} (exit $rc)"
  return $rc
}

"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames $frames --width 640 --height 360 \
  --seed 7 --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
config="$src/deploy/config"

start_observer tools_reader "$pki/tools/cyclonedds.xml" expect
start_observer plain_reader "$plain" refuse
start_observer other_ca_reader "$work/other-ca/tools/cyclonedds.xml" refuse

(closed_fds timeout "$run_timeout" "$build/services/tools/launch/usvt-launch" \
  "$src/deploy/pipeline-lockstep-secure.yaml" \
  --config-dir "$config" --dds-config "$pki/launch/cyclonedds.xml" --domain "$domain" --log-level warn \
  --log-dir "$work/logs" --exit-when track --no-table --var security_dir="$pki" --var dataset="$work/data" \
  --var seq="$seq_name" --var out="$work/secure.txt") 2>"$work/launch.log" &
pid_of[launch]=$!

# While the pipeline runs: the detector's identity may not publish tracks.
rc=0
(closed_fds "$peer" forbid-create "$domain" "$pki/detect/cyclonedds.xml") >"$work/forbid.out" \
  2>"$work/forbid.log" || rc=$?
echo "detect_identity: $(cat "$work/forbid.out") (exit $rc)"
[ $rc -eq 0 ] || fail "the detector's identity was not refused the tracks topic (exit $rc)"

rc=0
wait "${pid_of[launch]}" || rc=$?
unset "pid_of[launch]"
[ $rc -eq 0 ] || fail "usvt-launch exited with $rc"

status=0
stop_observer tools_reader >"$work/tools.result" || status=1
cat "$work/tools.result"
stop_observer plain_reader || status=1
stop_observer other_ca_reader || status=1
[ $status -eq 0 ] || fail "an observer's check failed"

# Every TrackList the tracker published reached the authorized reader: one per camera frame, frames 1..N.
read -r _ _ lists _ first _ last _ <"$work/tools.result"
[ "$lists" = "$frames" ] && [ "$first" = 1 ] && [ "$last" = "$frames" ] ||
  fail "tools reader got $lists TrackLists (frames $first..$last), the sequence has $frames frames"

# The same pipeline and sequence without security.
rc=0
timeout "$run_timeout" "$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline-lockstep.yaml" \
  --config-dir "$config" --dds-config "$plain" --domain "$plain_domain" --log-level warn \
  --log-dir "$work/plain-logs" --exit-when track --no-table --var dataset="$work/data" --var seq="$seq_name" \
  --var out="$work/plain.txt" 2>"$work/plain-launch.log" || rc=$?
[ $rc -eq 0 ] || fail "usvt-launch without security exited with $rc"
cmp "$work/plain.txt" "$work/secure.txt" || fail "tracks with security differ from those without"
ok=1
echo "identical: $(wc -l <"$work/secure.txt") track rows of $seq_name ($frames frames) through five processes with"\
  "and without security"
