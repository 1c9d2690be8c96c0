#!/usr/bin/env bash
# Makes a recording for the Foxglove screenshots: a simulated sequence (usvt-sim) run through the five stages in
# lockstep, fusion mode, recorded with `usvt-record --all --counted --foxglove` (recorded_lockstep_run, the run of
# tests/integration/record/interop_pipeline.sh, with larger images and more frames).
# Usage: make_recording.sh BUILD_DIR SOURCE_DIR OUT.mcap [DOMAIN] [FRAMES] [WIDTH] [HEIGHT] [PRESET]
set -uo pipefail
. "$(dirname "$0")/../../record/recorded_run.sh"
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
recorded_lockstep_run "$run/data" "$seq_name" "$file" 300
