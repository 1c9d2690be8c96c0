// Reads usvt-ros2-bridge's --mcap file with @mcap/core (indexed) and checks that it is what ROS 2 tools and
// Foxglove expect: profile ros2, one channel per output with a "ros2msg" schema (the .msg text with its
// dependencies) and "cdr" messages; every message decodes with @foxglove/rosmsg2-serialization against the
// stored schema alone, and its bytes equal those a DDS subscriber received (DIR/<Type>.cdr).
// Usage: node mcap_check.mjs FILE DIR
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { openIndexed } from "./mcap_file.mjs"; // copied from tests/integration/record/js by ros2_interop.sh

const [file, dir] = process.argv.slice(2);
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};
const { reader, close } = await openIndexed(file);
check(reader.header.profile === "ros2", `profile ${reader.header.profile}`);
const expected = {
  "/usvt/detections": "vision_msgs/msg/Detection2DArray",
  "/usvt/tracks": "usvt_msgs/msg/TrackArray",
  "/usvt/clusters": "usvt_msgs/msg/ClusterArray",
};
const channels = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  check(expected[channel.topic] === schema?.name, `channel ${channel.topic}: schema ${schema?.name}`);
  check(schema?.encoding === "ros2msg", `${channel.topic}: schema encoding ${schema?.encoding}`);
  check(channel.messageEncoding === "cdr", `${channel.topic}: message encoding ${channel.messageEncoding}`);
  const definitions = parse(new TextDecoder().decode(schema.data), { ros2: true });
  channels.set(id, { topic: channel.topic, type: schema.name, reader: new MessageReader(definitions), count: 0 });
}
check(channels.size === 3, `${channels.size} channels`);
for await (const message of reader.readMessages()) {
  const c = channels.get(message.channelId);
  c.count += 1;
  const decoded = c.reader.readMessage(message.data);
  check(decoded.header.stamp.sec === 1700000000 && decoded.header.stamp.nanosec === 123456789,
        `${c.topic}: stamp`);
  check(message.publishTime === 1700000000123456789n, `${c.topic}: publish time ${message.publishTime}`);
  const received = readFileSync(join(dir, `${c.type.split("/").pop()}.cdr`));
  check(Buffer.compare(Buffer.from(message.data), received) === 0, `${c.topic}: bytes differ from the DDS sample`);
}
for (const c of channels.values()) check(c.count === 1, `${c.topic}: ${c.count} messages`);
await close();
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  process.exit(1);
}
console.log("mcap: 3 channels (ros2msg + cdr), every message decodes with its stored schema, bytes as on DDS");
