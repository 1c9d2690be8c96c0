#include "usvt/foxglove/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "usvt/foxglove/json.hpp"

namespace usvt::foxglove {

namespace {

enum ChannelIndex : std::size_t {
  kImage,
  kRawImage,
  kDetections,
  kTrackBoxes,
  kRadarOnImage,
  kRadarPoints,
  kClusterScene,
  kTrackScene,
  kTransform,
};

// Bits of usvt::msg::RadarPoint.flags (idl/radar.idl).
constexpr std::uint32_t kPointHasUv = 4;
constexpr std::uint32_t kPointBehindCamera = 8;
constexpr std::uint32_t kPointOutsideImage = 16;
// Bit of usvt::msg::RadarCluster.flags (idl/cluster.idl).
constexpr std::uint32_t kClusterVelocityValid = 1;
constexpr double kMaxRangeColourM = 200.0;  // radar points are coloured by range up to the radar's reach
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct Rgba {
  double r, g, b, a;
};

// Fields of a decoded sample by dotted path; the first missing one is kept as the error.
class Fields {
 public:
  explicit Fields(const bus::Value& v) : v_(v) {}

  double num(const char* path) {
    const bus::Value* f = at(path);
    const auto d = f ? f->as_double() : std::nullopt;
    if (f && !d) miss(path);
    return d.value_or(0.0);
  }
  std::int64_t integer(const char* path) {
    const bus::Value* f = at(path);
    if (!f) return 0;
    if (f->kind == bus::Value::Kind::kInt) return f->int_value;
    if (f->kind == bus::Value::Kind::kUInt) return static_cast<std::int64_t>(f->uint_value);
    miss(path);
    return 0;
  }
  bool flag(const char* path) { return num(path) != 0.0; }
  const std::string& str(const char* path) {
    static const std::string kEmpty;
    const bus::Value* f = at(path);
    return f ? f->text : kEmpty;
  }
  const std::vector<bus::Value>& list(const char* path) {
    static const std::vector<bus::Value> kNone;
    const bus::Value* f = at(path);
    if (f && f->kind != bus::Value::Kind::kArray) miss(path);
    return f ? f->items : kNone;
  }
  [[nodiscard]] Status status() const {
    if (missing_.empty()) return Status::ok();
    return error(StatusCode::kParseError, "foxglove: sample has no usable field '" + missing_ + "'");
  }

