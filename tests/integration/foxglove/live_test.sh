#!/usr/bin/env bash
# usvt-foxglove against a real Foxglove WebSocket protocol client: the test publisher's samples reach a
# subscribed @foxglove/ws-protocol client as the Foxglove channels and the topics' own channels, and a second
# client that stops reading only loses its own frames (js/client.mjs).
# Exit 77 (ctest SKIP_RETURN_CODE) when node or npm is missing or the packages cannot be installed.
# Usage: live_test.sh FOXGLOVE_BIN PUBLISHER_BIN JS_SRC_DIR WORK_DIR DDS_CONFIG DOMAIN
set -uo pipefail
server_bin=$1 publisher=$2 js_src=$3 work=$4 config=$5 domain=$6
count=120 points=50 image_bytes=200001
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed; the Foxglove WebSocket check needs them" >&2
  exit 77
fi
mkdir -p "$work"
cp "$js_src/package.json" "$js_src/package-lock.json" "$js_src"/*.mjs "$work/"
# Installed once per lock file (a copy of the lock it was installed from is kept beside the packages).
if ! cmp -s "$work/package-lock.json" "$work/node_modules/.usvt-installed-lock"; then
  if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm ci failed (registry unreachable?); usvt-foxglove not checked" >&2
    exit 77
  fi
  cp "$work/package-lock.json" "$work/node_modules/.usvt-installed-lock"
fi
out="$work/server.out"
fifo="$work/server.fifo"
rm -f "$fifo"
mkfifo "$fifo"
# Small queues (32 frames, 8 MiB) so the stalled client overflows its own queue quickly.
"$server_bin" --port 0 --domain "$domain" --dds-config "$config" --queue-frames 32 --queue-mb 8 \
  --log-level warn >"$fifo" 2>"$work/server.log" &
server=$!
exec 3<"$fifo"
# The server's first line says where it listens (read blocks until it does, or it exits).
first=""
if ! read -r first <&3; then
  echo "FAIL: usvt-foxglove exited before listening" >&2
  cat "$work/server.log" >&2
  exit 1
fi
cat <&3 >"$out" &
drain=$!
url=$(printf '%s\n' "$first" | sed -n 's/^usvt-foxglove listening on \(ws:[^ ]*\)$/\1/p')
[ -n "$url" ] || { echo "FAIL: unexpected first line: $first" >&2; kill -INT "$server"; exit 1; }
stop_server() { kill -INT "$server" 2>/dev/null; wait "$server"; wait "$drain"; }
node "$work/client.mjs" "$url" "$count" "$image_bytes" -- \
  "$publisher" "$domain" "$config" "$count" 30 "$points" "$image_bytes"
status=$?
stop_server
cat "$out"
[ "$status" -eq 0 ] || { echo "FAIL: the client's checks failed" >&2; tail -n 20 "$work/server.log" >&2; exit 1; }
dropped=$(sed -n 's/.* sent, \([0-9]*\) dropped from full viewer queues.*/\1/p' "$out")
if [ -z "$dropped" ] || [ "$dropped" -eq 0 ]; then
  echo "FAIL: the stalled client's frames were not dropped (dropped=${dropped:-none})" >&2
  exit 1
fi
bad=$(sed -n 's/.* dropped from full viewer queues, \([0-9]*\) bad client messages.*/\1/p' "$out")
if [ -z "$bad" ] || [ "$bad" -lt 4 ]; then  # the refused upgrade and three bad messages
  echo "FAIL: ${bad:-no} bad client messages counted, expected at least 4" >&2
  exit 1
fi
echo "slow viewer: $dropped frames dropped from its queue; the subscribed client got its messages; $bad bad requests counted"
