#include "usvt/ingest/ros2_decode.hpp"

#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvt/common/jpeg_header.hpp"

namespace usvt::ingest::ros2 {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

Status invalid(const std::string& what) {
  return error(StatusCode::kInvalidArgument, what);
}

// ---- PointCloud2
// -------------------------------------------------------------------------------------------

const PointField* find_field(const std::vector<PointField>& fields, const std::string& name) {
  for (const PointField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

// One member of the map resolved against the cloud's fields; `member` names it in messages.
Status resolve_slot(const PointCloudView& cloud, const std::string& name, const char* member,
                    FieldSlot& slot) {
  if (name.empty()) return Status::ok();
  const PointField* field = find_field(cloud.fields, name);
  if (field == nullptr) return invalid("field '" + name + "' (mapped to " + member + ") is not in the cloud");
  const std::size_t size = datatype_size(field->datatype);
  if (size == 0) {
    return invalid("field '" + name + "': datatype " + std::to_string(field->datatype) + " is not 1..8");
  }
  if (static_cast<std::uint64_t>(field->offset) + size > cloud.point_step) {
    return invalid("field '" + name + "': offset " + std::to_string(field->offset) + " + " +
                   std::to_string(size) + " bytes is beyond point_step " + std::to_string(cloud.point_step));
  }
  slot.mapped = true;
  slot.offset = field->offset;
  slot.datatype = static_cast<PointDatatype>(field->datatype);
  return Status::ok();
}

Status check_steps(const PointCloudView& cloud) {
  const std::uint64_t points = static_cast<std::uint64_t>(cloud.width) * cloud.height;
  if (points == 0) return Status::ok();
  if (cloud.point_step == 0) return invalid("point_step is 0 for " + std::to_string(points) + " points");
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(cloud.width) * cloud.point_step;
  if (cloud.row_step < row_bytes) {
    return invalid("row_step " + std::to_string(cloud.row_step) + " < width " + std::to_string(cloud.width) +
                   " * point_step " + std::to_string(cloud.point_step));
  }
  const std::uint64_t needed = static_cast<std::uint64_t>(cloud.height - 1) * cloud.row_step + row_bytes;
  if (cloud.size < needed) {
    return invalid("data holds " + std::to_string(cloud.size) + " bytes, the layout needs " +
                   std::to_string(needed) + " (height " + std::to_string(cloud.height) + ", row_step " +
                   std::to_string(cloud.row_step) + ")");
  }
  return Status::ok();
}

template <typename T>
T load(const std::uint8_t* p, bool swap) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
      std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

bool host_is_big_endian() {
  const std::uint16_t probe = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

double read_value(const std::uint8_t* point, const FieldSlot& slot, bool swap) {
  const std::uint8_t* p = point + slot.offset;
  switch (slot.datatype) {
    case PointDatatype::kInt8:
      return load<std::int8_t>(p, false);
    case PointDatatype::kUint8:
      return load<std::uint8_t>(p, false);
    case PointDatatype::kInt16:
      return load<std::int16_t>(p, swap);
    case PointDatatype::kUint16:
      return load<std::uint16_t>(p, swap);
    case PointDatatype::kInt32:
      return load<std::int32_t>(p, swap);
    case PointDatatype::kUint32:
      return load<std::uint32_t>(p, swap);
    case PointDatatype::kFloat32:
      return load<float>(p, swap);
    case PointDatatype::kFloat64:
      return load<double>(p, swap);
  }
  return 0.0;
}

float read_float(const std::uint8_t* point, const FieldSlot& slot, bool swap) {
  return slot.mapped ? static_cast<float>(read_value(point, slot, swap)) : 0.0F;
}

float angle_deg(const std::uint8_t* point, const FieldSlot& slot, bool swap, AngleUnit unit) {
  const float value = read_float(point, slot, swap);
  return unit == AngleUnit::kRadians ? static_cast<float>(value * kRadToDeg) : value;
}

// Polar members not mapped are derived from x, y, z when the map asks for it.
void derive_polar(const CloudLayout& layout, RadarPoint& p) {
  const double horizontal = std::hypot(static_cast<double>(p.x_m), static_cast<double>(p.y_m));
  if (!layout.range.mapped)
    p.range_m = static_cast<float>(std::hypot(horizontal, static_cast<double>(p.z_m)));
  if (!layout.azimuth.mapped) p.azimuth_deg = static_cast<float>(std::atan2(p.y_m, p.x_m) * kRadToDeg);
  if (!layout.elevation.mapped)
    p.elevation_deg = static_cast<float>(std::atan2(static_cast<double>(p.z_m), horizontal) * kRadToDeg);
}

RadarPoint read_point(const std::uint8_t* point, const CloudLayout& layout, const RadarFieldMap& map,
                      bool swap) {
  RadarPoint p;
  p.x_m = read_float(point, layout.x, swap);
  p.y_m = read_float(point, layout.y, swap);
  p.z_m = read_float(point, layout.z, swap);
  p.doppler_mps = read_float(point, layout.doppler, swap);
  p.power_db = read_float(point, layout.power, swap);
  p.range_m = read_float(point, layout.range, swap);
  p.azimuth_deg = angle_deg(point, layout.azimuth, swap, map.angle_unit);
  p.elevation_deg = angle_deg(point, layout.elevation, swap, map.angle_unit);
  p.comp_velocity_mps = read_float(point, layout.comp_velocity, swap);
  p.comp_height_m = read_float(point, layout.comp_height, swap);
  if (layout.comp_velocity.mapped) p.flags |= kPointHasCompVelocity;
  if (layout.comp_height.mapped) p.flags |= kPointHasCompHeight;
  if (map.derive_polar) derive_polar(layout, p);
  return p;
}

// ---- Images
// ------------------------------------------------------------------------------------------------

struct PixelFormat {
  int channels = 0;
  int to_bgr = -1;  // cv::cvtColor code, -1: already BGR
};

Expected<PixelFormat> pixel_format(const std::string& encoding) {
  if (encoding == "bgr8") return PixelFormat{3, -1};
  if (encoding == "rgb8") return PixelFormat{3, cv::COLOR_RGB2BGR};
  if (encoding == "mono8") return PixelFormat{1, cv::COLOR_GRAY2BGR};
  if (encoding == "bgra8") return PixelFormat{4, cv::COLOR_BGRA2BGR};
  if (encoding == "rgba8") return PixelFormat{4, cv::COLOR_RGBA2BGR};
  return error(StatusCode::kUnsupported,
               "encoding '" + encoding + "' is not taken (bgr8, rgb8, mono8, bgra8, rgba8)");
}

Status check_image_layout(const ImageView& image, int channels) {
  if (image.width == 0 || image.height == 0) return invalid("image is empty (width or height 0)");
  const std::uint64_t row = static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(channels);
  if (image.step < row) {
    return invalid("step " + std::to_string(image.step) + " < width " + std::to_string(image.width) + " * " +
                   std::to_string(channels) + " bytes");
  }
  const std::uint64_t needed = static_cast<std::uint64_t>(image.height - 1) * image.step + row;
  if (image.size < needed) {
    return invalid("data holds " + std::to_string(image.size) + " bytes, " + std::to_string(image.width) +
                   "x" + std::to_string(image.height) + " at step " + std::to_string(image.step) + " needs " +
                   std::to_string(needed));
  }
  if (image.width > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
      image.height > static_cast<std::uint32_t>(std::numeric_limits<int>::max())) {
    return invalid("image size out of range");
  }
  return Status::ok();
}

// Packed BGR8 or JPEG bytes of a BGR image.
Expected<CameraFrame> frame_from_bgr(const cv::Mat& bgr, const ImageOutput& output) {
  CameraFrame frame;
  frame.width_px = static_cast<std::uint32_t>(bgr.cols);
  frame.height_px = static_cast<std::uint32_t>(bgr.rows);
  frame.encoding = output.encoding;
  if (output.encoding == ImageEncoding::kBgr8) {
    const cv::Mat packed = bgr.isContinuous() ? bgr : bgr.clone();
    frame.data.assign(packed.data, packed.data + packed.total() * packed.elemSize());
    return frame;
  }
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, output.jpeg_quality};
  if (!cv::imencode(".jpg", bgr, frame.data, params)) return invalid("JPEG encoding failed");
  return frame;
}

bool is_jpeg_format(const std::string& format) {
  const auto lower = [](std::string s) {
    for (char& c : s)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string f = lower(format);
  return f == "jpeg" || f == "jpg" || f.find("jpeg compressed") != std::string::npos;
}

}  // namespace

std::optional<std::int64_t> to_ns(Time time) {
  if ((time.sec == 0 && time.nanosec == 0) || time.nanosec >= kNsPerS) return std::nullopt;
  return static_cast<std::int64_t>(time.sec) * kNsPerS + static_cast<std::int64_t>(time.nanosec);
}

Time from_ns(std::int64_t ns) {
  std::int64_t sec = ns / kNsPerS;
  std::int64_t rem = ns % kNsPerS;
  if (rem < 0) {
    rem += kNsPerS;
    --sec;
  }
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  constexpr std::int64_t kMin = std::numeric_limits<std::int32_t>::min();
  if (sec > kMax) return {static_cast<std::int32_t>(kMax), static_cast<std::uint32_t>(kNsPerS - 1)};
  if (sec < kMin) return {static_cast<std::int32_t>(kMin), 0U};
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

Expected<std::string> dds_topic_name(const std::string& ros_name) {
  if (ros_name.rfind("rt/", 0) == 0) {
    if (ros_name.size() == 3) return invalid("topic 'rt/' has no name");
    return ros_name;
  }
  const std::string relative = !ros_name.empty() && ros_name[0] == '/' ? ros_name.substr(1) : ros_name;
  if (relative.empty()) return invalid("topic name '" + ros_name + "' is empty");
  return "rt/" + relative;
}

std::size_t datatype_size(std::uint8_t datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

Expected<CloudLayout> resolve_layout(const PointCloudView& cloud, const RadarFieldMap& map) {
  USVT_RETURN_IF_ERROR(check_steps(cloud));
  if (map.x_m.empty() || map.y_m.empty() || map.z_m.empty()) return invalid("x, y and z must be mapped");
  CloudLayout l;
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.x_m, "x_m", l.x));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.y_m, "y_m", l.y));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.z_m, "z_m", l.z));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.doppler_mps, "doppler_mps", l.doppler));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.power_db, "power_db", l.power));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.range_m, "range_m", l.range));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.azimuth_deg, "azimuth_deg", l.azimuth));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.elevation_deg, "elevation_deg", l.elevation));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.comp_velocity_mps, "comp_velocity_mps", l.comp_velocity));
  USVT_RETURN_IF_ERROR(resolve_slot(cloud, map.comp_height_m, "comp_height_m", l.comp_height));
  return l;
}

