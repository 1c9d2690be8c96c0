#!/usr/bin/env bash
# Long lockstep replay through the five processes (issue #12, bounded memory): loops a short simulated sequence
# for FRAMES camera frames in one lockstep stream (usvt-ingest --passes, flow control on) and samples every
# stage process's resident memory (VmRSS from /proc/PID/status) every PERIOD_S seconds. Reports per process the
# RSS at the first and last sample and the least-squares slope of RSS over frames, per 100k frames, over all
# samples and over the samples after the first 10 % of the frames (start-up growth left out).
# Usage: tests/bench/pipeline/run_soak.sh BUILD_DIR FRAMES [SEQ_FRAMES] [WIDTHxHEIGHT] [PERIOD_S] [DOMAIN]
# NO_MOTION=1 switches off the detector's camera-motion estimate. SAMPLES=FILE keeps the raw samples (CSV).
set -euo pipefail
build=${1:?build dir}; frames=${2:?frames}; seq_frames=${3:-300}; size=${4:-640x360}; period=${5:-10}
domain=${6:-74}
src=$(cd "$(dirname "$0")/../../.." && pwd)
work=$(mktemp -d)
launch_pid=
cleanup() {
  [ -n "$launch_pid" ] && kill -INT "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
# shellcheck source=bench_common.sh
. "$src/tests/bench/pipeline/bench_common.sh"
config=$(bench_config_dir)
seq_name=$(bench_simulate "$seq_frames" "$size")
passes=$(( (frames + seq_frames - 1) / seq_frames ))
total=$(( passes * seq_frames ))

# The lockstep pipeline with ingest looping and reporting its progress (frames published) to its log.
sed -e "s/--flow-window, \"{flow_window}\", --quiet\]/--flow-window, \"{flow_window}\", --passes, \"$passes\"]/" \
  "$src/deploy/pipeline-lockstep.yaml" >"$work/pipeline.yaml"
grep -q -- "--passes" "$work/pipeline.yaml" || { echo "could not add --passes to the pipeline file"; exit 1; }

stages=(ingest sync detect cluster track)
t0=$(date +%s%N)  # [ns]
"$build/services/tools/launch/usvt-launch" "$work/pipeline.yaml" --config-dir "$config" \
  --dds-config "$src/deploy/cyclonedds/loopback.xml" --domain "$domain" --log-level warn --log-dir "$work/logs" \
  --exit-when track --var dataset="$work/data" --var seq="$seq_name" --var out="$work/tracks.txt" \
  2>"$work/launch.log" &
launch_pid=$!

declare -A pid_of
find_pids() {  # the stage processes are the launcher's children, named by their binaries
  local child comm
  for child in $(pgrep -P "$launch_pid" || true); do
    comm=$(cat "/proc/$child/comm" 2>/dev/null || true)
    [ -n "${comm#usvt-}" ] || continue  # gone, or not named yet
    pid_of[${comm#usvt-}]=$child
  done
}
rss_kb() { awk '/^VmRSS:/ { print $2 }' "/proc/$1/status" 2>/dev/null || echo ""; }
published() {  # frames ingest has published, from its progress line
  tail -c 400 "$work/logs/ingest.log" 2>/dev/null | tr '\r' '\n' | sed -n 's/^frames \([0-9]*\).*/\1/p' | tail -1
}
echo "t_s,frames,${stages[*]}" | tr ' ' ',' >"$work/samples.csv"
while kill -0 "$launch_pid" 2>/dev/null; do
  find_pids
  n=$(published)
  if [ -n "$n" ] && [ ${#pid_of[@]} -eq 5 ]; then
    row="$(calc "$(($(date +%s%N) - t0)) / 1e9"),$n"
    complete=1
    for s in "${stages[@]}"; do
      r=$(rss_kb "${pid_of[$s]}")
      [ -n "$r" ] || complete=0
      row+=",$r"
    done
    [ $complete -eq 1 ] && echo "$row" >>"$work/samples.csv"
  fi
  # Wake when the launcher exits, else after the period.
  timeout "$period" tail --pid="$launch_pid" -f /dev/null 2>/dev/null || true
done
set +e
wait "$launch_pid"
rc=$?
set -e
launch_pid=
t1=$(date +%s%N)
[ -n "${SAMPLES:-}" ] && cp "$work/samples.csv" "$SAMPLES"
[ $rc -eq 0 ] || { echo "usvt-launch exited with $rc"; cat "$work/launch.log"; tail -n 20 "$work"/logs/*.log; exit 1; }

wall=$(calc "$((t1 - t0)) / 1e9")
printf 'soak: %d frames (%d passes of %s at %s, motion estimate %s) in %.0f s = %.0f frames/s; %.2f h at 30 Hz\n' \
  "$total" "$passes" "$seq_frames" "$size" "$([ -n "${NO_MOTION:-}" ] && echo off || echo on)" "$wall" \
  "$(calc "$total / $wall")" "$(calc "$total / 30 / 3600")"
grep -E "^  (ingest|sync|detect|cluster|track) " "$work/launch.log" | sed 's/^/  /'
printf '%-8s %12s %12s %18s %22s   (%s samples)\n' stage "RSS start" "RSS end" "slope all" "slope after 10 %" \
  "$(($(wc -l <"$work/samples.csv") - 1))"
col=3
for s in "${stages[@]}"; do
  awk -F, -v c=$col -v total="$total" -v name="$s" '
    function slope(n, sx, sy, sxx, sxy) { d = n * sxx - sx * sx; return d > 0 ? (n * sxy - sx * sy) / d : 0 }
    NR > 1 { x = $2 / 1e5; y = $c / 1024; if (!started) { first = y; started = 1 } last = y
             n++; sx += x; sy += y; sxx += x * x; sxy += x * y
             if ($2 >= total / 10) { m++; tx += x; ty += y; txx += x * x; txy += x * y } }
    END { printf "%-8s %9.1f MB %9.1f MB %12.3f MB/100k %16.3f MB/100k\n", name, first, last,
                 slope(n, sx, sy, sxx, sxy), slope(m, tx, ty, txx, txy) }' "$work/samples.csv"
  col=$((col + 1))
done
