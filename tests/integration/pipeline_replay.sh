#!/usr/bin/env bash
# The five stage processes over real Cyclone DDS, in lockstep, on a small simulated sequence: the tracks file must be
# byte-identical to the in-process runner's on the same sequence and configuration.
# Usage: pipeline_replay.sh BUILD_DIR SOURCE_DIR DOMAIN_ID [TRACKER] [RCM off|on|fusion] [CMC_MODE]
# CMC_MODE (off|image|imu|image_then_imu) replaces track.cmc.mode of deploy/config for both runs.
# KEEP_WORK=1 keeps the scratch folder (data, both track files, the stage logs) and prints its path.
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:?domain id}; tracker=${4:-bytetrack}; rcm=${5:-on}
cmc=${6:-}
work=$(mktemp -d)
pids=()
cleanup() {
  local status=0
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || status=1; done
  for log in "$work"/*.log; do
    [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 20 "$log"; }
  done
  [ -n "${KEEP_WORK:-}" ] && echo "kept $work" || rm -rf "$work"
}
trap cleanup EXIT

"$build/services/tools/sim/usvt-sim" --preset wide_river_day_clear --frames 90 --width 640 --height 360 --seed 7 \
  --out "$work/data" --quiet >/dev/null
seq_name=$(ls "$work/data/images/"*/ | head -1)
config="$src/deploy/config"
if [ -n "$cmc" ]; then
  cp -r "$config" "$work/config"
  sed -i "s/^    mode: image               #/    mode: $cmc               #/" "$work/config/track.yaml"
  grep -q "^    mode: $cmc " "$work/config/track.yaml" || { echo "FAIL: could not set track.cmc.mode"; exit 1; }
  config="$work/config"
fi
dds="$src/deploy/cyclonedds/loopback.xml"

"$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
  --config-dir "$config" --detector file --tracker "$tracker" --rcm "$rcm" --quiet --log-level warn

common=(--dds-config "$dds" --domain "$domain" --lockstep --log-level warn)
# The ego pose the tracker needs with fusion or IMU camera-motion compensation comes with the clusters:
# sync has one reader (the cluster stage) in every mode.
"$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$work/data" "${common[@]}" \
  2>"$work/sync.log" &
pids+=($!)
"$build/services/detect/usvt-detect" --config "$config/detect.yaml" --dataset "$work/data" "${common[@]}" \
  --backend file 2>"$work/detect.log" &
pids+=($!)
"$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" 2>"$work/cluster.log" &
pids+=($!)
"$build/services/track/usvt-track" --config "$config/track.yaml" --tracker "$tracker" --rcm "$rcm" \
  --out "$work/dds.txt" --exit-after-sequence "${common[@]}" 2>"$work/track.log" &
track_pid=$!
"$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" --dataset "$work/data" --seq "$seq_name" \
  "${common[@]}" --quiet --eos-readers 2 2>"$work/ingest.log" &
pids+=($!)
wait "$track_pid"
cmp "$work/inproc/$seq_name.txt" "$work/dds.txt"
echo "identical: $(wc -l < "$work/dds.txt") track rows of $seq_name through five processes and in-process"
