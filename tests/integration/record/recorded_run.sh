# Sourced by tests/integration/record/interop_pipeline.sh and tests/integration/foxglove/studio/make_recording.sh:
# the five stage processes in lockstep (ByteTrack, fusion: the tracks get radar positions) on one simulated
# sequence, recorded by `usvt-record --all --counted --foxglove`. The recorder is counted, one more reader of every
# topic, so each stage's wait for readers includes it and the recording holds every sample (sync's readers are
# cluster and the recorder, ...). Tracks go to $run/tracks.txt, logs to $run/<stage>.log.
# Needs $build, $src, $run and $domain; sets the caller's `pids` and `recorder` (for its cleanup) and calls its
# fail().
# Usage: recorded_lockstep_run DATA_DIR SEQUENCE OUT.mcap TRACK_TIMEOUT_S
recorded_lockstep_run() {
  local data=$1 seq_name=$2 file=$3 track_timeout=$4
  local config="$src/deploy/config" dds="$src/deploy/cyclonedds/loopback.xml" track ingest pid
  local common=(--dds-config "$dds" --domain "$domain" --lockstep --log-level warn)
  rm -f "$file"
  "$build/services/tools/record/usvt-record" --all --counted --foxglove --out "$file" --domain "$domain" \
    --dds-config "$dds" --log-level warn >"$run/record.log" 2>&1 &
  recorder=$!
  "$build/services/sync/usvt-sync" --config "$config/sync.yaml" --dataset "$data" "${common[@]}" \
    --downstream-readers 2 2>"$run/sync.log" &
  pids+=($!)
  "$build/services/detect/usvt-detect" --config "$config/detect.yaml" --dataset "$data" "${common[@]}" \
    --backend file --downstream-readers 2 2>"$run/detect.log" &
  pids+=($!)
  "$build/services/cluster/usvt-cluster" --config "$config/cluster.yaml" "${common[@]}" --downstream-readers 2 \
    2>"$run/cluster.log" &
  pids+=($!)
  # A stage that fails must not hang the caller: the tracker gets TRACK_TIMEOUT_S.
  timeout "$track_timeout" "$build/services/track/usvt-track" --config "$config/track.yaml" --tracker bytetrack \
    --rcm fusion --out "$run/tracks.txt" --exit-after-sequence --snapshot-every 10 "${common[@]}" \
    2>"$run/track.log" &
  track=$!
  pids+=("$track")
  "$build/services/ingest/usvt-ingest" --config "$config/ingest.yaml" --dataset "$data" --seq "$seq_name" \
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
}
