// ROS 2 message decoding of usvt-ingest (usvt/ingest/ros2_decode.hpp): PointCloud2 field mapping (offsets,
// datatypes, byte order, steps, bad layouts), images, NavSatFix, Imu, stamps and topic names.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "usvt/ingest/ros2_decode.hpp"

namespace {

namespace r2 = usvt::ingest::ros2;
using usvt::StatusCode;

// A cloud builder: points of `step` bytes, values written at given offsets in the chosen byte order.
struct CloudBytes {
  std::uint32_t step = 0;
  bool big_endian = false;
  std::vector<std::uint8_t> data;

  template <typename T>
  void put(std::size_t point, std::uint32_t offset, T value) {
    const std::size_t at = point * step + offset;
    if (data.size() < (point + 1) * step) data.resize((point + 1) * step, 0);
    std::uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (big_endian) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
        std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
    std::memcpy(data.data() + at, bytes, sizeof(T));
  }
};

r2::PointCloudView view(const CloudBytes& bytes, std::uint32_t width, std::vector<r2::PointField> fields) {
  r2::PointCloudView v;
  v.height = 1;
  v.width = width;
  v.fields = std::move(fields);
  v.is_bigendian = bytes.big_endian;
  v.point_step = bytes.step;
  v.row_step = bytes.step * width;
  v.data = bytes.data.data();
  v.size = bytes.data.size();
  return v;
}

// A radar driver's layout: x y z float32, a padding word, doppler float32, rcs int16, snr uint8 (step 24).
CloudBytes radar_cloud(bool big_endian) {
  CloudBytes c;
  c.step = 24;
  c.big_endian = big_endian;
  for (std::size_t i = 0; i < 2; ++i) {
    c.put<float>(i, 0, 10.0F + static_cast<float>(i));
    c.put<float>(i, 4, -2.5F);
    c.put<float>(i, 8, 0.5F);
    c.put<float>(i, 16, 1.25F * static_cast<float>(i + 1));
    c.put<std::int16_t>(i, 20, static_cast<std::int16_t>(-7 + static_cast<int>(i)));
    c.put<std::uint8_t>(i, 22, 200);
  }
  return c;
}

std::vector<r2::PointField> radar_fields() {
  return {{"x", 0, 7, 1},        {"y", 4, 7, 1},    {"z", 8, 7, 1},
          {"doppler", 16, 7, 1}, {"rcs", 20, 3, 1}, {"snr", 22, 2, 1}};
}

r2::RadarFieldMap radar_map() {
  r2::RadarFieldMap m;
  m.doppler_mps = "doppler";
  m.power_db = "rcs";
  return m;
}

}  // namespace

TEST_CASE("PointCloud2 fields are read at their offsets in the mapped members",
          "[ingest][ros2][pointcloud]") {
  const CloudBytes bytes = radar_cloud(false);
  auto cloud = r2::decode_point_cloud(view(bytes, 2, radar_fields()), radar_map());
  REQUIRE(cloud);
  REQUIRE(cloud->points.size() == 2);
  const usvt::RadarPoint& p = cloud->points[1];
  CHECK(p.x_m == 11.0F);
  CHECK(p.y_m == -2.5F);
  CHECK(p.z_m == 0.5F);
  CHECK(p.doppler_mps == 2.5F);
  CHECK(p.power_db == -6.0F);
  CHECK(p.comp_velocity_mps == 0.0F);
  CHECK(p.flags == 0);
  SECTION("range, azimuth and elevation are derived from x, y, z") {
    CHECK(p.range_m == Approx(std::sqrt(11.0 * 11.0 + 2.5 * 2.5 + 0.25)).epsilon(1e-6));
    CHECK(p.azimuth_deg == Approx(std::atan2(-2.5, 11.0) * 180.0 / M_PI).epsilon(1e-6));
    CHECK(p.elevation_deg == Approx(std::atan2(0.5, std::hypot(11.0, 2.5)) * 180.0 / M_PI).epsilon(1e-6));
  }
}

TEST_CASE("a big-endian PointCloud2 decodes to the same points", "[ingest][ros2][pointcloud]") {
  auto little = r2::decode_point_cloud(view(radar_cloud(false), 2, radar_fields()), radar_map());
  auto big = r2::decode_point_cloud(view(radar_cloud(true), 2, radar_fields()), radar_map());
  REQUIRE(little);
  REQUIRE(big);
  REQUIRE(big->points.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(big->points[i].x_m == little->points[i].x_m);
    CHECK(big->points[i].doppler_mps == little->points[i].doppler_mps);
    CHECK(big->points[i].power_db == little->points[i].power_db);
  }
}

