#!/usr/bin/env bash
# usvt-ingest over DDS with one subscriber process on the 1920x1080 sequence of usvt_bench_ingest:
#  1. lockstep replay rate (frames/s; back-pressure from the subscriber sets the pace), RUNS times;
#  2. CPU of usvt-ingest replaying the same sequence in real time (30 Hz camera + radar, GPS 10 Hz, IMU 50 Hz),
#     as user+sys seconds of the process over its wall time.
# Usage: run_dds_replay_bench.sh BUILD_DIR SOURCE_DIR [DOMAIN=46] [RUNS=5]
# BUILD_DIR must hold usvt-ingest, usvt_bench_ingest and usvt-bench-ingest-subscriber (a Release build).
set -euo pipefail
build=${1:?build dir}; src=${2:?source dir}; domain=${3:-46}; runs=${4:-5}
dds="$src/deploy/cyclonedds/loopback.xml"
data="${TMPDIR:-/tmp}/usvt_bench_ingest"
ingest="$build/services/ingest/usvt-ingest"
subscriber="$build/tests/bench/ingest/usvt-bench-ingest-subscriber"
# The benchmark writes the sequence (300 frames of a 252 kB JPEG, 300-point radar CSVs) and leaves it there.
"$build/tests/bench/ingest/usvt_bench_ingest" --benchmark_filter='BM_ReplayThroughput1080p/0' >/dev/null
waits=(--camera-readers 1 --radar-readers 1 --nav-readers 1 --eos-readers 1 --info-readers 1)

for run in $(seq 1 "$runs"); do
  "$subscriber" "$domain" "$dds" > "$data/subscriber.out" &
  sub=$!
  "$ingest" --config "$src/deploy/config/ingest.yaml" --dataset "$data" --seq bench1080 --dds-config "$dds" \
    --domain "$domain" --lockstep --quiet --log-level warn "${waits[@]}"
  wait "$sub"
  echo "lockstep run $run: $(cat "$data/subscriber.out")"
done

"$subscriber" "$domain" "$dds" realtime > "$data/subscriber.out" &
sub=$!
/usr/bin/time -f "realtime ingest: user %U s sys %S s wall %e s" "$ingest" --config "$src/deploy/config/ingest.yaml" \
  --dataset "$data" --seq bench1080 --dds-config "$dds" --domain "$domain" --quiet --log-level warn "${waits[@]}"
wait "$sub"
echo "realtime subscriber: $(cat "$data/subscriber.out")"