Expected<DecodedCloud> decode_point_cloud(const PointCloudView& cloud, const RadarFieldMap& map) {
  auto layout = resolve_layout(cloud, map);
  if (!layout) return layout.status();
  const bool swap = cloud.is_bigendian != host_is_big_endian();
  DecodedCloud out;
  out.points.reserve(static_cast<std::size_t>(cloud.width) * cloud.height);
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* row_start = cloud.data + static_cast<std::size_t>(row) * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const RadarPoint p =
          read_point(row_start + static_cast<std::size_t>(col) * cloud.point_step, *layout, map, swap);
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) {
        ++out.invalid_points;
        continue;
      }
      out.points.push_back(p);
    }
  }
  return out;
}

Expected<CameraFrame> decode_image(const ImageView& image, const ImageOutput& output) {
  auto format = pixel_format(image.encoding);
  if (!format) return format.status();
  USVT_RETURN_IF_ERROR(check_image_layout(image, format->channels));
  // cv::Mat over the borrowed bytes (not written to).
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC(format->channels),
                     const_cast<std::uint8_t*>(image.data), image.step);
  cv::Mat bgr;
  if (format->to_bgr < 0) {
    bgr = view;
  } else {
    cv::cvtColor(view, bgr, format->to_bgr);
  }
  return frame_from_bgr(bgr, output);
}

