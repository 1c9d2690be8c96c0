#!/bin/sh
# Interop: record the test publisher with usvt-record, then read the file with npm's @mcap/core and decode
# every message whole with @foxglove/omgidl-serialization against the stored schema (js/check.mjs).
# Exit 77 (ctest SKIP_RETURN_CODE) when node or npm is missing or the packages cannot be installed.
# Usage: interop_test.sh RECORD_BIN PUBLISHER_BIN JS_SRC_DIR WORK_DIR DDS_CONFIG DOMAIN
set -u
record=$1 publisher=$2 js_src=$3 work=$4 config=$5 domain=$6
count=60 points=100 image_bytes=1001
. "$(dirname "$0")/npm_workdir.sh"
npm_workdir "$js_src" "$work"
file="$work/interop.mcap"
rm -f "$file"
wire="$work/interop_wire.mcap"
rm -f "$wire"
"$record" --all --out "$file" --domain "$domain" --dds-config "$config" --log-level warn &
recorder=$!
# The control: the same run as received (XCDR2), which the decoder cannot read whole.
"$record" --all --cdr wire --out "$wire" --domain "$domain" --dds-config "$config" --log-level warn &
wire_recorder=$!
if ! "$publisher" "$domain" "$config" "$count" 60 "$points" "$image_bytes" 2; then
  echo "FAIL: test publisher failed" >&2
  kill -9 "$recorder" "$wire_recorder"
  exit 1
fi
kill -INT "$recorder" "$wire_recorder"
wait "$recorder" || { echo "FAIL: usvt-record exited with $?" >&2; exit 1; }
wait "$wire_recorder" || { echo "FAIL: usvt-record --cdr wire exited with $?" >&2; exit 1; }
node "$work/check.mjs" "$file" "$count" "$points" "$image_bytes" || exit 1
node "$work/check_wire.mjs" "$wire"
