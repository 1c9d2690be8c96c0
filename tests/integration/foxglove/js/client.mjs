// A Foxglove WebSocket client (@foxglove/ws-protocol, the protocol's own client library, over npm's `ws`) against
// usvt-foxglove: checks serverInfo and the advertised channels, subscribes to every channel, starts the test
// publisher (the command after "--") once subscribed, decodes every message (JSON) and compares the values with
// what the publisher sent. A second client subscribes to the camera channel and then stops reading its socket:
// the server must drop frames for it (its bounded queue) without the first client losing anything to it. A third
// client unsubscribes from the camera mid-run and must get no camera message after its next subscription's first.
// The topics themselves come as omgidl + cdr channels, decoded with @foxglove/omgidl-serialization.
// Usage: node client.mjs URL COUNT IMAGE_BYTES -- PUBLISHER ARGS...
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import { spawn } from "node:child_process";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol; // a CommonJS package

const [url, countArg, imageArg, dashes, ...publisher] = process.argv.slice(2);
if (dashes !== "--" || publisher.length === 0) {
  console.error("usage: node client.mjs URL COUNT IMAGE_BYTES -- PUBLISHER ARGS...");
  process.exit(2);
}
const count = Number(countArg);
const imageBytes = Number(imageArg);
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};
const className = ["ship", "boat", "vessel", "unknown"];
const expectedTopics = {
  "/usvt/camera/image": "foxglove.CompressedImage",
  "/usvt/camera/tracks": "foxglove.ImageAnnotations",
  "/usvt/bev/tracks": "foxglove.SceneUpdate",
  "/usvt/radar/points": "foxglove.PointCloud",
  "/usvt/camera/detections": "foxglove.ImageAnnotations",
  "/usvt/camera/radar": "foxglove.ImageAnnotations",
  "/usvt/bev/clusters": "foxglove.SceneUpdate",
  "/tf": "foxglove.FrameTransform",
};
// What the publisher sends (record_publisher.cpp): images every tick, radar scans and track lists every 2nd.
const wanted = {
  "usvt/track/tracks": Math.ceil(count / 2),
  "usvt/radar/scan": Math.ceil(count / 2),
  "/usvt/camera/image": count,
  "/usvt/camera/tracks": Math.ceil(count / 2),
  "/usvt/bev/tracks": Math.ceil(count / 2),
  "/usvt/radar/points": Math.ceil(count / 2),
};
// Best-effort readers (a viewer never holds the pipeline back) may lose a sample under load: at least 90 %.
// A topic's own channel is advertised once the server has found its writer, so its first samples can pass
// before the subscription arrives: at least one for those.
const minimum = (topic) => (topic.startsWith("/") ? Math.floor(0.9 * wanted[topic]) : 1);

function connect() {
  return new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
}

const received = new Map(); // topic -> [decoded JSON]
const channelsById = new Map();
const subscriptions = new Map(); // subscription id -> channel
const cdrReaders = new Map(); // channel id -> MessageReader
let serverInfo;
let publisherExit;
let finished = false;

const deadline = setTimeout(() => finish("timed out waiting for the messages"), 60000);

// Every Foxglove channel complete (a topic channel may have missed its first samples, see minimum()).
function complete() {
  return Object.keys(wanted).every((t) => !t.startsWith("/") || (received.get(t) ?? []).length >= wanted[t]);
}

function finish(why) {
  if (finished) return;
  finished = true;
  clearTimeout(deadline);
  evaluate(why);
}

// Bad clients: one that does not offer the subprotocol is refused; bad messages get error status messages.
const probe = { refused: false, statuses: [] };
{
  const plain = new WebSocket(url);
  plain.on("open", () => plain.close());
  plain.on("error", () => {
    probe.refused = true;
  });
  const bad = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  let sent = false;
  bad.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "advertise" && !sent) {
      sent = true;
      bad.send("not json");
      bad.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 99999 }] }));
      bad.send(JSON.stringify({ op: "fly" }));
    }
    if (m.op === "status") probe.statuses.push(m);
    if (probe.statuses.length === 3) bad.close();
  });
  bad.on("error", (e) => check(false, `bad-message client: ${e.message}`));
}