TEST_CASE("every PointField datatype is read as a number", "[ingest][ros2][pointcloud]") {
  CloudBytes c;
  c.step = 40;
  c.put<float>(0, 0, 1.0F);
  c.put<double>(0, 4, 2.0);  // unaligned on purpose: offsets need not be aligned
  c.put<float>(0, 12, 3.0F);
  c.put<std::int8_t>(0, 16, -4);
  c.put<std::uint8_t>(0, 17, 250);
  c.put<std::int16_t>(0, 18, -300);
  c.put<std::uint16_t>(0, 20, 60000);
  c.put<std::int32_t>(0, 24, -70000);
  c.put<std::uint32_t>(0, 28, 4000000000U);
  c.put<double>(0, 32, -1.5);
  const std::vector<r2::PointField> fields = {
      {"x", 0, 7, 1},    {"y", 4, 8, 1},    {"z", 12, 7, 1},   {"i8", 16, 1, 1},  {"u8", 17, 2, 1},
      {"i16", 18, 3, 1}, {"u16", 20, 4, 1}, {"i32", 24, 5, 1}, {"u32", 28, 6, 1}, {"f64", 32, 8, 1}};
  const auto decode = [&](const std::string& name) {
    r2::RadarFieldMap m;
    m.doppler_mps = name;
    auto cloud = r2::decode_point_cloud(view(c, 1, fields), m);
    REQUIRE(cloud);
    REQUIRE(cloud->points.size() == 1);
    return cloud->points[0];
  };
  CHECK(decode("i8").doppler_mps == -4.0F);
  CHECK(decode("u8").doppler_mps == 250.0F);
  CHECK(decode("i16").doppler_mps == -300.0F);
  CHECK(decode("u16").doppler_mps == 60000.0F);
  CHECK(decode("i32").doppler_mps == -70000.0F);
  CHECK(decode("u32").doppler_mps == 4000000000.0F);
  CHECK(decode("f64").doppler_mps == -1.5F);
  CHECK(decode("i8").y_m == 2.0F);
}

TEST_CASE("an organised cloud is read row by row at row_step, NaN points skipped and counted",
          "[ingest][ros2][pointcloud]") {
  CloudBytes c;
  c.step = 12;
  // 2 rows x 2 points, each row padded to 32 bytes.
  std::vector<std::uint8_t> data(64, 0);
  const auto put = [&](std::size_t at, float v) { std::memcpy(data.data() + at, &v, 4); };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  put(0, 1.0F), put(4, 0.0F), put(8, 0.0F);
  put(12, nan), put(16, nan), put(20, nan);
  put(32, 3.0F), put(36, 0.0F), put(40, 0.0F);
  put(44, 4.0F), put(48, 0.0F), put(52, 0.0F);
  r2::PointCloudView v;
  v.height = 2;
  v.width = 2;
  v.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  v.point_step = 12;
  v.row_step = 32;
  v.data = data.data();
  v.size = data.size();
  auto cloud = r2::decode_point_cloud(v, r2::RadarFieldMap{});
  REQUIRE(cloud);
  REQUIRE(cloud->points.size() == 3);
  CHECK(cloud->invalid_points == 1);
  CHECK(cloud->points[0].x_m == 1.0F);
  CHECK(cloud->points[1].x_m == 3.0F);
  CHECK(cloud->points[2].x_m == 4.0F);
}

TEST_CASE("mapped angles in radians become degrees and mapped polar members are not derived",
          "[ingest][ros2][pointcloud]") {
  CloudBytes c;
  c.step = 20;
  c.put<float>(0, 0, 1.0F);
  c.put<float>(0, 4, 1.0F);
  c.put<float>(0, 8, 0.0F);
  c.put<float>(0, 12, 0.5F);   // azimuth [rad]
  c.put<float>(0, 16, 42.0F);  // range
  r2::RadarFieldMap m;
  m.azimuth_deg = "azimuth";
  m.range_m = "range";
  m.angle_unit = r2::AngleUnit::kRadians;
  m.comp_velocity_mps = "range";
  auto cloud = r2::decode_point_cloud(
      view(c, 1,
           {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"azimuth", 12, 7, 1}, {"range", 16, 7, 1}}),
      m);
  REQUIRE(cloud);
  const usvt::RadarPoint& p = cloud->points.at(0);
  CHECK(p.azimuth_deg == Approx(0.5 * 180.0 / M_PI));
  CHECK(p.range_m == 42.0F);
  CHECK(p.elevation_deg == 0.0F);
  CHECK(p.comp_velocity_mps == 42.0F);
  CHECK((p.flags & usvt::kPointHasCompVelocity) != 0);
}

