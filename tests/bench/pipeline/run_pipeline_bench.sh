#!/usr/bin/env bash
# Five-process pipeline figures: lockstep throughput (frames/s, against real time and against the in-process
# runner on the same sequence), and end-to-end latency at real time 30 Hz with the file detector (ingest publish ->
# tracks publish, from the tracker's health), zero drops. Medians of RUNS runs.
# Usage: tests/bench/pipeline/run_pipeline_bench.sh BUILD_DIR [RUNS] [FRAMES] [WIDTHxHEIGHT] [DOMAIN]
# NO_MOTION=1 switches off the detector's camera-motion estimate (the only image decode with the file detector).
set -euo pipefail
build=${1:?build dir}; runs=${2:-3}; frames=${3:-300}; size=${4:-1920x1080}; domain=${5:-44}
src=$(cd "$(dirname "$0")/../../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck source=bench_common.sh
. "$src/tests/bench/pipeline/bench_common.sh"
config=$(bench_config_dir)
seq_name=$(bench_simulate "$frames" "$size")
jpeg_kb=$(du -k "$work/data/images/"*/"$seq_name"/img1 | awk -v n="$frames" '{printf "%.0f", $1 / n}')
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
now() { date +%s%N; }  # [ns]

inproc=() lockstep=() p50=() p99=() in50=() in99=() drops=()
for r in $(seq 1 "$runs"); do
  t0=$(now)
  "$build/services/tools/run/usvt-run" --dataset "$work/data" --seq "$seq_name" --out "$work/inproc" \
    --config-dir "$config" --detector file --tracker bytetrack --rcm on --quiet --log-level warn
  t1=$(now)
  inproc+=("$(calc "$frames * 1e9 / $((t1 - t0))")")

  t0=$(now)
  "$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline-lockstep.yaml" --config-dir "$config" --domain "$domain" \
    --exit-when track --log-level warn --var dataset="$work/data" --var seq="$seq_name" \
    --var out="$work/lockstep.txt" 2>"$work/lockstep.log"
  t1=$(now)
  cmp -s "$work/lockstep.txt" "$work/inproc/$seq_name.txt" || { echo "lockstep tracks differ from usvt-run"; exit 1; }
  lockstep+=("$(calc "$frames * 1e9 / $((t1 - t0))")")

  "$build/services/tools/launch/usvt-launch" "$src/deploy/pipeline.yaml" --config-dir "$config" --domain "$domain" --exit-when ingest \
    --log-level warn --no-table --var dataset="$work/data" --var seq="$seq_name" --var out="$work/rt.txt" \
    2>"$work/rt.log" || true
  line=$(grep -E "^  track " "$work/rt.log" || true)
  p50+=("$(echo "$line" | sed -E 's/.*, latency p50 ([0-9.]+) ms p99 ([0-9.]+) ms.*/\1/')")
  p99+=("$(echo "$line" | sed -E 's/.*, latency p50 ([0-9.]+) ms p99 ([0-9.]+) ms.*/\2/')")
  in50+=("$(echo "$line" | sed -E 's/.*input latency p50 ([0-9.]+) ms.*/\1/')")
  in99+=("$(echo "$line" | sed -E 's/.*input latency p50 [0-9.]+ ms p99 ([0-9.]+) ms.*/\1/')")
  drops+=("$(grep -E "^  " "$work/rt.log" | sed -E 's/.*dropped ([0-9]+),.*/\1/' |
    awk '{ s += $1 } END { if (NR) print s }')")
done
m_in=$(printf '%s\n' "${inproc[@]}" | median)
m_ls=$(printf '%s\n' "${lockstep[@]}" | median)
printf 'sequence: %s frames at %s, JPEG %s kB/frame, %s runs, median of each, motion estimate %s\n' "$frames" \
  "$size" "$jpeg_kb" "$runs" "$([ -n "${NO_MOTION:-}" ] && echo off || echo on)"
printf 'in-process usvt-run:          %8.1f frames/s (baseline)\n' "$m_in"
printf 'five processes, lockstep:     %8.1f frames/s = %.1fx real time (30 Hz), %.2fx the in-process run; tracks identical\n' \
  "$m_ls" "$(calc "$m_ls / 30")" "$(calc "$m_ls / $m_in")"
printf 'five processes, real time:    tracks latency since the camera image p50 %s ms, p99 %s ms; since the newest input p50 %s ms, p99 %s ms (medians over runs); dropped samples %s\n' \
  "$(printf '%s\n' "${p50[@]}" | median)" "$(printf '%s\n' "${p99[@]}" | median)" \
  "$(printf '%s\n' "${in50[@]}" | median)" "$(printf '%s\n' "${in99[@]}" | median)" "$(printf '%s\n' "${drops[@]}" | paste -sd, )"