const client = connect();
client.on("error", (e) => check(false, `client error: ${e.message ?? e}`));
client.on("serverInfo", (info) => {
  serverInfo = info;
});
client.on("advertise", (channels) => {
  for (const ch of channels) {
    channelsById.set(ch.id, ch);
    subscriptions.set(client.subscribe(ch.id), ch);
  }
  // The first advertisement lists the Foxglove channels; the topics' channels follow as the server finds them.
  if (!slowStarted) startSlowClient();
});
client.on("message", ({ subscriptionId, data }) => {
  const ch = subscriptions.get(subscriptionId);
  if (ch === undefined) return check(false, `message for unknown subscription ${subscriptionId}`);
  let value;
  try {
    if (ch.encoding === "cdr") {
      if (!cdrReaders.has(ch.id)) cdrReaders.set(ch.id, new MessageReader(ch.schemaName, parseIDL(ch.schema)));
      value = cdrReaders.get(ch.id).readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } else {
      value = JSON.parse(new TextDecoder().decode(data));
    }
  } catch (e) {
    return check(false, `${ch.topic}: not decoded: ${e.message}`);
  }
  if (!received.has(ch.topic)) received.set(ch.topic, []);
  received.get(ch.topic).push(value);
  if (publisherExit !== undefined && complete()) finish("all messages received");
});

// A viewer that changes its mind: subscribed to the camera, it unsubscribes after a few images and subscribes to
// the camera tracks. The server handles one client's requests in order on its thread and its queue is FIFO, so
// once the first tracks message is in, no camera message may follow.
const quitter = { camera: 0, cameraAfterFence: 0, tracks: 0, fenced: false };
{
  const q = connect();
  let cameraSub;
  let tracksChannel;
  q.on("error", (e) => check(false, `unsubscribing client: ${e.message ?? e}`));
  q.on("advertise", (channels) => {
    for (const ch of channels) {
      if (ch.topic === "/usvt/camera/image" && cameraSub === undefined) cameraSub = q.subscribe(ch.id);
      if (ch.topic === "/usvt/camera/tracks") tracksChannel = ch.id;
    }
  });
  q.on("message", ({ subscriptionId }) => {
    if (subscriptionId === cameraSub) {
      quitter.camera += 1;
      if (quitter.fenced) quitter.cameraAfterFence += 1;
      if (quitter.camera === 5) {
        q.unsubscribe(cameraSub);
        q.subscribe(tracksChannel);
      }
    } else {
      quitter.tracks += 1;
      quitter.fenced = true;
    }
  });
}

// The slow viewer: subscribes to the camera, then reads nothing; once it is subscribed the publisher starts.
let slowStarted = false;
let publisherStarted = false;
function startSlowClient() {
  slowStarted = true;
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const slow = new FoxgloveClient({ ws });
  slow.on("error", () => {});
  slow.on("advertise", (channels) => {
    const camera = channels.find((c) => c.topic === "/usvt/camera/image");
    if (camera === undefined || publisherStarted) return;
    publisherStarted = true;
    slow.subscribe(camera.id);
    // Stop reading once the subscription is on its way: the server's queue for this client fills up.
    setImmediate(() => {
      ws._socket.pause();
      startPublisher();
    });
  });
}

function startPublisher() {
  const child = spawn(publisher[0], publisher.slice(1), { stdio: ["ignore", "inherit", "inherit"] });
  child.on("exit", (code) => {
    publisherExit = code;
    check(code === 0, `publisher exited with ${code}`);
    if (code !== 0 || complete()) finish("publisher done");
    // Otherwise the last messages are still on their way: finish() runs when they are in (or at the deadline).
    else setTimeout(() => finish("publisher done, messages missing after 10 s"), 10000);
  });
}