 private:
  const bus::Value* at(const char* path) {
    const bus::Value* f = v_.find(path);
    if (f == nullptr || f->kind == bus::Value::Kind::kNull) {
      miss(path);
      return nullptr;
    }
    return f;
  }
  void miss(const char* path) {
    if (missing_.empty()) missing_ = path;
  }
  const bus::Value& v_;
  std::string missing_;
};

const char* class_name(std::int64_t id) {
  switch (id) {
    case 0:
      return "ship";
    case 1:
      return "boat";
    case 2:
      return "vessel";
    default:
      return "unknown";
  }
}

Rgba class_colour(std::int64_t id, double alpha) {
  switch (id) {
    case 0:
      return {1.0, 0.55, 0.0, alpha};
    case 1:
      return {0.0, 0.8, 1.0, alpha};
    case 2:
      return {0.9, 0.2, 0.9, alpha};
    default:
      return {0.7, 0.7, 0.7, alpha};
  }
}

void write_colour(JsonWriter& w, const char* key, const Rgba& c) {
  w.key(key).begin_object();
  w.key("r").value(c.r).key("g").value(c.g).key("b").value(c.b).key("a").value(c.a);
  w.end_object();
}

void write_point2(JsonWriter& w, double x, double y) {
  w.begin_object().key("x").value(x).key("y").value(y).end_object();
}

void write_pose(JsonWriter& w, double x, double y, double z, double yaw_rad) {
  w.key("pose").begin_object();
  w.key("position").begin_object().key("x").value(x).key("y").value(y).key("z").value(z).end_object();
  w.key("orientation").begin_object();
  w.key("x")
      .value(0.0)
      .key("y")
      .value(0.0)
      .key("z")
      .value(std::sin(yaw_rad / 2))
      .key("w")
      .value(std::cos(yaw_rad / 2));
  w.end_object();
  w.end_object();
}

// A box as a closed polygon of its four corners.
void write_box(JsonWriter& w, std::int64_t stamp, Fields& box, const Rgba& colour, double thickness) {
  const double l = box.num("left_px"), t = box.num("top_px");
  const double r = l + box.num("width_px"), b = t + box.num("height_px");
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("type").value(2);  // LINE_LOOP
  w.key("points").begin_array();
  write_point2(w, l, t);
  write_point2(w, r, t);
  write_point2(w, r, b);
  write_point2(w, l, b);
  w.end_array();
  write_colour(w, "outline_color", colour);
  w.key("outline_colors").begin_array().end_array();
  write_colour(w, "fill_color", {0, 0, 0, 0});
  w.key("thickness").value(thickness);
  w.end_object();
}

void write_label(JsonWriter& w, std::int64_t stamp, double x, double y, const std::string& text, double size,
                 const Rgba& colour) {
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("position");
  write_point2(w, x, std::max(size, y));
  w.key("text").value(text);
  w.key("font_size").value(size);
  write_colour(w, "text_color", {0, 0, 0, 1});
  write_colour(w, "background_color", colour);
  w.end_object();
}

std::string score_text(double score) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%.2f", score);
  return buf;
}

Message finish(std::size_t channel, JsonWriter& w) {
  return Message{channel, w.take()};
}

// ---- camera image
// --------------------------------------------------------------------------------------------

Expected<Message> image(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const std::string& encoding = f.str("encoding");
  const std::string& data = f.str("data");
  USVT_RETURN_IF_ERROR(f.status());
  const bool jpeg = encoding == "ENCODING_JPEG" || encoding == "0";
  JsonWriter w;
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("frame_id").value("camera");
  if (!jpeg) {
    const auto width = static_cast<std::int64_t>(f.num("width_px"));
    w.key("width").value(width).key("height").value(static_cast<std::int64_t>(f.num("height_px")));
    w.key("encoding").value("bgr8").key("step").value(3 * width);
  }
  w.key("data").base64(data.data(), data.size());
  if (jpeg) w.key("format").value("jpeg");
  w.end_object();
  return finish(jpeg ? kImage : kRawImage, w);
}

// ---- image annotations
// ---------------------------------------------------------------------------------------

void begin_annotations(JsonWriter& w) {
  w.begin_object();
  w.key("circles").begin_array().end_array();
}

// The box of a detection or track, or kParseError.
Expected<const bus::Value*> box_of(const bus::Value& v) {
  const bus::Value* b = v.find("box");
  if (b == nullptr || b->kind != bus::Value::Kind::kObject)
    return error(StatusCode::kParseError, "foxglove: sample has no usable field 'box'");
  return b;
}

Expected<Message> detections(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& list = f.list("detections");
  USVT_RETURN_IF_ERROR(f.status());
  JsonWriter w;
  begin_annotations(w);
  w.key("points").begin_array();
  for (const bus::Value& d : list) {
    const auto b = box_of(d);
    if (!b) return b.status();
    Fields box(**b);
    Fields det(d);
    write_box(w, stamp, box, class_colour(det.integer("class_id"), 0.6), 1.5);
    USVT_RETURN_IF_ERROR(box.status());
    USVT_RETURN_IF_ERROR(det.status());
  }
  w.end_array();
  w.key("texts").begin_array();
  for (const bus::Value& d : list) {
    Fields box(**box_of(d));
    Fields det(d);
    const std::int64_t cls = det.integer("class_id");
    const std::string text = std::string(class_name(cls)) + " " + score_text(det.num("score"));
    write_label(w, stamp, box.num("left_px"), box.num("top_px") + box.num("height_px") + 14.0, text, 12.0,
                class_colour(cls, 0.6));
  }
  w.end_array();
  w.end_object();
  return finish(kDetections, w);
}

std::string track_text(Fields& t) {
  return "#" + std::to_string(t.integer("id")) + " " + class_name(t.integer("class_id")) + " " +
         score_text(t.num("score")) + (t.flag("radar_supported") ? " R" : "");
}

Expected<Message> track_boxes(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& list = f.list("tracks");
  USVT_RETURN_IF_ERROR(f.status());
  JsonWriter w;
  begin_annotations(w);
  w.key("points").begin_array();
  for (const bus::Value& t : list) {
    const auto b = box_of(t);
    if (!b) return b.status();
    Fields box(**b);
    Fields track(t);
    write_box(w, stamp, box, class_colour(track.integer("class_id"), 1.0), 3.0);
    USVT_RETURN_IF_ERROR(box.status());
    USVT_RETURN_IF_ERROR(track.status());
  }
  w.end_array();
  w.key("texts").begin_array();
  for (const bus::Value& t : list) {
    Fields box(**box_of(t));  // checked in the first pass
    Fields track(t);
    write_label(w, stamp, box.num("left_px"), box.num("top_px") - 3.0, track_text(track), 16.0,
                class_colour(track.integer("class_id"), 1.0));
  }
  w.end_array();
  w.end_object();
  return finish(kTrackBoxes, w);
}

Rgba range_colour(double range_m) {
  const double t = std::clamp(range_m / kMaxRangeColourM, 0.0, 1.0);
  return {1.0 - t, 0.9 * (1.0 - std::abs(2 * t - 1)), t, 1.0};
}

Expected<Message> radar_on_image(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& points = f.list("points");
  USVT_RETURN_IF_ERROR(f.status());
  JsonWriter w;
  begin_annotations(w);
  w.key("points").begin_array();
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("type").value(1);  // POINTS
  std::vector<double> ranges;
  w.key("points").begin_array();
  for (const bus::Value& p : points) {
    Fields pt(p);
    const auto flags = static_cast<std::uint32_t>(pt.num("flags"));
    if ((flags & kPointHasUv) == 0 || (flags & (kPointBehindCamera | kPointOutsideImage)) != 0) continue;
    write_point2(w, pt.num("u_px"), pt.num("v_px"));
    ranges.push_back(pt.num("range_m"));
    USVT_RETURN_IF_ERROR(pt.status());
  }
  w.end_array();
  write_colour(w, "outline_color", {1, 1, 0, 1});
  w.key("outline_colors").begin_array();
  for (const double r : ranges) {
    w.begin_object();
    const Rgba c = range_colour(r);
    w.key("r").value(c.r).key("g").value(c.g).key("b").value(c.b).key("a").value(c.a);
    w.end_object();
  }
  w.end_array();
  write_colour(w, "fill_color", {1, 1, 0, 1});
  w.key("thickness").value(3.0);  // a dot per point [px]: larger ones hide the boats they fall on
  w.end_object();
  w.end_array();
  w.key("texts").begin_array().end_array();
  w.end_object();
  return finish(kRadarOnImage, w);
}

// ---- radar point cloud
// ---------------------------------------------------------------------------------------

void append_float_le(std::string& out, double v) {
  const auto f = static_cast<float>(v);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, 4);
  for (int i = 0; i < 4; ++i)
    out += static_cast<char>((bits >> (8 * i)) & 0xffu);
}

