#!/bin/sh
# ROS 2 interop without ROS 2 (docs/ros2.md), both ways, with npm's @foxglove/rosmsg2-serialization as the
# independent ROS 2 CDR encoder/decoder:
#  in:  samples encoded by it (js/encode.mjs) are published on rt/ topics with ROS 2 type names by the test peer
#       and read by usvt-ingest's ROS 2 sources; the peer checks what ingest publishes (points and fields of
#       little- and big-endian clouds, a refused bad layout, the image's pixels, GPS, IMU, stamps);
#  out: a known track list and cluster list go through usvt-ros2-bridge, the peer takes the CDR bytes off DDS and
#       js/decode.mjs decodes them against vision_msgs and the shipped usvt_msgs definitions; the bridge's --mcap
#       file is read with @mcap/core and decoded with its stored ros2msg schemas (js/mcap_check.mjs).
# Exit 77 (ctest SKIP_RETURN_CODE) when node or npm is missing or the packages cannot be installed.
# Usage: ros2_interop.sh INGEST BRIDGE PEER SRC_DIR WORK_DIR DDS_CONFIG DOMAIN JPEG
set -u
ingest=$1 bridge=$2 peer=$3 src=$4 work=$5 config=$6 domain=$7 jpeg=$8
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed; the ROS 2 CDR interop check needs them" >&2
  exit 77
