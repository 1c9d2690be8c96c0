// usvt::foxglove without DDS: the JSON writer (base64 as RFC 4648 gives it, escaping) and the conversion of
// decoded usvt samples into Foxglove messages, bad samples included.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "usvt/foxglove/convert.hpp"
#include "usvt/foxglove/json.hpp"
#include "usvt/foxglove/schemas.hpp"

namespace {

namespace bus = usvt::bus;
namespace fox = usvt::foxglove;

bus::Value number(double v) {
  bus::Value out;
  out.kind = bus::Value::Kind::kDouble;
  out.double_value = v;
  return out;
}

bus::Value integer(std::int64_t v) {
  bus::Value out;
  out.kind = bus::Value::Kind::kInt;
  out.int_value = v;
  return out;
}

bus::Value object(std::vector<std::pair<std::string, bus::Value>> fields) {
  bus::Value out;
  out.kind = bus::Value::Kind::kObject;
  out.fields = std::move(fields);
  return out;
}

bus::Value array(std::vector<bus::Value> items) {
  bus::Value out;
  out.kind = bus::Value::Kind::kArray;
  out.items = std::move(items);
  return out;
}

bus::Value header(std::int64_t stamp_ns) {
  return object({{"stamp_ns", integer(stamp_ns)}, {"frame", integer(7)}});
}

bus::Value track(std::int64_t id, std::int64_t cls, bool placed) {
  return object({{"id", integer(id)},
                 {"class_id", integer(cls)},
                 {"box", object({{"left_px", number(10)},
                                 {"top_px", number(20)},
                                 {"width_px", number(30)},
                                 {"height_px", number(40)}})},
                 {"score", number(0.75)},
                 {"radar_supported", integer(1)},
                 {"radar_position_valid", integer(placed ? 1 : 0)},
                 {"radar_x_m", number(50)},
                 {"radar_y_m", number(-2)},
                 {"radar_velocity_x_mps", number(1)},
                 {"radar_velocity_y_mps", number(0)}});
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

std::string base64_of(const std::string& in) {
  fox::JsonWriter w;
  w.base64(in.data(), in.size());
  return w.take();
}

}  // namespace

TEST_CASE("base64 matches the RFC 4648 test vectors", "[foxglove]") {
  CHECK(base64_of("") == "\"\"");
  CHECK(base64_of("f") == "\"Zg==\"");
  CHECK(base64_of("fo") == "\"Zm8=\"");
  CHECK(base64_of("foo") == "\"Zm9v\"");
  CHECK(base64_of("foob") == "\"Zm9vYg==\"");
  CHECK(base64_of("fooba") == "\"Zm9vYmE=\"");
  CHECK(base64_of("foobar") == "\"Zm9vYmFy\"");
}

TEST_CASE("JSON strings are escaped and non-finite numbers become null", "[foxglove]") {
  fox::JsonWriter w;
  w.begin_object().key("s").value(std::string("a\"b\\c\n")).key("x").value(std::nan("")).key("t");
  w.begin_array().value(1).value(true).end_array().end_object();
  CHECK(w.text() == R"({"s":"a\"b\\c\u000a","x":null,"t":[1,true]})");
}

TEST_CASE("every channel has a JSON schema of an object", "[foxglove]") {
  for (const fox::Channel& c : fox::channels()) {
    const auto schema = fox::json_schema(c.schema);
    REQUIRE(schema.has_value());
    CHECK(schema->find("\"type\":\"object\"") != std::string::npos);
    CHECK(schema->find(std::string("\"title\":\"") + c.schema + "\"") != std::string::npos);
    CHECK(schema->find("$ref") == std::string::npos);  // every field spelled out, as Foxglove reads them
  }
  CHECK_FALSE(fox::json_schema("foxglove.Nope").has_value());
}

