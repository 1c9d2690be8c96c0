#!/usr/bin/env bash
# Makes a recording for the Foxglove screenshots: a simulated sequence (usvt-sim) run through the five stages in
# lockstep, fusion mode, recorded with `usvt-record --all --foxglove` (the same run as
# tests/integration/record/interop_pipeline.sh, with larger images and more frames).
# Usage: make_recording.sh BUILD_DIR SOURCE_DIR OUT.mcap [DOMAIN] [FRAMES] [WIDTH] [HEIGHT] [PRESET]
set -uo pipefail
build=$1 src=$2 file=$3
domain=${4:-$((100 + $$ % 100))}
frames=${5:-150} width=${6:-1280} height=${7:-720} preset=${8:-dock_crossings}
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
for exe in tools/sim/usvt-sim tools/record/usvt-record sync/usvt-sync detect/usvt-detect cluster/usvt-cluster \
  track/usvt-track ingest/usvt-ingest; do
  [ -x "$build/services/$exe" ] || fail "$build/services/$exe not built"
done

"$build/services/tools/sim/usvt-sim" --preset "$preset" --frames "$frames" --width "$width" --height "$height" \
  --seed 7 --threads 2 --out "$run/data" --quiet >/dev/null || fail "usvt-sim"
seq_name=$(ls "$run/data/images/"*/ | head -1)
config="$src/deploy/config"
dds="$src/deploy/cyclonedds/loopback.xml"
rm -f "$file"
common=(--dds-config "$dds" --domain "$domain" --lockstep --log-level warn)

"$build/services/tools/record/usvt-record" --all --counted --foxglove --out "$file" --domain "$domain" --dds-config "$dds" \
  --log-level warn >"$run/record.log" 2>&1 &
recorder=$!
# The recorder is one more reader of every topic: each stage's wait for readers counts it.
"$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$run/data" "${common[@]}" \
  --downstream-readers 2 2>"$run/sync.log" &
pids+=($!)
"$build/services/detect/usvt-detect" --config "$config/detect.yaml" --dataset "$run/data" "${common[@]}" \
  --backend file --downstream-readers 2 2>"$run/detect.log" &
pids+=($!)
"$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" --downstream-readers 2 \
  2>"$run/cluster.log" &
pids+=($!)
timeout 300 "$build/services/track/usvt-track" --config "$config/track.yaml" --tracker bytetrack --rcm fusion \
  --out "$run/tracks.txt" --exit-after-sequence --snapshot-every 10 "${common[@]}" 2>"$run/track.log" &
track=$!
pids+=("$track")
"$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" --dataset "$run/data" --seq "$seq_name" \
  "${common[@]}" --quiet --camera-readers 3 --radar-readers 2 --nav-readers 2 --eos-readers 3 --info-readers 2 \
  2>"$run/ingest.log" &
ingest=$!
wait "$ingest" || fail "usvt-ingest exited with $?"
wait "$track" || fail "usvt-track exited with $? (124: timed out)"
for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
pids=()
kill -INT "$recorder"
wait "$recorder" || { recorder=""; fail "usvt-record exited with $?"; }
recorder=""
cat "$run/record.log"