function evaluate(why) {
  check(serverInfo?.name === "usvt-foxglove", `serverInfo name ${serverInfo?.name}`);
  check(probe.refused, "a client without the foxglove.websocket.v1 subprotocol was not refused");
  check(probe.statuses.length === 3 && probe.statuses.every((m) => m.level === 2),
    `bad client messages: ${probe.statuses.length} error status messages, expected 3`);
  const advertised = new Map([...channelsById.values()].map((c) => [c.topic, c]));
  for (const [topic, schemaName] of Object.entries(expectedTopics)) {
    const ch = advertised.get(topic);
    check(ch !== undefined && ch.schemaName === schemaName && ch.encoding === "json" &&
      ch.schemaEncoding === "jsonschema", `channel ${topic} not advertised as ${schemaName} json`);
    if (ch !== undefined) check(JSON.parse(ch.schema).type === "object", `${topic}: schema is not an object schema`);
  }
  check(quitter.camera >= 5 && quitter.tracks > 0 && quitter.cameraAfterFence === 0,
    `unsubscribe: ${quitter.camera} camera messages, ${quitter.cameraAfterFence} of them after the first of ` +
    `${quitter.tracks} tracks messages of the new subscription (expected >= 5, 0 and > 0)`);
  for (const topic of Object.keys(wanted)) {
    const n = (received.get(topic) ?? []).length;
    check(n >= minimum(topic) && n <= wanted[topic], `${topic}: ${n} messages, expected ${minimum(topic)}..${wanted[topic]}`);
  }
  for (const img of received.get("/usvt/camera/image") ?? []) {
    const bytes = Buffer.from(img.data, "base64");
    const same = bytes.length === imageBytes && bytes.every((b, k) => b === ((k * 31 + 7) & 0xff));
    check(same && img.format === "jpeg", `image: ${bytes.length} bytes, not the publisher's ${imageBytes}`);
  }
  for (const ann of received.get("/usvt/camera/tracks") ?? []) {
    check(ann.points.length === 3 && ann.texts.length === 3, `tracks: ${ann.points.length} boxes, expected 3`);
    ann.texts.forEach((t, j) => {
      const id = Number(/^#(\d+) /.exec(t.text)?.[1]);
      const tick = Math.floor((id - 1) / 100);
      check(id === 100 * tick + j + 1 && t.text.startsWith(`#${id} ${className[j]} `), `track label "${t.text}"`);
      const box = ann.points[j];
      check(box?.type === 2 && box.points[0].x === 10 * j + 0.5 && box.points[2].x === 10 * j + 0.5 + 30 + tick &&
        box.points[2].y === 20.25 + 40, `track ${id}: box ${JSON.stringify(box?.points)}`);
    });
  }
  for (const scene of received.get("/usvt/bev/tracks") ?? []) {
    // record_publisher.cpp: radar_position_valid for j != 1.
    check(scene.entities.length === 2, `bev tracks: ${scene.entities.length} entities, expected 2`);
  }
  for (const list of received.get("usvt/track/tracks") ?? []) {
    check(list.tracker === "bytetrack" && list.tracks.length === 3, `usvt/track/tracks: ${list.tracks.length} tracks`);
    list.tracks.forEach((t, j) => check(t.id === BigInt(100 * list.header.frame + j + 1) && t.class_id === j,
      `usvt/track/tracks frame ${list.header.frame}: track ${j} id ${t.id} class ${t.class_id}`));
  }
  for (const cloud of received.get("/usvt/radar/points") ?? []) {
    check(Buffer.from(cloud.data, "base64").length % cloud.point_stride === 0, "radar cloud: data not whole points");
  }
  if (failures.length > 0) {
    console.error(`${failures.length} check(s) failed (${why}):\n  ${failures.slice(0, 20).join("\n  ")}`);
    process.exit(1);
  }
  const summary = [...received].map(([t, l]) => `${t}=${l.length}`).join(" ");
  console.log(`live ok (${why}): ${summary}; unsubscribed after ${quitter.camera} camera messages, then ` +
    `${quitter.tracks} tracks messages`);
  process.exit(0);
}
