// Checks of the Foxglove channels of a usvt recording (usvt-record --foxglove): JSON schema encoding, JSON
// messages holding every top-level field of their schema, bytes as base64 (what Foxglove's JSON support
// requires), and values that match the usvt messages they were made from (decoded by the caller with
// @foxglove/omgidl-serialization): the n-th message of a Foxglove channel comes from the n-th sample of its
// source topic.

const expectedChannels = {
  "/usvt/camera/image": ["foxglove.CompressedImage", "usvt/camera/image"],
  "/usvt/camera/detections": ["foxglove.ImageAnnotations", "usvt/detect/detections"],
  "/usvt/camera/tracks": ["foxglove.ImageAnnotations", "usvt/track/tracks"],
  "/usvt/camera/radar": ["foxglove.ImageAnnotations", "usvt/sync/frame"],
  "/usvt/radar/points": ["foxglove.PointCloud", "usvt/radar/scan"],
  "/usvt/bev/clusters": ["foxglove.SceneUpdate", "usvt/cluster/clusters"],
  "/usvt/bev/tracks": ["foxglove.SceneUpdate", "usvt/track/tracks"],
  "/tf": ["foxglove.FrameTransform", "usvt/calibration"],
};
const className = ["ship", "boat", "vessel", "unknown"];
const POINT_HAS_UV = 4, POINT_BEHIND_CAMERA = 8, POINT_OUTSIDE_IMAGE = 16;

// The fields of a JSON Schema without a "type" of their own (a "$ref" instead, say): readers that walk a
// schema field by field, as Foxglove Studio does, refuse the channel for one of them.
function untypedFields(node, path, out = []) {
  if (typeof node.type !== "string") out.push(path);
  for (const [key, value] of Object.entries(node.properties ?? {})) untypedFields(value, `${path}.${key}`, out);
  if (node.items !== undefined) untypedFields(node.items, `${path}[]`, out);
  return out;
}

const close = (a, b, tol = 1e-6) => Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));
const stampOf = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nsec);

