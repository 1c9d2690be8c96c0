#!/usr/bin/env bash
# Screenshots of usvt's Foxglove channels in Foxglove Studio: the open-source Studio core from npm
# (@foxglove/studio-base 1.48.0, the last one published) in a host page (index.html, host.js) served by
# server.mjs and driven in headless Chromium by shoot.mjs (playwright-core), which imports the layout through
# the app's Layouts > Import layout and takes the screenshots. The recording is used as usvt-record wrote it
# and the live view connects to usvt-foxglove directly.
#
#   1. the recording with deploy/foxglove/usvt-layout.json as shipped: foxglove-studio148-shipped.png (what
#      Studio 1.48 makes of the shipped files: its Image panel of that type is experimental in 1.48 and draws
#      nothing) and foxglove-studio148-problems.png (the same with the data source's problem list open: the
#      omgidl/cdr topics, which Studio 1.48 cannot decode);
#   2. the recording with the layout's Image panel written as Studio 1.48's (layout_for_studio148.mjs):
#      foxglove-layout.png (all panels), foxglove-camera.png (the camera panel: image, radar points, detections,
#      tracks) and foxglove-bev.png (the 3D panel: the bird's-eye view of tracks, clusters and radar points);
#   3. live: usvt-foxglove fed by usvt-play replaying the recording, with the layout of 2: foxglove-live.png
#      (skipped with --no-live).
#
# Usage: screenshots.sh OUT_DIR [--mcap FILE] [--build DIR] [--no-live] [--seek FRACTION] [--domain N]
#   --mcap FILE   use this recording (made with usvt-record --all --foxglove) instead of making one
#                 (make_recording.sh: a simulated sequence through the five stages in lockstep)
# Needs node and npm (the pinned packages go to ${XDG_CACHE_HOME:-$HOME/.cache}/usvt/foxglove-studio) and
# Chromium (CHROMIUM=/path, else chromium or chromium-browser on PATH). Exits 77 when one is missing.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../../.." && pwd)
out="" mcap="" build="$src/build" live=1 seek=0.75 domain=$((150 + $$ % 50))
while [ $# -gt 0 ]; do
  case "$1" in
    --mcap) mcap=$(realpath "$2"); shift 2 ;;
    --build) build=$(realpath "$2"); shift 2 ;;
    --no-live) live=0; shift ;;
    --seek) seek=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "usage: $0 OUT_DIR [--mcap FILE] [--build DIR] [--no-live] [--seek F] [--domain N]" >&2; exit 2; }
mkdir -p "$out" && out=$(realpath "$out")

chromium=${CHROMIUM:-}
if [ -z "$chromium" ]; then
  chromium=$(command -v chromium || command -v chromium-browser || true)
fi
if [ -z "$chromium" ] || [ ! -x "$chromium" ]; then
  echo "SKIP: Chromium not found. Install it (Debian: apt-get install chromium) or set CHROMIUM=/path/to/chrome" >&2
  exit 77
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed; the screenshots need them" >&2
  exit 77
fi