constexpr const char* kCloudFields[] = {"x_m", "y_m", "z_m", "power_db", "doppler_mps", "comp_velocity_mps"};
constexpr const char* kCloudNames[] = {"x", "y", "z", "power_db", "doppler_mps", "comp_velocity_mps"};
constexpr std::size_t kCloudFieldCount = sizeof(kCloudFields) / sizeof(kCloudFields[0]);

Expected<Message> radar_points(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& points = f.list("points");
  USVT_RETURN_IF_ERROR(f.status());
  std::string data;
  data.reserve(points.size() * 4 * kCloudFieldCount);
  for (const bus::Value& p : points) {
    Fields pt(p);
    for (const char* name : kCloudFields)
      append_float_le(data, pt.num(name));
    USVT_RETURN_IF_ERROR(pt.status());
  }
  JsonWriter w;
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("frame_id").value("radar");
  write_pose(w, 0, 0, 0, 0);
  w.key("point_stride").value(static_cast<std::int64_t>(4 * kCloudFieldCount));
  w.key("fields").begin_array();
  for (std::size_t i = 0; i < kCloudFieldCount; ++i) {
    w.begin_object().key("name").value(kCloudNames[i]).key("offset").value(static_cast<std::int64_t>(4 * i));
    w.key("type").value(7).end_object();  // FLOAT32
  }
  w.end_array();
  w.key("data").base64(data.data(), data.size());
  w.end_object();
  return finish(kRadarPoints, w);
}

