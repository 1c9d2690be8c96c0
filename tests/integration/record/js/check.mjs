// Independent check of a usvt recording of the test publisher: @mcap/core reads the file (indexed, through the
// summary), and @foxglove/omgidl-serialization, the decoder Foxglove uses for omgidl + cdr, decodes every
// message, whole, against the IDL stored in its schema; the values are compared with what the publisher sent.
// Usage: node check.mjs FILE COUNT POINTS IMAGE_BYTES  (COUNT ticks of the test publisher, POINTS per radar
// scan, IMAGE_BYTES per camera image)
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { openIndexed } from "./mcap_file.mjs";

const [file, countArg, pointsArg, imageArg] = process.argv.slice(2);
const count = Number(countArg);
const points = Number(pointsArg);
const imageBytes = Number(imageArg);
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

const { reader, close: closeFile } = await openIndexed(file);
const readers = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  check(schema !== undefined, `channel ${channel.topic} has no schema`);
  if (schema === undefined) continue;
  check(schema.encoding === "omgidl", `schema ${schema.name}: encoding ${schema.encoding}`);
  check(channel.messageEncoding === "cdr", `channel ${channel.topic}: encoding ${channel.messageEncoding}`);
  const idl = new TextDecoder().decode(schema.data);
  readers.set(id, {
    topic: channel.topic,
    schema: schema.name,
    reader: new MessageReader(schema.name, parseIDL(idl)),
    stored: channel.metadata.get("stored_cdr"),
  });
}

// Comparable form of a decoded value: typed arrays as arrays, bigints as strings.
const normal = (v) =>
  JSON.stringify(v, (_k, x) =>
    typeof x === "bigint" ? `${x}n` : ArrayBuffer.isView(x) ? Array.from(x) : x);

const counts = new Map();
const decoded = new Map(); // topic -> [decoded message]
for await (const message of reader.readMessages()) {
  const entry = readers.get(message.channelId);
  if (entry === undefined) continue;
  const n = counts.get(entry.topic) ?? 0;
  counts.set(entry.topic, n + 1);
  check(message.data[1] === 0x01, `${entry.topic} #${n}: encapsulation ${message.data[1]}, expected CDR_LE (XCDR1)`);
  let value;
  try {
    value = entry.reader.readMessage(message.data);
  } catch (e) {
    check(false, `${entry.topic} #${n}: the stock decoder fails: ${e.message}`);
    continue;
  }
  if (!decoded.has(entry.topic)) decoded.set(entry.topic, []);
  decoded.get(entry.topic).push(value);
}
for (const entry of readers.values()) {
  check(entry.stored === "xcdr1", `${entry.topic}: channel metadata stored_cdr ${entry.stored}, expected xcdr1`);
}

