#include "usvt/ingest/datagram.hpp"

#include <algorithm>
#include <cstring>

namespace usvt::ingest {
namespace {

class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void i16(std::int16_t v) { put(static_cast<std::uint16_t>(v), 2); }
  void i32(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void i64(std::int64_t v) { put(static_cast<std::uint64_t>(v), 8); }
  void f32(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    put(bits, 4);
  }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    put(bits, 8);
  }

 private:
  void put(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i)
      out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* data) : p_(data) {}
  std::uint8_t u8() { return *p_++; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::int16_t i16() { return static_cast<std::int16_t>(get(2)); }
  std::int32_t i32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(get(4))); }
  std::int64_t i64() { return static_cast<std::int64_t>(get(8)); }
  float f32() {
    const auto bits = static_cast<std::uint32_t>(get(4));
    float v = 0.0F;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  double f64() {
    const std::uint64_t bits = get(8);
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }

 private:
  std::uint64_t get(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
      v |= static_cast<std::uint64_t>(p_[i]) << (8 * i);
    p_ += bytes;
    return v;
  }
  const std::uint8_t* p_;
};

void write_header(Writer& w, DatagramType type, std::size_t payload_bytes, std::uint32_t counter) {
  for (const std::uint8_t c : kDatagramMagic)
    w.u8(c);
  w.u8(kDatagramVersion);
  w.u8(static_cast<std::uint8_t>(type));
  w.u16(static_cast<std::uint16_t>(payload_bytes));
  w.u32(counter);
}

void write_point(Writer& w, const RadarPoint& p) {
  for (const float v : {p.range_m, p.doppler_mps, p.azimuth_deg, p.elevation_deg, p.power_db, p.x_m, p.y_m,
                        p.z_m, p.comp_height_m, p.comp_velocity_mps, p.u_px, p.v_px}) {
    w.f32(v);
  }
  w.i32(p.instance);
  w.i16(p.label);
  w.u16(p.flags);
}

RadarPoint read_point(Reader& r) {
  RadarPoint p;
  p.range_m = r.f32();
  p.doppler_mps = r.f32();
  p.azimuth_deg = r.f32();
  p.elevation_deg = r.f32();
  p.power_db = r.f32();
  p.x_m = r.f32();
  p.y_m = r.f32();
  p.z_m = r.f32();
  p.comp_height_m = r.f32();
  p.comp_velocity_mps = r.f32();
  p.u_px = r.f32();
  p.v_px = r.f32();
  p.instance = r.i32();
  p.label = r.i16();
  p.flags = r.u16();
  return p;
}

DatagramParse fail(DatagramError error) {
  DatagramParse result;
  result.error = error;
  return result;
}

}  // namespace

const char* to_string(DatagramError error) {
  switch (error) {
    case DatagramError::kTooShort:
      return "shorter than the header";
    case DatagramError::kBadMagic:
      return "bad magic";
    case DatagramError::kBadVersion:
      return "unsupported version";
    case DatagramError::kUnknownType:
      return "unknown type";
    case DatagramError::kBadLength:
      return "length mismatch";
    case DatagramError::kBadPart:
      return "bad part numbering";
  }
  return "?";
}

DatagramParse parse_datagram(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kDatagramHeaderBytes) return fail(DatagramError::kTooShort);
  if (!std::equal(kDatagramMagic.begin(), kDatagramMagic.end(), data)) return fail(DatagramError::kBadMagic);
  Reader r(data + kDatagramMagic.size());
  if (r.u8() != kDatagramVersion) return fail(DatagramError::kBadVersion);
  const std::uint8_t type = r.u8();
  const std::size_t payload_bytes = r.u16();
  Datagram datagram;
  datagram.counter = r.u32();
  if (payload_bytes != size - kDatagramHeaderBytes) return fail(DatagramError::kBadLength);
  if (type == static_cast<std::uint8_t>(DatagramType::kImuSample)) {
    if (payload_bytes != kImuPayloadBytes) return fail(DatagramError::kBadLength);
    ImuDatagram imu;
    ImuSample& s = imu.sample;
    s.stamp_ns = r.i64();
    s.pitch_deg = r.f64();
    s.roll_deg = r.f64();
    s.yaw_deg = r.f64();
    for (double& v : s.angular_velocity_radps)
      v = r.f64();
    for (double& v : s.linear_velocity_mps)
      v = r.f64();
    for (double& v : s.magnetic_field_ut)
      v = r.f64();
    datagram.body = imu;
  } else if (type == static_cast<std::uint8_t>(DatagramType::kRadarPart)) {
    if (payload_bytes < kRadarPartHeaderBytes) return fail(DatagramError::kBadLength);
    RadarPart part;
    part.stamp_ns = r.i64();
    part.scan_id = r.u32();
    part.frame = r.u32();
    part.part_index = r.u16();
    part.part_count = r.u16();
    const std::size_t point_count = r.u16();
    static_cast<void>(r.u16());  // reserved
    part.total_points = r.u32();
    if (payload_bytes != kRadarPartHeaderBytes + point_count * kRadarPointBytes) {
      return fail(DatagramError::kBadLength);
    }
    if (part.part_count == 0 || part.part_index >= part.part_count || point_count > part.total_points) {
      return fail(DatagramError::kBadPart);
    }
    part.points.reserve(point_count);
    for (std::size_t i = 0; i < point_count; ++i)
      part.points.push_back(read_point(r));
    datagram.body = std::move(part);
  } else {
    return fail(DatagramError::kUnknownType);
  }
  DatagramParse result;
  result.datagram = std::move(datagram);
  return result;
}

