// Decodes what usvt-ros2-bridge wrote (CDR bytes as taken off DDS) with @foxglove/rosmsg2-serialization against
// the published vision_msgs definitions and the shipped usvt_msgs package (deploy/ros2/usvt_msgs), and checks
// every value against the track list and clusters the test peer published.
// Usage: node decode.mjs DIR USVT_MSGS_ROOT
import { readFileSync } from "node:fs";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

import { definitions } from "./msgdefs.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const [dir, usvtMsgs] = process.argv.slice(2);
const roots = [join(here, "msgs"), dirname(usvtMsgs)];
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};
const read = (type, file) => {
  const bytes = readFileSync(join(dir, file));
  check(bytes[0] === 0 && bytes[1] === 1, `${file}: encapsulation ${bytes[0]} ${bytes[1]} is not plain CDR LE`);
  return new MessageReader(definitions(roots, type)).readMessage(bytes);
};
const near = (a, b) => Math.abs(a - b) < 1e-9;

const det = read("vision_msgs/Detection2DArray", "Detection2DArray.cdr");
check(det.header.stamp.sec === 1700000000 && det.header.stamp.nanosec === 123456789, "detections stamp");
check(det.header.frame_id === "camera", `detections frame_id ${det.header.frame_id}`);
check(det.detections.length === 2, `detections: ${det.detections.length}`);
const [d0, d1] = det.detections;
check(d0.id === "7" && d1.id === "12345678901", `detection ids ${d0.id} ${d1.id}`);
check(d0.results.length === 1 && d0.results[0].hypothesis.class_id === "boat", "detection 0 class");
check(near(d0.results[0].hypothesis.score, 0.875), "detection 0 score");
check(near(d0.results[0].pose.pose.orientation.w, 1), "detection 0 pose orientation");
check(near(d0.bbox.center.position.x, 120) && near(d0.bbox.center.position.y, 60), "detection 0 centre");
check(near(d0.bbox.size_x, 40) && near(d0.bbox.size_y, 20), "detection 0 size");
check(d1.results[0].hypothesis.class_id === "ship", "detection 1 class");
check(near(d1.bbox.center.position.x, 700.5) && near(d1.bbox.center.position.y, 345.25), "detection 1 centre");

const tracks = read("usvt_msgs/TrackArray", "TrackArray.cdr");
check(tracks.sequence_name === "live" && tracks.frame === 42, "track array sequence/frame");
check(tracks.tracker === "bytetrack" && tracks.rcm === true && tracks.camera_only === false, "track array flags");
check(tracks.tracks.length === 2, `tracks: ${tracks.tracks.length}`);
const [t0, t1] = tracks.tracks;
check(t0.id === 7n && t0.class_id === 1 && t0.class_name === "boat", "track 0 identity");
check(near(t0.left_px, 100) && near(t0.top_px, 50) && near(t0.width_px, 40) && near(t0.height_px, 20), "track 0 box");
check(t0.state === 1 && t0.radar_supported === true && t0.hits === 12 && near(t0.range_m, 83.5), "track 0 radar");
check(t1.id === 12345678901n && t1.state === 2, "track 1 id/state");
check(t1.world_valid === true && near(t1.course_deg, 271.5) && near(t1.latitude_deg, 31.2304), "track 1 world");

const clusters = read("usvt_msgs/ClusterArray", "ClusterArray.cdr");
check(clusters.header.frame_id === "radar" && clusters.frame === 42 && clusters.input_points === 99, "cluster array");
check(clusters.clusters.length === 1, `clusters: ${clusters.clusters.length}`);
const c = clusters.clusters[0];
check(c.id === 3 && near(c.centroid_x_m, 80.25) && near(c.centroid_y_m, -4.5) && c.point_count === 17, "cluster 0");
check(c.velocity_valid === true && near(c.velocity_x_mps, 1.5) && c.image_box_valid === false, "cluster 0 flags");
check(c.class_hint === -1, "cluster 0 class hint");

if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  process.exit(1);
}
console.log("decoded: Detection2DArray 2 detections, TrackArray 2 tracks, ClusterArray 1 cluster: all values as sent");
