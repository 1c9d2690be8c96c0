// Independent check of a usvt recording: @mcap/core reads the file (indexed, through the summary), and
// @foxglove/omgidl-serialization decodes every message against the IDL stored in its schema.
// Usage: node check.mjs FILE COUNT POINTS   (COUNT ticks of the test publisher, POINTS per radar scan;
// POINTS is checked by the C++ integration test, which decodes with the compiled types)
import { McapIndexedReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { open } from "node:fs/promises";

const [file, countArg, pointsArg] = process.argv.slice(2);
const count = Number(countArg);
const points = Number(pointsArg);
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

const handle = await open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buffer = new Uint8Array(Number(size));
    await handle.read(buffer, 0, Number(size), Number(offset));
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
const readers = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  check(schema !== undefined, `channel ${channel.topic} has no schema`);
  if (schema === undefined) continue;
  check(schema.encoding === "omgidl", `schema ${schema.name}: encoding ${schema.encoding}`);
  check(channel.messageEncoding === "cdr", `channel ${channel.topic}: encoding ${channel.messageEncoding}`);
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  // @foxglove/omgidl-serialization 1.0.3 does not read the DHEADER that XCDR2 puts before a sequence or
  // array of structs, so such members (and what follows them) are cut from appendable structs: an appendable
  // type may legally be read with fewer trailing members, the DHEADER says where the struct ends.
  const trimmed = [];
  for (const def of definitions) {
    if (def.aggregatedKind !== "struct" || def.annotations?.appendable === undefined) continue;
    const cut = def.definitions.findIndex((f) => f.isComplex === true && f.isArray === true);
    if (cut >= 0) {
      trimmed.push(`${def.name}.${def.definitions[cut].name}`);
      def.definitions = def.definitions.slice(0, cut);
    }
  }
  readers.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, definitions), trimmed });
}

const counts = new Map();
const decoded = new Map();
for await (const message of reader.readMessages()) {
  const entry = readers.get(message.channelId);
  if (entry === undefined) continue;
  counts.set(entry.topic, (counts.get(entry.topic) ?? 0) + 1);
  const value = entry.reader.readMessage(message.data);
  if (!decoded.has(entry.topic)) decoded.set(entry.topic, []);
  decoded.get(entry.topic).push(value);
}

const expected = {
  "usvt/radar/scan": count,
  "usvt/health": Math.ceil(count / 10),
  "usvt/track/tracks": Math.ceil(count / 2),
  "usvt/calibration": 1,
};
for (const [topic, n] of Object.entries(expected)) {
  check(counts.get(topic) === n, `${topic}: ${counts.get(topic) ?? 0} messages, expected ${n}`);
}
(decoded.get("usvt/radar/scan") ?? []).forEach((scan, i) => {
  check(BigInt(scan.header.seq) === BigInt(i + 1), `radar ${i}: header.seq ${scan.header.seq}`);
  check(scan.header.sequence_name === `seq-${i + 1}`, `radar ${i}: sequence_name ${scan.header.sequence_name}`);
  check(scan.header.frame === ((i + 1) % 1000) + 1, `radar ${i}: header.frame ${scan.header.frame}`);
  check(BigInt(scan.header.stamp_ns) === 1700000000000000000n + BigInt(i + 1), `radar ${i}: stamp ${scan.header.stamp_ns}`);
});
(decoded.get("usvt/track/tracks") ?? []).forEach((t, i) => {
  check(t.tracker === "bytetrack" && t.header.frame === 2 * i, `tracks ${i}: tracker ${t.tracker} frame ${t.header.frame}`);
});
(decoded.get("usvt/health") ?? []).forEach((h, i) => {
  check(h.stage === "publisher" && h.host === "testhost", `health ${i}: stage ${h.stage} host ${h.host}`);
  check(BigInt(h.processed) === BigInt(10 * i), `health ${i}: processed ${h.processed}`);
  check(h.status === `tick ${10 * i}`, `health ${i}: status ${h.status}`);
});
const calib = (decoded.get("usvt/calibration") ?? [])[0];
check(calib !== undefined && calib.camera_id === "cam0", `calibration camera_id ${calib?.camera_id}`);
check(calib !== undefined && BigInt(calib.radar_time_offset_ns) === -25000000n, `calibration offset ${calib?.radar_time_offset_ns}`);
check(calib !== undefined && calib.camera_matrix[0] === 1000 && calib.camera_matrix[2] === 960, "calibration camera_matrix");
check(calib !== undefined && BigInt(calib.revision) === 7n, `calibration revision ${calib?.revision}`);

await handle.close();
if (failures.length > 0) {
  console.error(`${failures.length} check(s) failed:\n  ${failures.slice(0, 20).join("\n  ")}`);
  process.exit(1);
}
const summary = [...counts].map(([t, n]) => `${t}=${n}`).join(" ");
const cut = [...new Set([...readers.values()].flatMap((r) => r.trimmed))].join(", ");
console.log(`interop ok: ${summary}; members not decoded (XCDR2 collections of structs): ${cut || "none"}`);