// ---- bird's-eye scenes
// ---------------------------------------------------------------------------------------

// A scene update that replaces everything shown before (deletion of all, then the new entities).
void begin_scene(JsonWriter& w, std::int64_t stamp) {
  w.begin_object();
  w.key("deletions").begin_array().begin_object();
  write_time(w, "timestamp", stamp);
  w.key("type").value(1).key("id").value("");
  w.end_object().end_array();
  w.key("entities").begin_array();
}

void begin_entity(JsonWriter& w, std::int64_t stamp, const std::string& id) {
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("frame_id").value("radar").key("id").value(id);
  write_time(w, "lifetime", 0);
  w.key("frame_locked").value(false);
  w.key("metadata").begin_array().end_array();
}

void write_cube(JsonWriter& w, double x, double y, double z, double yaw_rad, double length, double width,
                const Rgba& c) {
  w.key("cubes").begin_array().begin_object();
  write_pose(w, x, y, z, yaw_rad);
  w.key("size").begin_object().key("x").value(length).key("y").value(width).key("z").value(2.0).end_object();
  write_colour(w, "color", c);
  w.end_object().end_array();
}

void write_arrow(JsonWriter& w, double x, double y, double vx, double vy, const Rgba& c) {
  const double speed = std::hypot(vx, vy);
  w.key("arrows").begin_array();
  if (speed > 0.05) {
    w.begin_object();
    write_pose(w, x, y, 1.5, std::atan2(vy, vx));
    w.key("shaft_length").value(std::max(0.5, speed)).key("shaft_diameter").value(0.3);
    w.key("head_length").value(0.8).key("head_diameter").value(0.8);
    write_colour(w, "color", c);
    w.end_object();
  }
  w.end_array();
}

// Labels sit before and behind their box (radar frame: x is ahead, up in a bird's-eye view), not on it: a
// label on the box hides a small track cube, and a track and its cluster share a centre, so their labels go
// to opposite ends (a label is far wider than tall, so side by side they would run into each other).
constexpr double kClusterLabelAhead_m = -4.0;
constexpr double kTrackLabelAhead_m = 4.0;

void write_text(JsonWriter& w, double x, double y, const std::string& text) {
  w.key("texts").begin_array().begin_object();
  write_pose(w, x, y, 3.0, 0.0);
  w.key("billboard").value(true).key("font_size").value(12.0).key("scale_invariant").value(true);
  write_colour(w, "color", {1, 1, 1, 1});
  w.key("text").value(text);
  w.end_object().end_array();
}