TEST_CASE("bad PointCloud2 layouts are refused with the field named", "[ingest][ros2][pointcloud]") {
  const CloudBytes bytes = radar_cloud(false);
  const auto refused = [&](r2::PointCloudView v, const r2::RadarFieldMap& m, const std::string& needle) {
    auto cloud = r2::decode_point_cloud(v, m);
    REQUIRE_FALSE(cloud);
    CHECK(cloud.status().code() == StatusCode::kInvalidArgument);
    CHECK_THAT(cloud.status().message(), Catch::Contains(needle));
  };
  SECTION("a mapped field the cloud lacks") {
    r2::RadarFieldMap m = radar_map();
    m.doppler_mps = "velocity";
    refused(view(bytes, 2, radar_fields()), m,
            "field 'velocity' (mapped to doppler_mps) is not in the cloud");
  }
  SECTION("no z") {
    refused(view(bytes, 2, {{"x", 0, 7, 1}, {"y", 4, 7, 1}}), r2::RadarFieldMap{}, "field 'z'");
  }
  SECTION("an unknown datatype") {
    auto fields = radar_fields();
    fields[3].datatype = 9;
    refused(view(bytes, 2, fields), radar_map(), "field 'doppler': datatype 9 is not 1..8");
  }
  SECTION("a field reaching beyond point_step") {
    auto fields = radar_fields();
    fields[3].offset = 21;
    refused(view(bytes, 2, fields), radar_map(),
            "field 'doppler': offset 21 + 4 bytes is beyond point_step 24");
  }
  SECTION("a huge offset does not wrap around") {
    auto fields = radar_fields();
    fields[0].offset = 0xFFFFFFFEU;
    refused(view(bytes, 2, fields), radar_map(), "field 'x': offset 4294967294");
  }
  SECTION("point_step 0") {
    auto v = view(bytes, 2, radar_fields());
    v.point_step = 0;
    refused(v, radar_map(), "point_step is 0");
  }
  SECTION("row_step shorter than a row") {
    auto v = view(bytes, 2, radar_fields());
    v.row_step = 47;
    refused(v, radar_map(), "row_step 47 < width 2 * point_step 24");
  }
  SECTION("data shorter than the layout") {
    auto v = view(bytes, 2, radar_fields());
    v.size = 47;
    refused(v, radar_map(), "data holds 47 bytes, the layout needs 48");
  }
  SECTION("width x height beyond the data, without overflow") {
    auto v = view(bytes, 2, radar_fields());
    v.width = 0xFFFFFFFFU;
    v.height = 0xFFFFFFFFU;
    v.row_step = 0xFFFFFFFFU;
    refused(v, radar_map(), "row_step");
  }
}

TEST_CASE("an empty PointCloud2 is a scan without points", "[ingest][ros2][pointcloud]") {
  r2::PointCloudView v;
  v.fields = radar_fields();
  v.point_step = 24;
  auto cloud = r2::decode_point_cloud(v, radar_map());
  REQUIRE(cloud);
  CHECK(cloud->points.empty());
  CHECK(cloud->invalid_points == 0);
}

TEST_CASE("datatype sizes follow sensor_msgs/PointField", "[ingest][ros2][pointcloud]") {
  CHECK(r2::datatype_size(0) == 0);
  CHECK(r2::datatype_size(1) == 1);
  CHECK(r2::datatype_size(2) == 1);
  CHECK(r2::datatype_size(3) == 2);
  CHECK(r2::datatype_size(4) == 2);
  CHECK(r2::datatype_size(5) == 4);
  CHECK(r2::datatype_size(6) == 4);
  CHECK(r2::datatype_size(7) == 4);
  CHECK(r2::datatype_size(8) == 8);
  CHECK(r2::datatype_size(9) == 0);
}

TEST_CASE("ROS 2 stamps convert to and from nanoseconds", "[ingest][ros2]") {
  CHECK(r2::to_ns({1700000000, 250000000}) == 1700000000250000000LL);
  CHECK_FALSE(r2::to_ns({0, 0}).has_value());
  CHECK_FALSE(r2::to_ns({5, 1000000000U}).has_value());
  const r2::Time t = r2::from_ns(1700000000250000000LL);
  CHECK(t.sec == 1700000000);
  CHECK(t.nanosec == 250000000U);
  const r2::Time negative = r2::from_ns(-1);
  CHECK(negative.sec == -1);
  CHECK(negative.nanosec == 999999999U);
}