// std::mt19937_64 (C++ [rand.predef]: w 64, n 312, m 156, r 31, a 0xb5026f5aa96619e9, u 29,
// d 0x5555555555555555, s 17, b 0x71d67fffeda60000, t 37, c 0xfff7eee000000000, l 43, f 6364136223846793005),
// to recompute the radar points tests/support make_radar_scan() draws.
function mt19937_64(seed) {
  const mask = (1n << 64n) - 1n;
  const n = 312, m = 156, upper = mask ^ ((1n << 31n) - 1n), lower = (1n << 31n) - 1n;
  const state = new Array(n);
  state[0] = BigInt(seed) & mask;
  for (let i = 1; i < n; ++i) {
    state[i] = (6364136223846793005n * (state[i - 1] ^ (state[i - 1] >> 62n)) + BigInt(i)) & mask;
  }
  let index = n;
  return () => {
    if (index >= n) {
      for (let i = 0; i < n; ++i) {
        const x = (state[i] & upper) | (state[(i + 1) % n] & lower);
        state[i] = state[(i + m) % n] ^ (x >> 1n) ^ ((x & 1n) === 1n ? 0xb5026f5aa96619e9n : 0n);
      }
      index = 0;
    }
    let y = state[index++];
    y ^= (y >> 29n) & 0x5555555555555555n;
    y ^= (y << 17n) & 0x71d67fffeda60000n;
    y ^= (y << 37n) & 0xfff7eee000000000n;
    y ^= y >> 43n;
    return y & mask;
  };
}
{
  // The standard's check value: the 10000th draw of a default-seeded (5489) std::mt19937_64.
  const rng = mt19937_64(5489);
  for (let i = 1; i < 10000; ++i) rng();
  check(rng() === 9981545732273789042n, "mt19937_64 reproduction fails the standard's check value");
}
function expectedPoints(seed, count) {
  const rng = mt19937_64(seed);
  const f = Math.fround;
  // lo + (hi - lo) * float(double(rng() >> 11) * 2^-53), in float arithmetic as the C++ code does it.
  const next = (lo, hi) => f(f(lo) + f(f(f(hi) - f(lo)) * f(Number(rng() >> 11n) * 2 ** -53)));
  const points = [];
  for (let i = 0; i < count; ++i) {
    const p = {};
    for (const [name, lo, hi] of [["range_m", 0, 200], ["doppler_mps", -10, 10], ["azimuth_deg", -55, 55],
      ["elevation_deg", -22, 22], ["power_db", 0, 30], ["x_m", 0, 200], ["y_m", -100, 100], ["z_m", -5, 10],
      ["comp_height_m", -5, 10], ["comp_velocity_mps", -10, 10], ["u_px", 0, 1920], ["v_px", 0, 1080]]) {
      p[name] = next(lo, hi);
    }
    p.label = Number(rng() % 4n) - 1;
    p.instance = Number(rng() % 50n) - 1;
    p.flags = Number(rng() & 0x7fn);
    points.push(p);
  }
  return points;
}
// Floats within a few float32 ulps (a compiler may contract the generator's multiply-add on other targets).
const close = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(1, Math.abs(b));

