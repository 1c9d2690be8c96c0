#!/usr/bin/env bash
# Interop on a whole pipeline run: usvt-record --all records the five stage processes in lockstep on a small
# simulated sequence, then npm's @mcap/core reads the file and @foxglove/omgidl-serialization, the decoder
# Foxglove uses for omgidl + cdr, decodes every message of every topic, and the Foxglove channels written with
# --foxglove are checked against them (js/check_pipeline.mjs); then `usvt-record foxglove` converts the file
# and the copy is checked the same way.
# Exit 77 (ctest SKIP_RETURN_CODE) when node or npm is missing or the packages cannot be installed.
# Usage: interop_pipeline.sh BUILD_DIR SOURCE_DIR JS_SRC_DIR WORK_DIR DOMAIN
set -uo pipefail
build=$1 src=$2 js_src=$3 work=$4 domain=$5
. "$(dirname "$0")/npm_workdir.sh"
. "$(dirname "$0")/recorded_run.sh"
npm_workdir "$js_src" "$work"
run=$(mktemp -d)
pids=()
recorder=""
cleanup() {
  for pid in "${pids[@]}" $recorder; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}" $recorder; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$run"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for log in "$run"/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 20 "$log"; }; done
  exit 1
}

"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames 60 --width 640 --height 360 --seed 7 \
  --out "$run/data" --quiet >/dev/null || fail "usvt-sim"
seq_name=$(ls "$run/data/images/"*/ | head -1)
dds="$src/deploy/cyclonedds/loopback.xml"
file="$work/pipeline.mcap"
recorded_lockstep_run "$run/data" "$seq_name" "$file" 120
rows=$(wc -l <"$run/tracks.txt")
node "$work/check_pipeline.mjs" "$file" "$rows" || fail "the recording does not pass"
# The same channels made afterwards: the Foxglove channels of the copy are made anew from its topics.
converted="$work/pipeline_converted.mcap"
"$build/services/tools/record/usvt-record" foxglove "$file" "$converted" --domain "$domain" --dds-config "$dds" \
  --log-level warn || fail "usvt-record foxglove exited with $?"
node "$work/check_pipeline.mjs" "$converted" "$rows" || fail "the converted recording does not pass"
