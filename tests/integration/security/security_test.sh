#!/usr/bin/env bash
# DDS Security over real Cyclone DDS processes with the identities make-pki generates.
# Usage: security_test.sh PEER SOURCE_DIR WORK_DIR DOMAIN_ID CASE
#   CASE authorized:   the tracker's identity publishes a TrackList, the tools identity receives it
#   CASE unauthenticated: while that happens, a plain (no security) reader and a reader whose identity comes from
#                      another CA see no match and no sample, and the writer matches no extra reader
#   CASE forbidden:    the detector's identity cannot publish on usvt/track/tracks to a tools reader
# Exit 77 (skipped) when openssl or the Cyclone security plugins are missing.
set -euo pipefail
peer=${1:?peer program}; src=${2:?source dir}; work=${3:?work dir}; domain=${4:?domain id}; case_name=${5:?case}

. "$(dirname "${BASH_SOURCE[0]}")/require_security.sh"

rm -rf "$work"
mkdir -p "$work"
pki="$work/pki"
"$src/deploy/security/make-pki" --out "$pki" --days 2
"$src/deploy/security/make-pki" --out "$work/other-ca" --days 2  # same names, another CA
plain="$src/deploy/cyclonedds/loopback.xml"

pids=()
names=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for log in "$work"/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 15 "$log"; }; done
  return 0
}
trap cleanup EXIT
start() {  # start NAME ARGS...: runs the peer in the background, logging to NAME.log
  local name=$1; shift
  "$peer" "$@" 2>"$work/$name.log" &
  pids+=($!); names+=("$name")
}
collect() {  # waits for every started peer; fails naming each one that failed
  local status=0 i rc
  for i in "${!pids[@]}"; do
    rc=0; wait "${pids[$i]}" || rc=$?
    if [ "$rc" -ne 0 ]; then echo "FAIL: ${names[$i]} exited with $rc"; status=1; else echo "ok: ${names[$i]}"; fi
  done
  pids=(); names=()
  return $status
}

case "$case_name" in
  authorized)
    start tools_reader expect "$domain" "$pki/tools/cyclonedds.xml" 20000
    start track_writer publish "$domain" "$pki/track/cyclonedds.xml" 1 0
    collect
    ;;
  unauthenticated)
    window=4000
    start plain_reader refuse "$domain" "$plain" "$window"
    start other_ca_reader refuse "$domain" "$work/other-ca/tools/cyclonedds.xml" "$window"
    start tools_reader expect "$domain" "$pki/tools/cyclonedds.xml" 20000
    start track_writer publish "$domain" "$pki/track/cyclonedds.xml" 1 "$window"
    collect
    ;;
  forbidden)
    window=4000
    start tools_reader refuse "$domain" "$pki/tools/cyclonedds.xml" "$window"
    start detect_writer forbid-write "$domain" "$pki/detect/cyclonedds.xml" "$window"
    collect
    ;;
  *) echo "unknown case '$case_name'"; exit 2 ;;
esac
