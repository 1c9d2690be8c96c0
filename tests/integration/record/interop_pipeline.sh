#!/usr/bin/env bash
# Interop on a whole pipeline run: usvt-record --all records the five stage processes in lockstep on a small
# simulated sequence, then npm's @mcap/core reads the file and @foxglove/omgidl-serialization, the decoder
# Foxglove uses for omgidl + cdr, decodes every message of every topic (js/check_pipeline.mjs).
# Exit 77 (ctest SKIP_RETURN_CODE) when node or npm is missing or the packages cannot be installed.
# Usage: interop_pipeline.sh BUILD_DIR SOURCE_DIR JS_SRC_DIR WORK_DIR DOMAIN
set -uo pipefail
build=$1 src=$2 js_src=$3 work=$4 domain=$5
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed; the MCAP interop check needs them" >&2
  exit 77
fi
mkdir -p "$work"
cp "$js_src/package.json" "$js_src/package-lock.json" "$js_src"/*.mjs "$work/"
if [ ! -d "$work/node_modules/@mcap/core" ]; then
  if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm ci failed (registry unreachable?); interop not checked" >&2
    exit 77
  fi
fi
run=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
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

"$build/services/tools/record/usvt-record" --all --foxglove --out "$file" --domain "$domain" --dds-config "$dds" \
  --log-level warn >"$run/record.log" 2>&1 &
recorder=$!
# Fusion: the tracker also reads the synced frames (2 readers for sync) and gives tracks radar positions.
"$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$run/data" "${common[@]}" \
  --downstream-readers 2 2>"$run/sync.log" &
pids+=($!)
"$build/services/detect/usvt-detect" --config "$config/detect.yaml" --dataset "$run/data" "${common[@]}" \
  --backend file 2>"$run/detect.log" &
pids+=($!)
"$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" 2>"$run/cluster.log" &
pids+=($!)
"$build/services/track/usvt-track" --config "$config/track.yaml" --tracker bytetrack --rcm fusion \
  --out "$run/tracks.txt" --exit-after-sequence --snapshot-every 10 "${common[@]}" 2>"$run/track.log" &
track=$!
"$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" --dataset "$run/data" --seq "$seq_name" \
  "${common[@]}" --quiet --eos-readers 2 2>"$run/ingest.log" &
pids+=($!)
wait "$track" || fail "usvt-track exited with $?"
# The stages publish health every second: stop them, then the recorder (which drains what it holds).
for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
pids=()
kill -INT "$recorder"
wait "$recorder" || fail "usvt-record exited with $?"
cat "$run/record.log"
node "$work/check_pipeline.mjs" "$file" "$(wc -l <"$run/tracks.txt")"
