// The control for check.mjs: the same run recorded with `usvt-record --cdr wire` (XCDR2 as Cyclone sends it)
// is what @foxglove/omgidl-serialization 1.0.3 cannot read whole: every sample of a type holding a sequence
// of structs fails (the reader takes the sequence's DHEADER for its length), the others decode.
// Usage: node check_wire.mjs FILE
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { openIndexed } from "./mcap_file.mjs";

const [file] = process.argv.slice(2);
const { reader, close } = await openIndexed(file);
const readers = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  readers.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))) });
}
const result = new Map(); // topic -> { ok, failed, wire }
for await (const message of reader.readMessages()) {
  const entry = readers.get(message.channelId);
  const r = result.get(entry.topic) ?? { ok: 0, failed: 0, wire: 0 };
  if (message.data[1] === 0x09) ++r.wire;
  try {
    entry.reader.readMessage(message.data);
    ++r.ok;
  } catch {
    ++r.failed;
  }
  result.set(entry.topic, r);
}
await close();
const failures = [];
const sequenceOfStructs = ["usvt/radar/scan", "usvt/health", "usvt/track/tracks"];
for (const [topic, r] of result) {
  const n = r.ok + r.failed;
  if (r.wire !== n) failures.push(`${topic}: ${n - r.wire} of ${n} samples not D_CDR2_LE`);
  const fails = sequenceOfStructs.includes(topic);
  if (fails && r.ok !== 0) failures.push(`${topic}: ${r.ok} of ${n} XCDR2 samples decoded; 1.0.3 was expected to fail`);
  if (!fails && r.failed !== 0) failures.push(`${topic}: ${r.failed} of ${n} samples failed`);
}
for (const topic of sequenceOfStructs) if (!result.has(topic)) failures.push(`${topic}: not recorded`);
if (failures.length > 0) {
  console.error(`wire control failed:\n  ${failures.join("\n  ")}`);
  process.exit(1);
}
console.log(`wire control ok: ${[...result].map(([t, r]) => `${t} ${r.ok}/${r.ok + r.failed}`).join(", ")} decoded as XCDR2`);