Expected<Message> cluster_scene(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& clusters = f.list("clusters");
  USVT_RETURN_IF_ERROR(f.status());
  JsonWriter w;
  begin_scene(w, stamp);
  for (const bus::Value& v : clusters) {
    Fields c(v);
    const double x = c.num("centroid_x_m"), y = c.num("centroid_y_m"), z = c.num("centroid_z_m");
    const std::int64_t hint = c.integer("class_hint");
    begin_entity(w, stamp, "cluster/" + std::to_string(c.integer("id")));
    write_cube(w, x, y, z, c.num("extent_yaw_deg") * kDegToRad, std::max(0.5, c.num("extent_length_m")),
               std::max(0.5, c.num("extent_width_m")), class_colour(hint, 0.5));
    const bool moving = (static_cast<std::uint32_t>(c.num("flags")) & kClusterVelocityValid) != 0;
    write_arrow(w, x, y, moving ? c.num("velocity_x_mps") : 0.0, moving ? c.num("velocity_y_mps") : 0.0,
                class_colour(hint, 1.0));
    write_text(
        w, x + kClusterLabelAhead_m, y,
        "c" + std::to_string(c.integer("id")) + " " + std::to_string(c.integer("point_count")) + " pts");
    w.end_object();
    USVT_RETURN_IF_ERROR(c.status());
  }
  w.end_array();
  w.end_object();
  return finish(kClusterScene, w);
}

Expected<Message> track_scene(Fields& f) {
  const std::int64_t stamp = f.integer("header.stamp_ns");
  const auto& tracks = f.list("tracks");
  USVT_RETURN_IF_ERROR(f.status());
  JsonWriter w;
  begin_scene(w, stamp);
  for (const bus::Value& v : tracks) {
    Fields t(v);
    if (!t.flag("radar_position_valid")) continue;  // no radar position: only on the image
    const double x = t.num("radar_x_m"), y = t.num("radar_y_m");
    const std::int64_t cls = t.integer("class_id");
    begin_entity(w, stamp, "track/" + std::to_string(t.integer("id")));
    write_cube(w, x, y, 0.0, 0.0, 4.0, 4.0, class_colour(cls, 0.8));
    write_arrow(w, x, y, t.num("radar_velocity_x_mps"), t.num("radar_velocity_y_mps"),
                class_colour(cls, 1.0));
    write_text(w, x + kTrackLabelAhead_m, y, track_text(t));
    w.end_object();
    USVT_RETURN_IF_ERROR(t.status());
  }
  w.end_array();
  w.end_object();
  return finish(kTrackScene, w);
}

// ---- radar-camera transform
// ----------------------------------------------------------------------------------

// The rotation of a row-major 4x4 transform as a unit quaternion (x, y, z, w).
void quaternion(const std::vector<double>& m, double q[4]) {
  const double r00 = m[0], r01 = m[1], r02 = m[2], r10 = m[4], r11 = m[5], r12 = m[6], r20 = m[8], r21 = m[9],
               r22 = m[10];
  const double trace = r00 + r11 + r22;
  if (trace > 0) {
    const double s = 2 * std::sqrt(trace + 1);
    q[3] = s / 4, q[0] = (r21 - r12) / s, q[1] = (r02 - r20) / s, q[2] = (r10 - r01) / s;
  } else if (r00 > r11 && r00 > r22) {
    const double s = 2 * std::sqrt(1 + r00 - r11 - r22);
    q[3] = (r21 - r12) / s, q[0] = s / 4, q[1] = (r01 + r10) / s, q[2] = (r02 + r20) / s;
  } else if (r11 > r22) {
    const double s = 2 * std::sqrt(1 + r11 - r00 - r22);
    q[3] = (r02 - r20) / s, q[0] = (r01 + r10) / s, q[1] = s / 4, q[2] = (r12 + r21) / s;
  } else {
    const double s = 2 * std::sqrt(1 + r22 - r00 - r11);
    q[3] = (r10 - r01) / s, q[0] = (r02 + r20) / s, q[1] = (r12 + r21) / s, q[2] = s / 4;
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i)
    q[i] /= n;
}

