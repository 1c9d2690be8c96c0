// Every message of a recorded pipeline run (usvt-record --all --foxglove), decoded whole by
// @foxglove/omgidl-serialization (the decoder Foxglove uses for omgidl + cdr) against the IDL stored in its
// schema, with no other reader; every topic the pipeline publishes must be there, and the decoded values must
// make sense (tracks with ids and classes, clusters with points, JPEG images, radar points). The Foxglove
// channels (jsonschema + json) are parsed as Foxglove reads them and checked against the usvt messages they
// were made from (foxglove.mjs).
// Usage: node check_pipeline.mjs FILE TRACK_ROWS   (TRACK_ROWS: lines of the tracker's MOT output, > 0)
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { openIndexed } from "./mcap_file.mjs";

import { checkFoxgloveChannels } from "./foxglove.mjs";

const [file, trackRowsArg] = process.argv.slice(2);
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

const { reader, close } = await openIndexed(file);
const readers = new Map();
const jsonChannels = new Map(); // channel id -> { topic, schema }
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (channel.messageEncoding === "json") {
    jsonChannels.set(id, { topic: channel.topic, channel, schema });
    continue;
  }
  check(schema !== undefined && schema.encoding === "omgidl", `${channel.topic}: no omgidl schema`);
  if (schema === undefined) continue;
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  readers.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, definitions) });
}

const decoded = new Map(); // topic -> [message]
const foxglove = new Map(); // Foxglove topic -> [{ logTime, text }]
let failedDecodes = 0;
for await (const message of reader.readMessages()) {
  const json = jsonChannels.get(message.channelId);
  if (json !== undefined) {
    if (!foxglove.has(json.topic)) foxglove.set(json.topic, []);
    foxglove.get(json.topic).push({ logTime: message.logTime, text: new TextDecoder().decode(message.data) });
    continue;
  }
  const entry = readers.get(message.channelId);
  if (entry === undefined) continue;
  if (!decoded.has(entry.topic)) decoded.set(entry.topic, []);
  const list = decoded.get(entry.topic);
  try {
    list.push(entry.reader.readMessage(message.data));
  } catch (e) {
    if (failedDecodes++ < 10) check(false, `${entry.topic} #${list.length}: the stock decoder fails: ${e.message}`);
  }
}
check(failedDecodes === 0, `${failedDecodes} messages the stock decoder could not decode`);

const topics = [
  "usvt/camera/image", "usvt/radar/scan", "usvt/gps/fix", "usvt/imu/sample", "usvt/calibration",
  "usvt/sync/frame", "usvt/detect/detections", "usvt/cluster/clusters", "usvt/track/tracks", "usvt/track/state",
  "usvt/health", "usvt/control/sequence", "usvt/control/end_of_sequence",
];
for (const topic of topics) check((decoded.get(topic) ?? []).length > 0, `${topic}: no message recorded`);
const all = (topic) => decoded.get(topic) ?? [];

for (const im of all("usvt/camera/image")) {
  check(im.data.length > 2 && im.data[0] === 0xff && im.data[1] === 0xd8, `image ${im.header.frame}: not a JPEG`);
}
const scanPoints = all("usvt/radar/scan").reduce((n, s) => n + s.points.length, 0);
check(scanPoints > 0, "radar scans hold no points");
for (const s of all("usvt/radar/scan")) {
  for (const p of s.points) check(Number.isFinite(p.range_m) && p.range_m >= 0, `scan ${s.header.frame}: range ${p.range_m}`);
}
check(all("usvt/sync/frame").some((f) => f.points.length > 0), "no synced frame holds radar points");
const clusters = all("usvt/cluster/clusters").flatMap((c) => c.clusters);
check(clusters.length > 0, "no radar cluster recorded");
for (const c of clusters) check(c.point_count >= 1, `cluster ${c.id}: ${c.point_count} points`);
check(all("usvt/detect/detections").some((d) => d.detections.length > 0), "no detection recorded");
const tracks = all("usvt/track/tracks").flatMap((t) => t.tracks);
check(tracks.length > 0 && Number(trackRowsArg) > 0, `${tracks.length} tracks recorded, ${trackRowsArg} MOT rows`);
for (const t of tracks) {
  check(t.id > 0n && t.class_id >= 0 && t.class_id <= 3 && t.box.width_px > 0, `track ${t.id}: class ${t.class_id}`);
}
const stages = new Set(all("usvt/health").map((h) => h.stage));
for (const stage of ["ingest", "sync", "detect", "cluster", "track"]) {
  check([...stages].some((s) => s.includes(stage)), `no health of ${stage} (have ${[...stages].join(", ")})`);
}
check(all("usvt/health").some((h) => h.counters.length > 0 && h.topics.length > 0), "no health with counters and topics");

const foxgloveSummary = checkFoxgloveChannels(jsonChannels, foxglove, decoded, check);

await close();
if (failures.length > 0) {
  console.error(`${failures.length} check(s) failed:\n  ${failures.slice(0, 20).join("\n  ")}`);
  process.exit(1);
}
const summary = [...decoded].map(([t, list]) => `${t}=${list.length}`).join(" ");
console.log(`pipeline interop ok: ${summary}; every message decoded whole by @foxglove/omgidl-serialization ` +
  `(${tracks.length} tracks, ${clusters.length} clusters, ${scanPoints} radar points); Foxglove channels: ` +
  foxgloveSummary);