std::vector<std::uint8_t> serialize_imu(const ImuSample& s, std::uint32_t counter) {
  std::vector<std::uint8_t> out;
  out.reserve(kDatagramHeaderBytes + kImuPayloadBytes);
  Writer w(out);
  write_header(w, DatagramType::kImuSample, kImuPayloadBytes, counter);
  w.i64(s.stamp_ns);
  w.f64(s.pitch_deg);
  w.f64(s.roll_deg);
  w.f64(s.yaw_deg);
  for (const double v : s.angular_velocity_radps)
    w.f64(v);
  for (const double v : s.linear_velocity_mps)
    w.f64(v);
  for (const double v : s.magnetic_field_ut)
    w.f64(v);
  return out;
}

std::vector<std::vector<std::uint8_t>> serialize_radar(const RadarScan& scan, std::uint32_t scan_id,
                                                       std::uint32_t& counter,
                                                       std::size_t max_datagram_bytes) {
  const std::size_t room = max_datagram_bytes > kDatagramHeaderBytes + kRadarPartHeaderBytes
                               ? max_datagram_bytes - kDatagramHeaderBytes - kRadarPartHeaderBytes
                               : 0;
  const std::size_t per_part =
      std::max<std::size_t>(1, std::min<std::size_t>(room / kRadarPointBytes, 0xFFFF));
  const std::size_t total = scan.points.size();
  const std::size_t part_count = std::max<std::size_t>(1, (total + per_part - 1) / per_part);
  std::vector<std::vector<std::uint8_t>> datagrams;
  datagrams.reserve(part_count);
  for (std::size_t part = 0; part < part_count; ++part) {
    const std::size_t begin = part * per_part;
    const std::size_t end = std::min(total, begin + per_part);
    const std::size_t count = end - begin;
    std::vector<std::uint8_t> out;
    out.reserve(kDatagramHeaderBytes + kRadarPartHeaderBytes + count * kRadarPointBytes);
    Writer w(out);
    write_header(w, DatagramType::kRadarPart, kRadarPartHeaderBytes + count * kRadarPointBytes, counter++);
    w.i64(scan.stamp_ns);
    w.u32(scan_id);
    w.u32(scan.frame);
    w.u16(static_cast<std::uint16_t>(part));
    w.u16(static_cast<std::uint16_t>(part_count));
    w.u16(static_cast<std::uint16_t>(count));
    w.u16(0);
    w.u32(static_cast<std::uint32_t>(total));
    for (std::size_t i = begin; i < end; ++i)
      write_point(w, scan.points[i]);
    datagrams.push_back(std::move(out));
  }
  return datagrams;
}

std::optional<RadarScan> RadarReassembler::add(RadarPart part) {
  ++counters_.parts;
  auto it = std::find_if(pending_.begin(), pending_.end(),
                         [&](const Pending& p) { return p.first.scan_id == part.scan_id; });
  if (it == pending_.end()) {
    if (pending_.size() >= max_pending_ && !pending_.empty()) {
      pending_.pop_front();
      ++counters_.incomplete_scans;
    }
    Pending fresh;
    fresh.parts.resize(part.part_count);
    fresh.first = part;
    fresh.first.points.clear();
    pending_.push_back(std::move(fresh));
    it = std::prev(pending_.end());
  } else if (it->first.part_count != part.part_count || it->first.stamp_ns != part.stamp_ns ||
             it->first.frame != part.frame || it->first.total_points != part.total_points) {
    ++counters_.inconsistent_parts;
    return std::nullopt;
  }
  auto& slot = it->parts[part.part_index];
  if (slot) {
    ++counters_.duplicate_parts;
    return std::nullopt;
  }
  slot = std::move(part.points);
  ++it->received;
  if (it->received < it->parts.size()) return std::nullopt;

  // Checked against the points actually received, before any allocation: total_points is the sender's
  // claim and may be anything up to 2^32 - 1.
  std::size_t received_points = 0;
  for (const auto& points : it->parts)
    received_points += points->size();
  if (received_points != it->first.total_points) {
    pending_.erase(it);
    ++counters_.inconsistent_parts;
    return std::nullopt;
  }
  RadarScan scan;
  scan.stamp_ns = it->first.stamp_ns;
  scan.frame = it->first.frame;
  scan.points.reserve(received_points);
  for (auto& points : it->parts)
    scan.points.insert(scan.points.end(), points->begin(), points->end());
  pending_.erase(it);
  ++counters_.scans;
  return scan;
}

}  // namespace usvt::ingest