Expected<CameraFrame> decode_compressed_image(const std::string& format, const std::uint8_t* data,
                                              std::size_t size, const ImageOutput& output) {
  if (!is_jpeg_format(format)) {
    return error(StatusCode::kUnsupported, "format '" + format + "' is not taken (JPEG only)");
  }
  auto info = check_jpeg(data, size);
  if (!info) return invalid("JPEG: " + info.status().message());
  if (output.encoding == ImageEncoding::kJpeg) {
    CameraFrame frame;
    frame.encoding = ImageEncoding::kJpeg;
    frame.width_px = info->width_px;
    frame.height_px = info->height_px;
    frame.data.assign(data, data + size);
    return frame;
  }
  const cv::Mat bytes(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) return invalid("JPEG does not decode");
  return frame_from_bgr(bgr, output);
}

Expected<GpsFix> decode_nav_sat_fix(const NavSatFixView& fix) {
  if (!std::isfinite(fix.latitude_deg) || std::fabs(fix.latitude_deg) > 90.0) {
    return invalid("latitude " + std::to_string(fix.latitude_deg) + " is not in -90..90");
  }
  if (!std::isfinite(fix.longitude_deg) || std::fabs(fix.longitude_deg) > 180.0) {
    return invalid("longitude " + std::to_string(fix.longitude_deg) + " is not in -180..180");
  }
  GpsFix out;
  out.latitude_deg = fix.latitude_deg;
  out.longitude_deg = fix.longitude_deg;
  out.altitude_m = std::isfinite(fix.altitude_m) ? fix.altitude_m : 0.0;
  out.valid = fix.status >= 0;
  return out;
}

Expected<ImuSample> decode_imu(const ImuView& imu) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(imu.angular_velocity_radps[i])) {
      return invalid("angular_velocity." + std::string(1, static_cast<char>('x' + i)) + " is not finite");
    }
  }
  ImuSample out;
  for (int i = 0; i < 3; ++i)
    out.angular_velocity_radps[i] = imu.angular_velocity_radps[i];
  if (!imu.has_orientation) return out;
  const double norm = std::sqrt(imu.qx * imu.qx + imu.qy * imu.qy + imu.qz * imu.qz + imu.qw * imu.qw);
  if (!std::isfinite(norm) || norm < 1e-9) return invalid("orientation quaternion is zero or not finite");
  const double x = imu.qx / norm, y = imu.qy / norm, z = imu.qz / norm, w = imu.qw / norm;
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double sin_pitch = std::fmax(-1.0, std::fmin(1.0, 2.0 * (w * y - z * x)));
  const double yaw_enu = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  out.roll_deg = roll * kRadToDeg;
  out.pitch_deg = std::asin(sin_pitch) * kRadToDeg;
  double heading = 90.0 - yaw_enu * kRadToDeg;
  heading = std::fmod(heading, 360.0);
  if (heading < 0.0) heading += 360.0;
  out.yaw_deg = heading;
  return out;
}

}  // namespace usvt::ingest::ros2
