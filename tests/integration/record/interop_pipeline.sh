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
config="$src/deploy/config"
dds="$src/deploy/cyclonedds/loopback.xml"
file="$work/pipeline.mcap"
rm -f "$file"
common=(--dds-config "$dds" --domain "$domain" --lockstep --log-level warn)

"$build/services/tools/record/usvt-record" --all --counted --foxglove --out "$file" --domain "$domain" --dds-config "$dds" \
  --log-level warn >"$run/record.log" 2>&1 &
recorder=$!
# Fusion: tracks get radar positions (the ego pose comes with the clusters). The recorder is one more reader
# of every topic, so each wait for readers counts it too (else it could stand in for a stage not yet matched
# and that stage would miss the first lockstep samples): sync's readers are cluster and the recorder.
"$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$run/data" "${common[@]}" \
  --downstream-readers 2 2>"$run/sync.log" &
pids+=($!)
"$build/services/detect/usvt-detect" --config "$config/detect.yaml" --dataset "$run/data" "${common[@]}" \
  --backend file --downstream-readers 2 2>"$run/detect.log" &
pids+=($!)
"$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" --downstream-readers 2 \
  2>"$run/cluster.log" &
pids+=($!)
# A stage that fails must not hang the test: the tracker gets 120 s (it needs a few).
timeout 120 "$build/services/track/usvt-track" --config "$config/track.yaml" --tracker bytetrack --rcm fusion \
  --out "$run/tracks.txt" --exit-after-sequence --snapshot-every 10 "${common[@]}" 2>"$run/track.log" &
track=$!
pids+=("$track")
"$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" --dataset "$run/data" --seq "$seq_name" \
  "${common[@]}" --quiet --camera-readers 3 --radar-readers 2 --nav-readers 2 --eos-readers 3 --info-readers 2 \
  2>"$run/ingest.log" &
ingest=$!
wait "$ingest" || fail "usvt-ingest exited with $?"
wait "$track" || fail "usvt-track exited with $? (124: timed out)"
# The stages publish health every second: stop them, then the recorder (which drains what it holds).
for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
pids=()
kill -INT "$recorder"
wait "$recorder" || { recorder=""; fail "usvt-record exited with $?"; }
recorder=""
cat "$run/record.log"
rows=$(wc -l <"$run/tracks.txt")
node "$work/check_pipeline.mjs" "$file" "$rows" || fail "the recording does not pass"
# The same channels made afterwards: the Foxglove channels of the copy are made anew from its topics.
converted="$work/pipeline_converted.mcap"
"$build/services/tools/record/usvt-record" foxglove "$file" "$converted" --domain "$domain" --dds-config "$dds" \
  --log-level warn || fail "usvt-record foxglove exited with $?"
node "$work/check_pipeline.mjs" "$converted" "$rows" || fail "the converted recording does not pass"