export function checkFoxgloveChannels(jsonChannels, foxglove, decoded, check) {
  const schemas = new Map();
  for (const { topic, channel, schema } of jsonChannels.values()) {
    const want = expectedChannels[topic];
    check(want !== undefined, `unexpected Foxglove channel ${topic}`);
    check(schema !== undefined && schema.encoding === "jsonschema", `${topic}: schema encoding ${schema?.encoding}`);
    if (want === undefined || schema === undefined) continue;
    check(schema.name === want[0], `${topic}: schema ${schema.name}, expected ${want[0]}`);
    check(channel.metadata.get("usvt_source") === want[1], `${topic}: source ${channel.metadata.get("usvt_source")}`);
    const parsed = JSON.parse(new TextDecoder().decode(schema.data));
    check(parsed.type === "object" && parsed.title === want[0], `${topic}: schema is not an object schema`);
    const untyped = untypedFields(parsed, want[0]);
    check(untyped.length === 0, `${topic}: schema fields without a type: ${untyped.slice(0, 5).join(", ")}`);
    schemas.set(topic, parsed);
  }
  for (const topic of Object.keys(expectedChannels)) {
    check((foxglove.get(topic) ?? []).length > 0, `${topic}: no Foxglove message`);
  }
  const messages = new Map();
  for (const [topic, list] of foxglove) {
    const schema = schemas.get(topic);
    const parsed = [];
    for (const [i, m] of list.entries()) {
      let value;
      try {
        value = JSON.parse(m.text);
      } catch (e) {
        check(false, `${topic} #${i}: not JSON: ${e.message}`);
        continue;
      }
      if (schema !== undefined) {
        const keys = Object.keys(value).sort().join(",");
        const want = Object.keys(schema.properties).sort().join(",");
        check(keys === want, `${topic} #${i}: fields ${keys}, schema has ${want}`);
      }
      parsed.push(value);
    }
    messages.set(topic, parsed);
  }
  const pairs = (topic) => {
    const source = expectedChannels[topic][1];
    const fox = messages.get(topic) ?? [];
    const src = decoded.get(source) ?? [];
    check(fox.length === src.length, `${topic}: ${fox.length} messages for ${src.length} samples of ${source}`);
    return fox.slice(0, src.length).map((f, i) => [f, src[i]]);
  };

  for (const [img, src] of pairs("/usvt/camera/image")) {
    const bytes = Buffer.from(img.data, "base64");
    check(img.format === "jpeg" && img.frame_id === "camera", `image: format ${img.format} frame ${img.frame_id}`);
    check(bytes.equals(Buffer.from(src.data)), `image ${src.header.frame}: base64 data differs from the CameraImage`);
    check(stampOf(img.timestamp) === BigInt(src.header.stamp_ns), `image ${src.header.frame}: timestamp`);
  }
  let boxes = 0;
  for (const [ann, src] of pairs("/usvt/camera/tracks")) {
    check(ann.points.length === src.tracks.length && ann.texts.length === src.tracks.length,
      `tracks ${src.header.frame}: ${ann.points.length} boxes for ${src.tracks.length} tracks`);
    src.tracks.forEach((t, j) => {
      const box = ann.points[j];
      if (box === undefined) return;
      check(box.type === 2 && box.points.length === 4, `track ${t.id}: not a closed box`);
      check(close(box.points[0].x, t.box.left_px) && close(box.points[2].y, t.box.top_px + t.box.height_px),
        `track ${t.id}: box corners differ`);
      const label = `#${t.id} ${className[t.class_id] ?? "unknown"} `;
      check(ann.texts[j].text.startsWith(label), `track ${t.id}: label "${ann.texts[j].text}", expected "${label}..."`);
      ++boxes;
    });
  }
  for (const [ann, src] of pairs("/usvt/camera/detections")) {
    check(ann.points.length === src.detections.length, `detections ${src.header.frame}: box count`);
  }
  let projected = 0;
  for (const [ann, src] of pairs("/usvt/camera/radar")) {
    const inside = src.points.filter((p) => (p.flags & POINT_HAS_UV) !== 0 &&
      (p.flags & (POINT_BEHIND_CAMERA | POINT_OUTSIDE_IMAGE)) === 0);
    const pts = ann.points[0];
    check(pts !== undefined && pts.type === 1 && pts.points.length === inside.length,
      `radar on image ${src.header.frame}: ${pts?.points.length} points, ${inside.length} in the image`);
    check(pts === undefined || pts.outline_colors.length === pts.points.length, "radar on image: colours per point");
    if (pts !== undefined && inside.length > 0) {
      check(close(pts.points[0].x, inside[0].u_px, 1e-5) && close(pts.points[0].y, inside[0].v_px, 1e-5),
        `radar on image ${src.header.frame}: first point at ${pts.points[0].x},${pts.points[0].y}`);
    }
    projected += inside.length;
  }
  for (const [cloud, src] of pairs("/usvt/radar/points")) {
    const data = Buffer.from(cloud.data, "base64");
    check(cloud.frame_id === "radar" && data.length === cloud.point_stride * src.points.length,
      `cloud ${src.header.frame}: ${data.length} bytes for ${src.points.length} points of ${cloud.point_stride}`);
    const x = cloud.fields.find((f) => f.name === "x");
    if (src.points.length > 0 && x !== undefined && x.type === 7) {
      check(close(data.readFloatLE(x.offset), src.points[0].x_m), `cloud ${src.header.frame}: first x`);
    }
  }
  let clusterEntities = 0;
  for (const [scene, src] of pairs("/usvt/bev/clusters")) {
    check(scene.deletions.length === 1 && scene.deletions[0].type === 1, "clusters scene: no delete-all first");
    check(scene.entities.length === src.clusters.length, `clusters ${src.header.frame}: entity count`);
    scene.entities.forEach((e, j) => {
      const c = src.clusters[j];
      const p = e.cubes[0]?.pose.position;
      check(e.frame_id === "radar" && p !== undefined && close(p.x, c.centroid_x_m) && close(p.y, c.centroid_y_m),
        `cluster ${c.id}: cube not at its centroid`);
      ++clusterEntities;
    });
  }
  let trackEntities = 0;
  for (const [scene, src] of pairs("/usvt/bev/tracks")) {
    const placed = src.tracks.filter((t) => t.radar_position_valid);
    check(scene.entities.length === placed.length, `bev tracks ${src.header.frame}: entity count`);
    scene.entities.forEach((e, j) => {
      const t = placed[j];
      check(e.id === `track/${t.id}` && close(e.cubes[0].pose.position.x, t.radar_x_m), `bev track ${t.id}`);
      ++trackEntities;
    });
  }
  const tf = (messages.get("/tf") ?? [])[0];
  const calib = (decoded.get("usvt/calibration") ?? [])[0];
  if (tf !== undefined && calib !== undefined) {
    const m = calib.radar_to_camera;
    check(tf.parent_frame_id === "camera" && tf.child_frame_id === "radar", "tf: frames");
    check(close(tf.translation.x, m[3]) && close(tf.translation.y, m[7]) && close(tf.translation.z, m[11]),
      "tf: translation differs from radar_to_camera");
    const q = tf.rotation;
    check(close(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1, 1e-9), "tf: rotation not a unit quaternion");
    // R[0][0] from the quaternion equals the calibration's.
    check(close(1 - 2 * (q.y * q.y + q.z * q.z), m[0], 1e-6), "tf: rotation differs from radar_to_camera");
  }
  return [...messages].map(([t, l]) => `${t}=${l.length}`).join(" ") +
    ` (${boxes} track boxes, ${projected} projected radar points, ${clusterEntities} cluster and ` +
    `${trackEntities} track entities)`;
}