TEST_CASE("ROS 2 topic names get the rt/ prefix", "[ingest][ros2]") {
  CHECK(*r2::dds_topic_name("/radar/points") == "rt/radar/points");
  CHECK(*r2::dds_topic_name("radar/points") == "rt/radar/points");
  CHECK(*r2::dds_topic_name("rt/radar/points") == "rt/radar/points");
  CHECK_FALSE(r2::dds_topic_name("/"));
  CHECK_FALSE(r2::dds_topic_name(""));
  CHECK_FALSE(r2::dds_topic_name("rt/"));
}

TEST_CASE("images in bgr8, rgb8 and mono8 become BGR8 or JPEG frames", "[ingest][ros2][image]") {
  // 2x2, step padded to 8 bytes per row.
  std::vector<std::uint8_t> rgb = {255, 0, 0, 0, 255, 0, 9, 9, 0, 0, 255, 10, 20, 30, 9, 9};
  r2::ImageView v;
  v.width = 2;
  v.height = 2;
  v.encoding = "rgb8";
  v.step = 8;
  v.data = rgb.data();
  v.size = rgb.size();
  SECTION("rgb8 to BGR8, row padding dropped") {
    auto frame = r2::decode_image(v, {usvt::ImageEncoding::kBgr8, 90});
    REQUIRE(frame);
    CHECK(frame->width_px == 2);
    CHECK(frame->height_px == 2);
    CHECK(frame->encoding == usvt::ImageEncoding::kBgr8);
    CHECK(frame->data == std::vector<std::uint8_t>{0, 0, 255, 0, 255, 0, 255, 0, 0, 30, 20, 10});
  }
  SECTION("bgr8 kept") {
    v.encoding = "bgr8";
    auto frame = r2::decode_image(v, {usvt::ImageEncoding::kBgr8, 90});
    REQUIRE(frame);
    CHECK(frame->data == std::vector<std::uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30});
  }
  SECTION("mono8 grey to three channels") {
    v.encoding = "mono8";
    v.step = 2;
    auto frame = r2::decode_image(v, {usvt::ImageEncoding::kBgr8, 90});
    REQUIRE(frame);
    CHECK(frame->data == std::vector<std::uint8_t>{255, 255, 255, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  }
  SECTION("JPEG output decodes back to the same size") {
    auto frame = r2::decode_image(v, {usvt::ImageEncoding::kJpeg, 95});
    REQUIRE(frame);
    CHECK(frame->encoding == usvt::ImageEncoding::kJpeg);
    const cv::Mat back = cv::imdecode(frame->data, cv::IMREAD_COLOR);
    CHECK(back.cols == 2);
    CHECK(back.rows == 2);
  }
  SECTION("an unknown encoding is unsupported") {
    v.encoding = "bayer_rggb8";
    auto frame = r2::decode_image(v, {});
    REQUIRE_FALSE(frame);
    CHECK(frame.status().code() == StatusCode::kUnsupported);
    CHECK_THAT(frame.status().message(), Catch::Contains("bayer_rggb8"));
  }
  SECTION("a step shorter than a row") {
    v.step = 5;
    auto frame = r2::decode_image(v, {});
    REQUIRE_FALSE(frame);
    CHECK_THAT(frame.status().message(), Catch::Contains("step 5 < width 2 * 3 bytes"));
  }
  SECTION("data shorter than height rows") {
    v.size = 13;
    auto frame = r2::decode_image(v, {});
    REQUIRE_FALSE(frame);
    CHECK_THAT(frame.status().message(), Catch::Contains("data holds 13 bytes"));
  }
  SECTION("an empty image") {
    v.width = 0;
    CHECK_FALSE(r2::decode_image(v, {}));
  }
}

TEST_CASE("compressed JPEG images are passed on after a check and other formats are refused",
          "[ingest][ros2][image]") {
  const cv::Mat picture(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<std::uint8_t> jpeg;
  REQUIRE(cv::imencode(".jpg", picture, jpeg));
  SECTION("jpeg kept byte for byte") {
    auto frame =
        r2::decode_compressed_image("jpeg", jpeg.data(), jpeg.size(), {usvt::ImageEncoding::kJpeg, 90});
    REQUIRE(frame);
    CHECK(frame->data == jpeg);
    CHECK(frame->width_px == 8);
    CHECK(frame->height_px == 6);
  }
  SECTION("image_transport's format string") {
    CHECK(r2::decode_compressed_image("bgr8; jpeg compressed bgr8", jpeg.data(), jpeg.size(), {}));
  }
  SECTION("decoded to BGR8 on request") {
    auto frame =
        r2::decode_compressed_image("jpeg", jpeg.data(), jpeg.size(), {usvt::ImageEncoding::kBgr8, 90});
    REQUIRE(frame);
    CHECK(frame->data.size() == 8U * 6U * 3U);
  }
  SECTION("a truncated JPEG") {
    auto frame = r2::decode_compressed_image("jpeg", jpeg.data(), jpeg.size() / 2, {});
    REQUIRE_FALSE(frame);
    CHECK(frame.status().code() == StatusCode::kInvalidArgument);
  }
  SECTION("png") {
    auto frame = r2::decode_compressed_image("png", jpeg.data(), jpeg.size(), {});
    REQUIRE_FALSE(frame);
    CHECK(frame.status().code() == StatusCode::kUnsupported);
  }
}

TEST_CASE("NavSatFix becomes a GPS fix, no fix is invalid, bad coordinates are refused",
          "[ingest][ros2][gps]") {
  auto fix = r2::decode_nav_sat_fix({0, 31.25, 121.5, std::numeric_limits<double>::quiet_NaN()});
  REQUIRE(fix);
  CHECK(fix->latitude_deg == 31.25);
  CHECK(fix->longitude_deg == 121.5);
  CHECK(fix->altitude_m == 0.0);
  CHECK(fix->valid);
  auto none = r2::decode_nav_sat_fix({-1, 31.25, 121.5, 4.0});
  REQUIRE(none);
  CHECK_FALSE(none->valid);
  CHECK(none->altitude_m == 4.0);
  CHECK_FALSE(r2::decode_nav_sat_fix({0, 91.0, 0.0, 0.0}));
  CHECK_FALSE(r2::decode_nav_sat_fix({0, 0.0, std::numeric_limits<double>::infinity(), 0.0}));
}

TEST_CASE("Imu rates pass through and the orientation becomes roll, pitch and a north-clockwise heading",
          "[ingest][ros2][imu]") {
  r2::ImuView v;
  v.angular_velocity_radps[0] = 0.1;
  v.angular_velocity_radps[1] = -0.2;
  v.angular_velocity_radps[2] = 0.3;
  SECTION("identity orientation: facing east, heading 90") {
    auto s = r2::decode_imu(v);
    REQUIRE(s);
    CHECK(s->angular_velocity_radps[0] == 0.1);
    CHECK(s->angular_velocity_radps[1] == -0.2);
    CHECK(s->angular_velocity_radps[2] == 0.3);
    CHECK(s->yaw_deg == Approx(90.0));
    CHECK(s->roll_deg == Approx(0.0).margin(1e-9));
  }
  SECTION("yaw +90 deg (ENU, facing north): heading 0") {
    v.qz = std::sin(M_PI / 4);
    v.qw = std::cos(M_PI / 4);
    auto s = r2::decode_imu(v);
    REQUIRE(s);
    CHECK(s->yaw_deg == Approx(0.0).margin(1e-9));
  }
  SECTION("roll 10 deg, unnormalised quaternion") {
    v.qx = 2.0 * std::sin(M_PI / 36);
    v.qw = 2.0 * std::cos(M_PI / 36);
    auto s = r2::decode_imu(v);
    REQUIRE(s);
    CHECK(s->roll_deg == Approx(10.0));
    CHECK(s->pitch_deg == Approx(0.0).margin(1e-9));
  }
  SECTION("no orientation estimate: rates only") {
    v.has_orientation = false;
    v.qw = 0.0;
    auto s = r2::decode_imu(v);
    REQUIRE(s);
    CHECK(s->yaw_deg == 0.0);
  }
  SECTION("a zero quaternion is refused") {
    v.qw = 0.0;
    CHECK_FALSE(r2::decode_imu(v));
  }
  SECTION("a NaN rate is refused, naming the axis") {
    v.angular_velocity_radps[2] = std::numeric_limits<double>::quiet_NaN();
    auto s = r2::decode_imu(v);
    REQUIRE_FALSE(s);
    CHECK_THAT(s.status().message(), Catch::Contains("angular_velocity.z"));
  }
}
