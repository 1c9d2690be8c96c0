#!/usr/bin/env bash
# Runs the usvt DDS hop benchmark on the loopback config and on the iceoryx shared-memory config in the same run,
# plus ddsperf ping/pong (the floor) on loopback. Starts and stops its own RouDi for the shm runs (skipped when
# iox-roudi is not installed). As root it runs everything in a private network and mount namespace, so the UDP
# datagram counts it prints belong to the benchmark alone and its RouDi cannot meet another one (where namespaces
# cannot be made, e.g. in a chroot, it runs in the host's and says so).
# Usage: tests/bench/dds/run_hop_bench.sh BUILD_DIR [ROUNDS] [REPEATS]
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd)
rounds=${2:-2000}
repeats=${3:-1}
here=$(cd "$(dirname "$0")" && pwd)
deploy="$here/../../../deploy/cyclonedds"
bench="$build/tests/bench/dds/usvt-bench-dds-hop"
[ -x "$bench" ] || { echo "run_hop_bench: $bench not built (target usvt-bench-dds-hop)" >&2; exit 1; }

# The namespaces are tried first: unshare --mount fails where / is not a mount point (a chroot, many containers).
if [ -z "${USVT_HOP_ISOLATED:-}" ] && [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null &&
  command -v ip >/dev/null && unshare --net --mount true 2>/dev/null; then
  exec unshare --net --mount env USVT_HOP_ISOLATED=1 bash "$0" "$build" "$rounds" "$repeats"
fi
if [ -n "${USVT_HOP_ISOLATED:-}" ]; then
  ip link set lo up
  mount -t tmpfs -o size=2g tmpfs /dev/shm  # RouDi's segments
  mount -t tmpfs tmpfs /tmp                  # RouDi's and the applications' sockets
  echo "(private network namespace: udp/sample counts only this benchmark)"
else
  echo "(shared network namespace: udp/sample counts include other traffic on this host)"
fi

roudi_pid=""
stop_roudi() { if [ -n "$roudi_pid" ]; then kill "$roudi_pid" 2>/dev/null || true; wait "$roudi_pid" 2>/dev/null || true; fi; roudi_pid=""; }
trap stop_roudi EXIT

echo "== ddsperf ping/pong, 12-byte samples, loopback (round trip; one-way = half) =="
export CYCLONEDDS_URI="file://$deploy/loopback.xml"
ddsperf -D 12 -i 41 pong >/dev/null 2>&1 &
pong_pid=$!
ddsperf -D 10 -i 41 ping waitset 2>&1 | tail -4 || true
kill "$pong_pid" 2>/dev/null || true
wait "$pong_pid" 2>/dev/null || true
unset CYCLONEDDS_URI

for ((r = 1; r <= repeats; r++)); do
  echo "== run $r/$repeats: loopback.xml (UDP over 127.0.0.1) =="
  "$bench" --config "$deploy/loopback.xml" --domain 42 --rounds "$rounds"
  if command -v iox-roudi >/dev/null; then
    echo "== run $r/$repeats: shm.xml (iceoryx, RouDi with shm-roudi.toml) =="
    iox-roudi -c "$deploy/shm-roudi.toml" -l warning >/dev/null 2>&1 &
    roudi_pid=$!
    "$bench" --config "$deploy/shm.xml" --domain 43 --rounds "$rounds" 2> >(grep -v "RouDi" >&2)
    stop_roudi
  else
    echo "== shm.xml skipped: iox-roudi not installed (apt-get install iceoryx) =="
  fi
done