fi
mkdir -p "$work/js" "$work/cdr" "$work/out"
cp -r "$src/js/package.json" "$src/js/package-lock.json" "$src/js/"*.mjs "$work/js/"
cp "$src/../record/js/mcap_file.mjs" "$work/js/"  # the indexed MCAP reader the record checks use
rm -rf "$work/js/msgs" && cp -r "$src/../../../deploy/ros2/msg_definitions" "$work/js/msgs"
# Installed once per lock file (a copy of the lock marks what node_modules holds).
if ! cmp -s "$work/js/package-lock.json" "$work/js/node_modules/.usvt-installed-lock"; then
  if ! (cd "$work/js" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm ci failed (registry unreachable?); ROS 2 interop not checked" >&2
    exit 77
  fi
  cp "$work/js/package-lock.json" "$work/js/node_modules/.usvt-installed-lock"
fi
fail() { echo "FAIL: $*" >&2; [ -n "${pids:-}" ] && kill $pids 2>/dev/null; exit 1; }
pids=""

# ---- in: ROS 2 CDR -> usvt-ingest -------------------------------------------------------------------------
node "$work/js/encode.mjs" "$work/cdr" "$jpeg" || fail "encode.mjs"
# run_ingest CONFIG NAME PUBLISH_FUNCTION WANT_RADAR WANT_CAMERA WANT_GPS WANT_IMU [COUNTER>=MIN...]: usvt-ingest
# live with CONFIG, a subscriber of what it publishes (output in $work/NAME-out.txt), the samples published by
# PUBLISH_FUNCTION once the subscriber sees ingest's writers, then SIGTERM and exit code 0.
run_ingest() {
  cfg=$1 name=$2 publish=$3
  shift 3
  "$ingest" --config "$cfg" --dds-config "$config" --domain "$domain" --lockstep --quiet \
    --camera-readers 1 --radar-readers 1 --nav-readers 1 --health-period-ms 100 >"$work/$name.log" 2>&1 &
  ingest_pid=$!
  pids="$ingest_pid"
  # The subscriber's first line, "matched", says it sees ingest's writers: read through a FIFO (an event, no
  # polling); the rest of its output is copied to a file.
  rm -f "$work/$name.fifo" && mkfifo "$work/$name.fifo"
  "$peer" ingest "$domain" "$config" "$@" >"$work/$name.fifo" 2>"$work/$name-peer.log" &
  sub_pid=$!
  pids="$pids $sub_pid"
  exec 3<"$work/$name.fifo"
  read -r first <&3 || first=""
  [ "$first" = matched ] || fail "subscriber did not match ingest's writers: $(cat "$work/$name-peer.log")"
  cat <&3 >"$work/$name-out.txt" &
  copy_pid=$!
  "$publish"
  sub_rc=0
  wait "$sub_pid" || sub_rc=$?
  wait "$copy_pid"
  exec 3<&-
  [ "$sub_rc" = 0 ] || fail "ingest output incomplete: $(cat "$work/$name-out.txt")"
  kill -TERM "$ingest_pid"
  wait "$ingest_pid" || fail "usvt-ingest exited with $?: $(tail -5 "$work/$name.log")"
  pids=""
}
c="$work/cdr"
publish_sensors() {
  "$peer" publish "$domain" "$config" rt/radar/points sensor_msgs/msg/PointCloud2 "$c/cloud_le.cdr" \
    "$c/cloud_bad.cdr" "$c/cloud_be.cdr" || fail "publishing the clouds"
  "$peer" publish "$domain" "$config" rt/camera/image_raw sensor_msgs/msg/Image "$c/image.cdr" ||
    fail "publishing the image"
  "$peer" publish "$domain" "$config" rt/gps/fix sensor_msgs/msg/NavSatFix "$c/fix.cdr" || fail "publishing the fix"
  "$peer" publish "$domain" "$config" rt/imu/data sensor_msgs/msg/Imu "$c/imu.cdr" || fail "publishing the IMU sample"
}
publish_compressed() {
  "$peer" publish "$domain" "$config" rt/camera/image_raw/compressed sensor_msgs/msg/CompressedImage \
    "$c/compressed.cdr" || fail "publishing the compressed image"
}
run_ingest "$src/ingest-ros2-test.yaml" ingest publish_sensors 2 1 1 1 "radar_bad>=1" "radar_ros2_rejected>=1" \
  "radar_received>=2"

out="$work/ingest-out.txt"
expect() { grep -qx -- "$1" "$out" || fail "ingest output lacks '$1'"; }
expect "radar0_stamp_ns 1700000001500000000"
expect "radar0_points 3"
expect "radar0_point0 10.0000 0.0000 0.2500 0.5000 -3.0000 10.0031"
expect "radar0_point2 12.0000 -3.0000 0.2500 1.5000 -1.0000 12.3718"
expect "radar1_stamp_ns 1700000002500000000"
expect "radar1_point1 11.0000 -1.5000 0.2500 1.0000 -2.0000 11.1046"
expect "radar1_point2 12.0000 -3.0000 0.2500 1.5000 -1.0000 12.3718"
grep -q "radar2_" "$out" && fail "the bad cloud was published"
expect "camera_stamp_ns 1700000004250000000"
expect "camera_size 2x2"
expect "camera_bytes 0 0 255 0 255 0 255 0 0 30 20 10"
expect "gps_stamp_ns 1700000005000000000"
expect "gps_position 31.230400 121.473700 4.500"
expect "gps_valid 1"
expect "imu_stamp_ns 1700000006000000001"
expect "imu_rates 0.0100 -0.0200 0.0300"
grep -qxE "imu_heading_deg (0|360)\.000" "$out" || fail "IMU heading is not north"  # 359.99999... prints as 360
expect "radar_bad 1"
grep -q "ros2 radar 'rt/radar/points': message rejected: field 'velocity': offset 22 + 4 bytes is beyond point_step 24" \
  "$work/ingest.log" || fail "the bad layout is not in ingest's log: $(grep -i rejected "$work/ingest.log")"

# CompressedImage: the JPEG passed on byte for byte.
run_ingest "$src/ingest-ros2-compressed-test.yaml" compressed publish_compressed 0 1 0 0 "camera_received>=1"
out="$work/compressed-out.txt"
expect "camera_stamp_ns 1700000007000000007"
expect "camera_encoding 0"
expect "camera_bytes$(od -An -tu1 -N32 "$jpeg" | tr -s ' \n' '  ' | sed 's/ *$//')"

# ---- out: usvt-ros2-bridge -> ROS 2 CDR -------------------------------------------------------------------------
rm -f "$work/bridge.mcap"
"$bridge" --dds-config "$config" --domain "$domain" --mcap "$work/bridge.mcap" >"$work/bridge.log" 2>&1 &
bridge_pid=$!
pids="$bridge_pid"
rm -f "$work/dump.fifo" && mkfifo "$work/dump.fifo"
"$peer" dump "$domain" "$config" "$work/out" rt/usvt/detections:vision_msgs/msg/Detection2DArray \
  rt/usvt/tracks:usvt_msgs/msg/TrackArray rt/usvt/clusters:usvt_msgs/msg/ClusterArray >"$work/dump.fifo" \
  2>"$work/dump.log" &
dump_pid=$!
pids="$pids $dump_pid"
exec 4<"$work/dump.fifo"
read -r first <&4 || first=""
[ "$first" = matched ] || fail "dump did not match the bridge's writers: $(cat "$work/dump.log")"
"$peer" tracks "$domain" "$config" || fail "publishing the usvt tracks"
wait "$dump_pid" || fail "the bridge's messages did not arrive: $(cat "$work/dump.log")"
exec 4<&-
kill -TERM "$bridge_pid"
wait "$bridge_pid" || fail "usvt-ros2-bridge exited with $?: $(tail -5 "$work/bridge.log")"
pids=""
node "$work/js/decode.mjs" "$work/out" "$src/../../../deploy/ros2/usvt_msgs" || fail "decode.mjs"
node "$work/js/mcap_check.mjs" "$work/bridge.mcap" "$work/out" || fail "mcap_check.mjs"
echo "PASS: ROS 2 CDR in (usvt-ingest) and out (usvt-ros2-bridge) with @foxglove/rosmsg2-serialization"