const expected = {
  "usvt/radar/scan": imageBytes > 0 ? Math.ceil(count / 2) : count,
  "usvt/camera/image": imageBytes > 0 ? count : undefined,
  "usvt/health": Math.ceil(count / 10),
  "usvt/track/tracks": Math.ceil(count / 2),
  "usvt/calibration": 1,
};
for (const [topic, n] of Object.entries(expected)) {
  if (n === undefined) continue;
  check(counts.get(topic) === n, `${topic}: ${counts.get(topic) ?? 0} messages, expected ${n}`);
}
(decoded.get("usvt/radar/scan") ?? []).forEach((scan, i) => {
  check(BigInt(scan.header.seq) === BigInt(i + 1), `radar ${i}: header.seq ${scan.header.seq}`);
  check(scan.header.sequence_name === `seq-${i + 1}`, `radar ${i}: sequence_name ${scan.header.sequence_name}`);
  check(scan.header.frame === ((i + 1) % 1000) + 1, `radar ${i}: header.frame ${scan.header.frame}`);
  check(BigInt(scan.header.stamp_ns) === 1700000000000000000n + BigInt(i + 1), `radar ${i}: stamp ${scan.header.stamp_ns}`);
  // every field of every point equals what the publisher's seeded generator drew.
  check(scan.points.length === points, `radar ${i}: ${scan.points.length} points, expected ${points}`);
  expectedPoints(i + 1, Math.min(points, scan.points.length)).forEach((want, k) => {
    for (const [name, value] of Object.entries(want)) {
      const got = scan.points[k][name];
      const same = ["label", "instance", "flags"].includes(name) ? got === value : close(got, value);
      check(same, `radar ${i} point ${k}: ${name} ${got}, expected ${value}`);
    }
  });
});
(decoded.get("usvt/track/tracks") ?? []).forEach((t, n) => {
  const tick = 2 * n;
  check(t.tracker === "bytetrack" && t.header.frame === tick, `tracks ${n}: tracker ${t.tracker} frame ${t.header.frame}`);
  // record_publisher.cpp make_track(tick, j) for j = 0, 1, 2.
  check(t.tracks.length === 3, `tracks ${n}: ${t.tracks.length} tracks, expected 3`);
  t.tracks.forEach((track, j) => {
    const want = {
      id: BigInt(100 * tick + j + 1), class_id: j,
      box: { left_px: 10 * j + 0.5, top_px: 20.25, width_px: 30 + tick, height_px: 40 },
      score: 0.5 + 0.125 * j, velocity_u_pxps: -1.5 * j, velocity_v_pxps: 0.25 * tick,
      radar_velocity_x_mps: 2 + j, radar_velocity_y_mps: -0.75, state: j % 4, radar_supported: j % 2 === 0,
      age_frames: tick, hits: j + 1, radar_position_valid: j !== 1, range_m: 40.5 + j, bearing_deg: -2.25 * j,
      radar_x_m: 40 + j, radar_y_m: 0.5 * tick,
      world: {
        valid: j !== 2, east_m: 100.5 + j, north_m: -20.25, velocity_east_mps: 1.5, velocity_north_mps: -0.5 * j,
        speed_mps: 2 + j, course_deg: 45 * j, position_std_m: 2.5, speed_std_mps: 0.25, course_std_deg: 10,
        geodetic_valid: j === 0, latitude_deg: 31.25, longitude_deg: 121.5 + 0.125 * j,
      },
    };
    check(normal(track) === normal(want), `tracks ${n} track ${j}: ${normal(track)}, expected ${normal(want)}`);
  });
});
(decoded.get("usvt/health") ?? []).forEach((h, i) => {
  check(h.stage === "publisher" && h.host === "testhost", `health ${i}: stage ${h.stage} host ${h.host}`);
  check(BigInt(h.processed) === BigInt(10 * i), `health ${i}: processed ${h.processed}`);
  check(h.status === `tick ${10 * i}`, `health ${i}: status ${h.status}`);
  // scans published before this tick's health sample: 10 i + 1 (5 i + 1 with images: every 2nd tick).
  const scans = imageBytes > 0 ? 5 * i + 1 : 10 * i + 1;
  const counters = normal(h.counters);
  const wantCounters = normal([{ name: "ticks", value: BigInt(10 * i) }, { name: "scans", value: BigInt(scans) }]);
  check(counters === wantCounters, `health ${i}: counters ${counters}, expected ${wantCounters}`);
  const topics = normal(h.topics);
  const wantTopics = normal([{ topic: "usvt/radar/scan", received: BigInt(10 * i), lost: 1n, late: 2n }]);
  check(topics === wantTopics, `health ${i}: topics ${topics}, expected ${wantTopics}`);
});
(decoded.get("usvt/camera/image") ?? []).forEach((im, i) => {
  check(im.camera_id === "cam0" && im.width_px === 1920, `image ${i}: camera ${im.camera_id} width ${im.width_px}`);
  const same = im.data.length === imageBytes && im.data.every((b, k) => b === ((k * 31 + 7) & 0xff));
  check(same, `image ${i}: ${im.data.length} bytes, expected ${imageBytes} of the publisher's pattern`);
});
const calib = (decoded.get("usvt/calibration") ?? [])[0];
check(calib !== undefined && calib.camera_id === "cam0", `calibration camera_id ${calib?.camera_id}`);
check(calib !== undefined && BigInt(calib.radar_time_offset_ns) === -25000000n, `calibration offset ${calib?.radar_time_offset_ns}`);
check(calib !== undefined && calib.camera_matrix[0] === 1000 && calib.camera_matrix[2] === 960, "calibration camera_matrix");
check(calib !== undefined && BigInt(calib.revision) === 7n, `calibration revision ${calib?.revision}`);

await closeFile();
if (failures.length > 0) {
  console.error(`${failures.length} check(s) failed:\n  ${failures.slice(0, 20).join("\n  ")}`);
  process.exit(1);
}
const summary = [...counts].map(([t, n]) => `${t}=${n}`).join(" ");
console.log(`interop ok: ${summary}; every message decoded whole by @foxglove/omgidl-serialization`);
