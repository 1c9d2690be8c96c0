#!/usr/bin/env bash
# Runs the usvt DDS hop benchmark and ddsperf ping/pong (the floor) in the same run, on the loopback config.
# Usage: tests/bench/dds/run_hop_bench.sh BUILD_DIR [ROUNDS]
set -euo pipefail
build=${1:?build dir}
rounds=${2:-2000}
here=$(cd "$(dirname "$0")" && pwd)
config="$here/../../../deploy/cyclonedds/loopback.xml"
export CYCLONEDDS_URI="file://$config"
echo "== ddsperf ping/pong, 12-byte samples (round trip; one-way = half) =="
ddsperf -D 12 -i 41 pong >/dev/null 2>&1 &
pong_pid=$!
ddsperf -D 10 -i 41 ping waitset 2>&1 | tail -4 || true
kill "$pong_pid" 2>/dev/null || true
wait "$pong_pid" 2>/dev/null || true
echo "== usvt hop (Writer/Reader wrappers, reliable QoS) =="
"$build/tests/bench/dds/usvt-bench-dds-hop" --config "$config" --domain 42 --rounds "$rounds"