TEST_CASE("a track list gives image boxes with labels and a scene of the radar-placed tracks", "[foxglove]") {
  const bus::Value list = object(
      {{"header", header(1700000000123456789)}, {"tracks", array({track(5, 0, true), track(6, 2, false)})}});
  fox::Converter converter;
  const auto out = converter.convert("usvt/track/tracks", list, 0);
  REQUIRE(out);
  REQUIRE(out->size() == 2);
  const std::string& boxes = (*out)[0].json;
  CHECK(std::string(fox::channels()[(*out)[0].channel].topic) == "/usvt/camera/tracks");
  CHECK(count(boxes, "\"type\":2") == 2);  // two closed boxes
  CHECK(boxes.find("\"text\":\"#5 ship 0.75 R\"") != std::string::npos);
  CHECK(boxes.find("\"text\":\"#6 vessel 0.75 R\"") != std::string::npos);
  CHECK(boxes.find("\"sec\":1700000000,\"nsec\":123456789") != std::string::npos);
  const std::string& scene = (*out)[1].json;
  CHECK(count(scene, "\"id\":\"track/") == 1);  // only the track with a radar position
  CHECK(scene.find("\"id\":\"track/5\"") != std::string::npos);
  CHECK(converter.counters().samples == 1);
  CHECK(converter.counters().messages == 2);
}

TEST_CASE("a sample missing a needed field is refused by name and counted", "[foxglove]") {
  fox::Converter converter;
  const bus::Value no_tracks = object({{"header", header(1)}});
  const auto out = converter.convert("usvt/track/tracks", no_tracks, 0);
  REQUIRE_FALSE(out);
  CHECK(out.status().code() == usvt::StatusCode::kParseError);
  CHECK(out.status().message().find("tracks") != std::string::npos);
  const bus::Value boxless =
      object({{"header", header(1)}, {"tracks", array({object({{"id", integer(1)}})})}});
  CHECK_FALSE(converter.convert("usvt/track/tracks", boxless, 0));
  CHECK(converter.counters().rejected == 2);
  CHECK(converter.counters().samples == 0);
}

TEST_CASE("topics that feed no channel give no message", "[foxglove]") {
  fox::Converter converter;
  const auto out = converter.convert("usvt/health", object({}), 0);
  REQUIRE(out);
  CHECK(out->empty());
  CHECK_FALSE(fox::is_source("usvt/health"));
  CHECK(fox::is_source("usvt/cluster/clusters"));
}

TEST_CASE("a calibration gives the radar frame in the camera frame, none when unset", "[foxglove]") {
  // Radar x forward, y left, z up -> camera x right, y down, z forward, radar 0.5 m below the camera.
  const std::vector<double> m = {0, -1, 0, 0.1, 0, 0, -1, 0.5, 1, 0, 0, -0.2, 0, 0, 0, 1};
  std::vector<bus::Value> items;
  for (const double v : m)
    items.push_back(number(v));
  fox::Converter converter;
  const auto out = converter.convert("usvt/calibration", object({{"radar_to_camera", array(items)}}), 42);
  REQUIRE(out);
  REQUIRE(out->size() == 1);
  const std::string& json = (*out)[0].json;
  CHECK(json.find("\"parent_frame_id\":\"camera\",\"child_frame_id\":\"radar\"") != std::string::npos);
  CHECK(json.find("\"translation\":{\"x\":0.1,\"y\":0.5,\"z\":-0.2}") != std::string::npos);
  // This rotation is the quaternion (0.5, -0.5, 0.5, 0.5) (x, y, z, w).
  CHECK(json.find("\"rotation\":{\"x\":0.5,\"y\":-0.5,\"z\":0.5,\"w\":0.5}") != std::string::npos);
  std::vector<bus::Value> zeros(16, number(0));
  const auto none = converter.convert("usvt/calibration", object({{"radar_to_camera", array(zeros)}}), 42);
  REQUIRE(none);
  CHECK(none->empty());
}

TEST_CASE("a radar scan becomes a point cloud of six float32 fields per point", "[foxglove]") {
  std::vector<std::pair<std::string, bus::Value>> p;
  for (const char* f : {"x_m", "y_m", "z_m", "power_db", "doppler_mps", "comp_velocity_mps"})
    p.emplace_back(f, number(1.0));
  const bus::Value scan = object({{"header", header(5)}, {"points", array({object(p), object(p)})}});
  fox::Converter converter;
  const auto out = converter.convert("usvt/radar/scan", scan, 0);
  REQUIRE(out);
  REQUIRE(out->size() == 1);
  const std::string& json = (*out)[0].json;
  CHECK(json.find("\"point_stride\":24") != std::string::npos);
  // 48 bytes of data: 64 base64 characters.
  const auto at = json.find("\"data\":\"");
  REQUIRE(at != std::string::npos);
  CHECK(json.find('"', at + 8) - (at + 8) == 64);
}
