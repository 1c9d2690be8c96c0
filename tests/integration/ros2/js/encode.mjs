// Writes ROS 2 samples as CDR with @foxglove/rosmsg2-serialization (an encoder independent of usvt and of
// Cyclone DDS), against the published message definitions (msgs/). The values are what ros2_interop.sh
// expects usvt-ingest to publish.
// Usage: node encode.mjs OUT_DIR JPEG_FILE
import { readFileSync, writeFileSync } from "node:fs";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";

import { definitions } from "./msgdefs.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const roots = [join(here, "msgs")];
const [out, jpegFile] = process.argv.slice(2);

const write = (type, name, message) => {
  const bytes = new MessageWriter(definitions(roots, type)).writeMessage(message);
  writeFileSync(join(out, name), bytes);
};

// Radar: x, y, z float32, a gap, velocity float32 at 16, rcs int16 at 20; 24-byte points.
const FLOAT32 = 7;
const INT16 = 3;
function cloud(sec, bigEndian, velocityOffset) {
  const step = 24;
  const n = 3;
  const data = new Uint8Array(step * n);
  const view = new DataView(data.buffer);
  const le = !bigEndian;
  for (let i = 0; i < n; ++i) {
    view.setFloat32(i * step + 0, 10 + i, le);
    view.setFloat32(i * step + 4, 0 - 1.5 * i, le);
    view.setFloat32(i * step + 8, 0.25, le);
    view.setFloat32(i * step + 16, 0.5 * (i + 1), le);
    view.setInt16(i * step + 20, -3 + i, le);
  }
  return {
    header: { stamp: { sec, nanosec: 500000000 }, frame_id: "radar" },
    height: 1,
    width: n,
    fields: [
      { name: "x", offset: 0, datatype: FLOAT32, count: 1 },
      { name: "y", offset: 4, datatype: FLOAT32, count: 1 },
      { name: "z", offset: 8, datatype: FLOAT32, count: 1 },
      { name: "velocity", offset: velocityOffset, datatype: FLOAT32, count: 1 },
      { name: "rcs", offset: 20, datatype: INT16, count: 1 },
    ],
    is_bigendian: bigEndian,
    point_step: step,
    row_step: step * n,
    data,
    is_dense: true,
  };
}
write("sensor_msgs/PointCloud2", "cloud_le.cdr", cloud(1700000001, false, 16));
write("sensor_msgs/PointCloud2", "cloud_be.cdr", cloud(1700000002, true, 16));
// Bad layout: velocity at 22 runs past the 24-byte point.
write("sensor_msgs/PointCloud2", "cloud_bad.cdr", cloud(1700000003, false, 22));

// Camera: 2x2 rgb8, rows padded to 8 bytes.
write("sensor_msgs/Image", "image.cdr", {
  header: { stamp: { sec: 1700000004, nanosec: 250000000 }, frame_id: "camera" },
  height: 2,
  width: 2,
  encoding: "rgb8",
  is_bigendian: 0,
  step: 8,
  data: new Uint8Array([255, 0, 0, 0, 255, 0, 9, 9, 0, 0, 255, 10, 20, 30, 9, 9]),
});

write("sensor_msgs/CompressedImage", "compressed.cdr", {
  header: { stamp: { sec: 1700000007, nanosec: 7 }, frame_id: "camera" },
  format: "jpeg",
  data: new Uint8Array(readFileSync(jpegFile)),
});

write("sensor_msgs/NavSatFix", "fix.cdr", {
  header: { stamp: { sec: 1700000005, nanosec: 0 }, frame_id: "gps" },
  status: { status: 0, service: 1 },
  latitude: 31.2304,
  longitude: 121.4737,
  altitude: 4.5,
  position_covariance: new Float64Array(9),
  position_covariance_type: 0,
});

// ENU yaw +90 deg (facing north): heading 0.
write("sensor_msgs/Imu", "imu.cdr", {
  header: { stamp: { sec: 1700000006, nanosec: 1 }, frame_id: "imu" },
  orientation: { x: 0, y: 0, z: Math.SQRT1_2, w: Math.SQRT1_2 },
  orientation_covariance: new Float64Array(9),
  angular_velocity: { x: 0.01, y: -0.02, z: 0.03 },
  angular_velocity_covariance: new Float64Array(9),
  linear_acceleration: { x: 0, y: 0, z: 9.81 },
  linear_acceleration_covariance: new Float64Array(9),
});
console.log("encoded");