# The pinned packages (package-lock.json), installed once per lock file into the cache.
cache=${XDG_CACHE_HOME:-$HOME/.cache}/usvt/foxglove-studio
mkdir -p "$cache"
cp "$here/package.json" "$here/package-lock.json" "$cache/"
if ! cmp -s "$cache/package-lock.json" "$cache/node_modules/.usvt-installed-lock"; then
  echo "installing the pinned npm packages into $cache" >&2
  if ! (cd "$cache" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm ci failed (registry unreachable?)" >&2
    exit 77
  fi
  cp "$cache/package-lock.json" "$cache/node_modules/.usvt-installed-lock"
fi
# The node scripts run from the cache, beside the packages they import.
cp "$here"/*.mjs "$cache/"

work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "FAIL: $*" >&2
  for log in "$work"/*.log; do [ -s "$log" ] && { echo "--- $(basename "$log")"; tail -n 20 "$log"; }; done
  exit 1
}
# wait_listening LOG: the port a server printed as "listening PORT" (waits up to 30 s).
wait_listening() {
  local port=""
  for _ in $(seq 300); do
    port=$(sed -n 's/^listening \([0-9]*\)$/\1/p; s/^usvt-foxglove listening on ws:\/\/[^:]*:\([0-9]*\).*$/\1/p' "$1" |
      head -1)
    [ -n "$port" ] && { echo "$port"; return 0; }
    sleep 0.1
  done
  return 1
}
start=$(date +%s)

if [ -z "$mcap" ]; then
  mcap="$work/usvt-run.mcap"
  echo "making a recording (make_recording.sh)" >&2
  "$here/make_recording.sh" "$build" "$src" "$mcap" "$domain" >"$work/record.log" 2>&1 ||
    fail "make_recording.sh failed"
  sed -n '1,2p' "$work/record.log" >&2
fi
[ -f "$mcap" ] || fail "no recording $mcap"
mkdir -p "$work/layouts"
cp "$src/deploy/foxglove/usvt-layout.json" "$work/layouts/usvt-layout.json"
node "$cache/layout_for_studio148.mjs" "$work/layouts/usvt-layout.json" "$work/layouts/usvt-layout-studio148.json" ||
  fail "layout_for_studio148.mjs"

# The recording is served by name: link it into the work folder under a fixed name.
ln -sf "$mcap" "$work/usvt-run.mcap" 2>/dev/null || true
node "$here/server.mjs" 0 "$cache/node_modules" "$work/layouts" "$work/usvt-run.mcap" >"$work/server.log" 2>&1 &
pids+=($!)
port=$(wait_listening "$work/server.log") || fail "server.mjs did not start"
base="http://127.0.0.1:$port/"

# job NAME SOURCE_DS SOURCE_URL LAYOUT SETTINGS_JSON SHOTS_JSON: writes $work/NAME.json for shoot.mjs.
job() {
  cat >"$work/$1.json" <<EOF
{ "chromium": "$chromium", "base": "$base", "source": {"ds": "$2", "url": "$3"},
  "layout": "/layout/$4", "settings": $5, "seek": $seek, "settle": 6000, "out": "$out",
  "report": "$1-report.json", "shots": $6 }
EOF
}
shoot() {
  echo "shooting $1" >&2
  # In the background and waited for, so that a signal reaches the cleanup at once.
  (cd "$cache" && exec node shoot.mjs "$work/$1.json") >"$work/$1.log" 2>&1 &
  local shooter=$!
  pids+=("$shooter")
  wait "$shooter" || fail "shoot.mjs $1"
  pids=("${pids[@]:0:${#pids[@]}-1}")
  grep '^shot \|^layout \|^problems \|^panels ' "$work/$1.log" >&2
}

job shipped remote-file "${base}data/usvt-run.mcap" usvt-layout.json '{"enableNewImagePanel": true}' \
  '[{"name": "foxglove-studio148-shipped.png"}, {"name": "foxglove-studio148-problems.png", "problems": true}]'
shoot shipped
job file remote-file "${base}data/usvt-run.mcap" usvt-layout-studio148.json '{}' \
  '[{"name": "foxglove-layout.png"}, {"name": "foxglove-camera.png", "panel": 0}, {"name": "foxglove-bev.png", "panel": 1}]'
shoot file

if [ "$live" -eq 1 ]; then
  dds="$src/deploy/cyclonedds/loopback.xml"
  for exe in tools/foxglove/usvt-foxglove tools/record/usvt-play; do
    [ -x "$build/services/$exe" ] || fail "$build/services/$exe not built"
  done
  "$build/services/tools/foxglove/usvt-foxglove" --port 0 --domain "$domain" --dds-config "$dds" \
    --log-level warn >"$work/foxglove.log" 2>&1 &
  pids+=($!)
  fox_port=$(wait_listening "$work/foxglove.log") || fail "usvt-foxglove did not start"
  # The lockstep recording spans about 2 s: replay it at a tenth of its speed, over and over.
  "$build/services/tools/record/usvt-play" "$mcap" --loop --rate 0.1 --domain "$domain" --dds-config "$dds" \
    --log-level warn >"$work/play.log" 2>&1 &
  pids+=($!)
  job live foxglove-websocket "ws://127.0.0.1:$fox_port" usvt-layout-studio148.json '{}' \
    '[{"name": "foxglove-live.png"}]'
  shoot live
fi
echo "screenshots in $out ($(($(date +%s) - start)) s)" >&2