Expected<std::vector<Message>> transform(Fields& f, std::int64_t stamp) {
  const auto& list = f.list("radar_to_camera");
  USVT_RETURN_IF_ERROR(f.status());
  std::vector<double> m;
  for (const bus::Value& v : list)
    m.push_back(v.as_double().value_or(0.0));
  const bool unset = std::all_of(m.begin(), m.end(), [](double x) { return x == 0.0; });
  if (m.size() != 16 || unset) return std::vector<Message>{};  // no extrinsic loaded: nothing to show
  double q[4];
  quaternion(m, q);
  JsonWriter w;
  w.begin_object();
  write_time(w, "timestamp", stamp);
  w.key("parent_frame_id").value("camera").key("child_frame_id").value("radar");
  w.key("translation").begin_object().key("x").value(m[3]).key("y").value(m[7]).key("z").value(m[11]);
  w.end_object();
  w.key("rotation").begin_object().key("x").value(q[0]).key("y").value(q[1]).key("z").value(q[2]);
  w.key("w").value(q[3]).end_object();
  w.end_object();
  return std::vector<Message>{finish(kTransform, w)};
}

Expected<std::vector<Message>> dispatch(const std::string& source, Fields& f, std::int64_t stamp_ns) {
  std::vector<Message> out;
  const auto add = [&](Expected<Message> m) -> Status {
    if (!m) return m.status();
    out.push_back(std::move(*m));
    return Status::ok();
  };
  if (source == "usvt/camera/image") {
    USVT_RETURN_IF_ERROR(add(image(f)));
  } else if (source == "usvt/detect/detections") {
    USVT_RETURN_IF_ERROR(add(detections(f)));
  } else if (source == "usvt/track/tracks") {
    USVT_RETURN_IF_ERROR(add(track_boxes(f)));
    USVT_RETURN_IF_ERROR(add(track_scene(f)));
  } else if (source == "usvt/sync/frame") {
    USVT_RETURN_IF_ERROR(add(radar_on_image(f)));
  } else if (source == "usvt/radar/scan") {
    USVT_RETURN_IF_ERROR(add(radar_points(f)));
  } else if (source == "usvt/cluster/clusters") {
    USVT_RETURN_IF_ERROR(add(cluster_scene(f)));
  } else if (source == "usvt/calibration") {
    return transform(f, stamp_ns);
  }
  return out;
}

}  // namespace

const std::vector<Channel>& channels() {
  static const std::vector<Channel> all = {
      {"/usvt/camera/image", "foxglove.CompressedImage", "usvt/camera/image", "camera frames (JPEG)"},
      {"/usvt/camera/image_raw", "foxglove.RawImage", "usvt/camera/image", "camera frames (BGR8)"},
      {"/usvt/camera/detections", "foxglove.ImageAnnotations", "usvt/detect/detections",
       "detector boxes with class and score"},
      {"/usvt/camera/tracks", "foxglove.ImageAnnotations", "usvt/track/tracks",
       "track boxes with id, class, score (R: radar-supported)"},
      {"/usvt/camera/radar", "foxglove.ImageAnnotations", "usvt/sync/frame",
       "radar points projected into the image, coloured by range"},
      {"/usvt/radar/points", "foxglove.PointCloud", "usvt/radar/scan", "radar scan in the radar frame"},
      {"/usvt/bev/clusters", "foxglove.SceneUpdate", "usvt/cluster/clusters",
       "radar clusters: oriented boxes, velocity arrows"},
      {"/usvt/bev/tracks", "foxglove.SceneUpdate", "usvt/track/tracks",
       "tracks with a radar position, velocity arrows and labels"},
      {"/tf", "foxglove.FrameTransform", "usvt/calibration", "radar frame in the camera frame"},
  };
  return all;
}

bool is_source(const std::string& source) {
  for (const Channel& c : channels())
    if (source == c.source) return true;
  return false;
}

bus::DecodeOptions decode_options() {
  bus::DecodeOptions options;
  options.max_elements = 0;
  options.octets_as_bytes = true;
  return options;
}

Expected<std::vector<Message>> Converter::convert(const std::string& source, const bus::Value& sample,
                                                  std::int64_t stamp_ns) {
  if (!is_source(source)) return std::vector<Message>{};
  Fields f(sample);
  auto out = dispatch(source, f, stamp_ns);
  if (!out) {
    ++counters_.rejected;
    return out.status();
  }
  ++counters_.samples;
  counters_.messages += out->size();
  return out;
}

}  // namespace usvt::foxglove
