#!/bin/sh
# Recorder throughput at the pipeline's rates: the test publisher at 30 ticks/s sends a 200 KB camera image
# per tick (30 Hz), a 1000-point radar scan, a track list every 2nd tick (15 Hz) and health every 10th (3 Hz);
# usvt-record records everything. Prints published vs recorded counts, samples/s and MB/s of the recorder.
# Usage: throughput.sh BUILD_DIR SECONDS DOMAIN [WORK_DIR] [TICKS_PER_S (30; higher to stress the recorder)]
set -eu
build=$1 seconds=$2 domain=$3 work=${4:-/tmp/usvt-record-throughput} rate=${5:-30}
config="$(cd "$(dirname "$0")/../../.." && pwd)/deploy/cyclonedds/loopback.xml"
mkdir -p "$work"
file="$work/throughput.mcap"
rm -f "$file"
ticks=$((seconds * rate))
"$build/services/tools/record/usvt-record" --all --out "$file" --domain "$domain" --dds-config "$config" \
  --log-level warn > "$work/record.out" &
recorder=$!
start=$(date +%s.%N)
"$build/tests/integration/record/usvt_test_record_publisher" "$domain" "$config" "$ticks" "$rate" 1000 200000
end=$(date +%s.%N)
kill -INT "$recorder"
wait "$recorder"
cat "$work/record.out"
"$build/services/tools/record/usvt-record" info "$file" | tail -6
messages=$(sed -n 's/^recorded \([0-9]*\) messages, \([0-9]*\) bytes.*/\1/p' "$work/record.out")
bytes=$(sed -n 's/^recorded \([0-9]*\) messages, \([0-9]*\) bytes.*/\2/p' "$work/record.out")
echo "$messages $bytes $start $end" | awk '{ d = $4 - $3; printf "publishing took %.1f s: %.0f samples/s, %.2f MB/s recorded\n", d, $1 / d, $2 / d / 1e6 }'
