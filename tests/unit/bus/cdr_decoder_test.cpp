// The generic CDR decoder against samples serialized by Cyclone DDS itself (dds_stream_write with the
// generated topic descriptors), in XCDR1 and XCDR2, little and big endian; type trees come from the
// XTypes type objects the generated code registers.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <string>
#include <vector>

#include "bus_test_types.h"
#include "calibration.h"
#include "detection.h"
#include "health.h"
#include "test_support.hpp"
#include "usvt/bus/cdr.hpp"
#include "usvt/bus/types.hpp"
#include "usvt/dds/participant.hpp"

namespace {

constexpr dds_domainid_t kDomain = 31;

struct Encoding {
  std::uint32_t xcdr;
  bool big_endian;
  const char* name;
};
// Final types travel in either version; Cyclone writes appendable and mutable types in XCDR2 only.
const Encoding kEncodings[] = {
    {1, false, "XCDR1 LE"}, {1, true, "XCDR1 BE"}, {2, false, "XCDR2 LE"}, {2, true, "XCDR2 BE"}};
const Encoding kXcdr2[] = {{2, false, "XCDR2 LE"}, {2, true, "XCDR2 BE"}};

// The sample as a writer would send it: encapsulation header + Cyclone's own serialization.
std::vector<std::uint8_t> serialize(const void* sample, const dds_topic_descriptor_t& descriptor,
                                    const Encoding& encoding, bool appendable) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, encoding.xcdr);
  const uint32_t* end =
      dds_stream_write_with_byte_order(&os, static_cast<const char*>(sample), descriptor.m_ops,
                                       encoding.big_endian ? DDSRT_BOSEL_BE : DDSRT_BOSEL_LE);
  REQUIRE(end != nullptr);
  std::uint16_t id = 0;
  if (encoding.xcdr == 1)
    id = encoding.big_endian ? 0x0000 : 0x0001;
  else if (appendable)
    id = encoding.big_endian ? 0x0008 : 0x0009;
  else
    id = encoding.big_endian ? 0x0006 : 0x0007;
  std::vector<std::uint8_t> bytes(4 + os.m_index, 0);
  bytes[0] = static_cast<std::uint8_t>(id >> 8);
  bytes[1] = static_cast<std::uint8_t>(id & 0xff);
  std::memcpy(bytes.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return bytes;
}

usvt::dds::Participant make_participant() {
  auto participant = usvt::dds::Participant::create({kDomain, usvt::test::loopback_config()});
  REQUIRE(participant);
  return std::move(*participant);
}

usvt::bus::TypePtr local_type(const usvt::dds::Participant& participant,
                              const dds_topic_descriptor_t& descriptor, const char* topic_name) {
  const dds_entity_t topic =
      dds_create_topic(participant.handle(), &descriptor, topic_name, nullptr, nullptr);
  REQUIRE(topic > 0);
  auto type = usvt::bus::resolve_local_type(topic, DDS_SECS(2));
  INFO(type.status().to_string());
  REQUIRE(type);
  return *type;
}

std::string json_of(const usvt::bus::Value& value, const char* path) {
  const usvt::bus::Value* found = value.find(path);
  REQUIRE(found != nullptr);
  return usvt::bus::to_json(*found);
}

}  // namespace

TEST_CASE("health samples decode field by field in both byte orders", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, usvt_msg_StageHealth_desc, "bus_test/health");
  REQUIRE(type->name == "usvt::msg::StageHealth");
  REQUIRE(type->extensibility == usvt::bus::Extensibility::kAppendable);

  usvt_msg_Counter counters[2] = {{"frames", 12345678901ULL}, {"gaps", 7}};
  usvt_msg_TopicStats topics[1] = {{"usvt/radar/scan", 100, 2, 3}};
  usvt_msg_StageHealth sample{};
  std::strcpy(sample.stage, "cluster");
  std::strcpy(sample.host, "boat-1");
  sample.pid = 4242;
  sample.state = usvt_msg_STAGE_DEGRADED;
  sample.stamp_ns = -1234567890123LL;
  sample.uptime_s = 12.5;
  sample.processed = 99;
  sample.dropped = 1;
  sample.errors = 0;
  sample.latency_p50_ms = 0.25;
  sample.latency_p99_ms = 1.75;
  sample.latency_max_ms = 3.0;
  std::strcpy(sample.status, "queue \"full\"\n");
  sample.counters = {2, 2, counters, false};
  sample.topics = {1, 1, topics, false};

  for (const Encoding& encoding : kXcdr2) {
    SECTION(encoding.name) {
      const auto bytes = serialize(&sample, usvt_msg_StageHealth_desc, encoding, true);
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      INFO(value.status().to_string());
      REQUIRE(value);
      CHECK(usvt::bus::to_json(*value) ==
            "{\"stage\":\"cluster\",\"host\":\"boat-1\",\"pid\":4242,\"state\":\"STAGE_DEGRADED\","
            "\"stamp_ns\":-1234567890123,\"uptime_s\":12.5,\"processed\":99,\"dropped\":1,\"errors\":0,"
            "\"latency_p50_ms\":0.25,\"latency_p99_ms\":1.75,\"latency_max_ms\":3,"
            "\"status\":\"queue \\\"full\\\"\\n\","
            "\"counters\":[{\"name\":\"frames\",\"value\":12345678901},{\"name\":\"gaps\",\"value\":7}],"
            "\"topics\":[{\"topic\":\"usvt/radar/scan\",\"received\":100,\"lost\":2,\"late\":3}]}");
    }
  }
}

TEST_CASE("calibration arrays of doubles after odd-length strings decode", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, usvt_msg_Calibration_desc, "bus_test/calibration");
  usvt_msg_Calibration sample{};
  std::strcpy(sample.camera_id, "cam");  // odd length: the double arrays that follow need padding
  std::strcpy(sample.source, "a.yaml");
  sample.image_width_px = 1920;
  sample.image_height_px = 1080;
  for (int i = 0; i < 9; ++i)
    sample.camera_matrix[i] = 100.0 + i;
  for (int i = 0; i < 5; ++i)
    sample.distortion[i] = -0.5 * i;
  for (int i = 0; i < 16; ++i)
    sample.radar_to_camera[i] = i % 5 == 0 ? 1.0 : 0.125 * i;
  sample.radar_time_offset_ns = -5000000;
  sample.revision = 3;

  for (const Encoding& encoding : kXcdr2) {
    SECTION(encoding.name) {
      const auto bytes = serialize(&sample, usvt_msg_Calibration_desc, encoding, true);
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      INFO(value.status().to_string());
      REQUIRE(value);
      CHECK(json_of(*value, "camera_id") == "\"cam\"");
      CHECK(json_of(*value, "source") == "\"a.yaml\"");
      CHECK(json_of(*value, "image_width_px") == "1920");
      CHECK(json_of(*value, "image_height_px") == "1080");
      CHECK(json_of(*value, "camera_matrix") == "[100,101,102,103,104,105,106,107,108]");
      CHECK(json_of(*value, "distortion") == "[-0,-0.5,-1,-1.5,-2]");
      CHECK(json_of(*value, "radar_to_camera") ==
            "[1,0.125,0.25,0.375,0.5,1,0.75,0.875,1,1.125,1,1.375,1.5,1.625,1.75,1]");
      CHECK(json_of(*value, "radar_time_offset_ns") == "-5000000");
      CHECK(json_of(*value, "revision") == "3");
    }
  }
}

TEST_CASE("nested appendable header, final structs and a sequence of structs decode", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, usvt_msg_Detections2D_desc, "bus_test/detections");
  usvt_msg_Detection2D detections[3];
  for (int i = 0; i < 3; ++i)
    detections[i] = {{10.0 * i, 20.0, 30.5, 40.25}, static_cast<int16_t>(i), 0.5 + 0.125 * i};
  usvt_msg_Detections2D sample{};
  std::strcpy(sample.header.sequence_name, "kitti-07");
  sample.header.frame = 17;
  sample.header.seq = 18;
  sample.header.stamp_ns = 1700000000123456789LL;
  sample.header.source_stamp_ns = 1700000000223456789LL;
  std::strcpy(sample.backend, "onnx");
  sample.motion.valid = true;
  for (int i = 0; i < 6; ++i)
    sample.motion.affine[i] = i == 0 || i == 4 ? 1.0 : 0.0;
  sample.detections = {3, 3, detections, false};

  for (const Encoding& encoding : kXcdr2) {
    SECTION(encoding.name) {
      const auto bytes = serialize(&sample, usvt_msg_Detections2D_desc, encoding, true);
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      INFO(value.status().to_string());
      REQUIRE(value);
      CHECK(usvt::bus::to_json(*value) ==
            "{\"header\":{\"sequence_name\":\"kitti-07\",\"frame\":17,\"seq\":18,\"stamp_ns\":"
            "1700000000123456789,"
            "\"source_stamp_ns\":1700000000223456789},\"backend\":\"onnx\","
            "\"motion\":{\"valid\":true,\"affine\":[1,0,0,0,1,0]},\"detections\":["
            "{\"box\":{\"left_px\":0,\"top_px\":20,\"width_px\":30.5,\"height_px\":40.25},\"class_id\":0,"
            "\"score\":0.5},"
            "{\"box\":{\"left_px\":10,\"top_px\":20,\"width_px\":30.5,\"height_px\":40.25},\"class_id\":1,"
            "\"score\":0.625},"
            "{\"box\":{\"left_px\":20,\"top_px\":20,\"width_px\":30.5,\"height_px\":40.25},\"class_id\":2,"
            "\"score\":0.75}]}");
      CHECK(json_of(*value, "detections.2.box.left_px") == "20");
    }
  }
}

TEST_CASE("final structs keep 8-byte alignment in XCDR1 and 4-byte alignment in XCDR2", "[bus][cdr]") {
  const auto participant = make_participant();
  SECTION("string then uint64") {
    const auto type = local_type(participant, usvt_msg_Counter_desc, "bus_test/counter");
    REQUIRE(type->extensibility == usvt::bus::Extensibility::kFinal);
    const usvt_msg_Counter sample{"abc",
                                  0x0102030405060708ULL};  // length 4 + "abc\0": uint64 at 8 either way
    const usvt_msg_Counter odd{"abcdefg", 77};             // 4 + 8 = 12: padded to 16 in XCDR1 only
    for (const Encoding& encoding : kEncodings) {
      INFO(encoding.name);
      const auto bytes = serialize(&sample, usvt_msg_Counter_desc, encoding, false);
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      REQUIRE(value);
      CHECK(usvt::bus::to_json(*value) == "{\"name\":\"abc\",\"value\":72623859790382856}");
      const auto odd_bytes = serialize(&odd, usvt_msg_Counter_desc, encoding, false);
      CHECK(odd_bytes.size() == (encoding.xcdr == 1 ? 4u + 24u : 4u + 20u));
      auto odd_value = usvt::bus::decode_cdr(odd_bytes.data(), odd_bytes.size(), *type);
      REQUIRE(odd_value);
      CHECK(usvt::bus::to_json(*odd_value) == "{\"name\":\"abcdefg\",\"value\":77}");
    }
  }
  SECTION("boolean then an array of doubles") {
    const auto type = local_type(participant, usvt_msg_GlobalMotion_desc, "bus_test/motion");
    const usvt_msg_GlobalMotion sample{true, {1.0, -2.0, 3.5, 0.25, 1e-300, -1e300}};
    for (const Encoding& encoding : kEncodings) {
      INFO(encoding.name);
      const auto bytes = serialize(&sample, usvt_msg_GlobalMotion_desc, encoding, false);
      CHECK(bytes.size() == (encoding.xcdr == 1 ? 4u + 56u : 4u + 52u));
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      REQUIRE(value);
      CHECK(usvt::bus::to_json(*value) == "{\"valid\":true,\"affine\":[1,-2,3.5,0.25,1e-300,-1e+300]}");
    }
  }
  SECTION("nested final struct, int16 then double") {
    const auto type = local_type(participant, usvt_msg_Detection2D_desc, "bus_test/detection");
    const usvt_msg_Detection2D sample{{1.5, 2.5, 3.5, 4.5}, -3, 0.875};
    for (const Encoding& encoding : kEncodings) {
      INFO(encoding.name);
      const auto bytes = serialize(&sample, usvt_msg_Detection2D_desc, encoding, false);
      auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
      REQUIRE(value);
      CHECK(usvt::bus::to_json(*value) ==
            "{\"box\":{\"left_px\":1.5,\"top_px\":2.5,\"width_px\":3.5,\"height_px\":4.5},\"class_id\":-3,"
            "\"score\":0.875}");
    }
  }
}

TEST_CASE("long sequences are summarised unless asked for in full", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, usvt_msg_StageHealth_desc, "bus_test/health_long");
  std::vector<usvt_msg_Counter> counters(40);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    std::snprintf(counters[i].name, sizeof(counters[i].name), "c%zu", i);
    counters[i].value = i;
  }
  usvt_msg_StageHealth sample{};
  sample.counters = {40, 40, counters.data(), false};
  const auto bytes = serialize(&sample, usvt_msg_StageHealth_desc, kEncodings[2], true);

  usvt::bus::DecodeOptions summarised;
  summarised.max_elements = 2;
  auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type, summarised);
  REQUIRE(value);
  CHECK(json_of(*value, "counters") ==
        "{\"length\":40,\"head\":[{\"name\":\"c0\",\"value\":0},{\"name\":\"c1\",\"value\":1}]}");
  CHECK(json_of(*value, "topics") == "[]");  // decoding went on after the skipped elements
  CHECK(json_of(*value, "counters.length") == "40");
  CHECK(json_of(*value, "counters.1.name") == "\"c1\"");  // indexes the summary's head
  CHECK(value->find("counters.5") == nullptr);            // not kept

  usvt::bus::DecodeOptions full;
  full.max_elements = 0;
  auto all = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type, full);
  REQUIRE(all);
  REQUIRE(all->find("counters")->items.size() == 40);
  CHECK(json_of(*all, "counters.39.name") == "\"c39\"");
}

TEST_CASE("truncated and malformed samples are errors naming the offset and member", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, usvt_msg_Calibration_desc, "bus_test/calibration_bad");
  usvt_msg_Calibration sample{};
  std::strcpy(sample.camera_id, "cam");
  auto bytes = serialize(&sample, usvt_msg_Calibration_desc, kXcdr2[0], true);

  SECTION("shorter than the header") {
    auto value = usvt::bus::decode_cdr(bytes.data(), 3, *type);
    REQUIRE_FALSE(value);
    CHECK(value.status().code() == usvt::StatusCode::kParseError);
  }
  SECTION("unknown encapsulation") {
    bytes[1] = 0x42;
    auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    REQUIRE_FALSE(value);
    CHECK_THAT(value.status().message(), Catch::Contains("0x0042"));
  }
  SECTION("truncated inside a delimited struct") {
    auto value = usvt::bus::decode_cdr(bytes.data(), 60, *type);
    REQUIRE_FALSE(value);
    CHECK_THAT(value.status().message(), Catch::Contains("offset 8") && Catch::Contains("52 left"));
  }
  SECTION("truncated in an array of a final struct") {
    const auto motion_type = local_type(participant, usvt_msg_GlobalMotion_desc, "bus_test/motion_bad");
    const usvt_msg_GlobalMotion motion{true, {1, 2, 3, 4, 5, 6}};
    const auto motion_bytes = serialize(&motion, usvt_msg_GlobalMotion_desc, kEncodings[0], false);
    auto value = usvt::bus::decode_cdr(motion_bytes.data(), 30, *motion_type);
    REQUIRE_FALSE(value);
    CHECK_THAT(value.status().message(), Catch::Contains("affine"));
  }
  SECTION("string longer than its bound") {
    bytes[8] = 0xff;  // camera_id length (after the DHEADER, little endian): 255 > bound 32
    auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    REQUIRE_FALSE(value);
    CHECK_THAT(value.status().message(), Catch::Contains("camera_id"));
  }
}

TEST_CASE("mutable structs decode from their member headers, absent optionals as null", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, bustest_Tunable_desc, "bus_test/tunable");
  REQUIRE(type->extensibility == usvt::bus::Extensibility::kMutable);
  double gain = 0.5;
  std::uint16_t values[3] = {1, 2, 65535};
  char name[] = "tune";
  bustest_Tunable sample{};
  sample.count = 5;
  sample.name = name;
  sample.values = {3, 3, values, false};
  sample.big = (1ULL << 40) + 1;
  for (const Encoding& encoding : kXcdr2) {
    INFO(encoding.name);
    sample.gain = &gain;
    auto bytes = serialize(&sample, bustest_Tunable_desc, encoding, true);
    auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    INFO(value.status().to_string());
    REQUIRE(value);
    CHECK(usvt::bus::to_json(*value) ==
          "{\"count\":5,\"gain\":0.5,\"name\":\"tune\",\"values\":[1,2,65535],\"big\":1099511627777}");
    sample.gain = nullptr;
    bytes = serialize(&sample, bustest_Tunable_desc, encoding, true);
    value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    REQUIRE(value);
    CHECK(usvt::bus::to_json(*value) ==
          "{\"count\":5,\"gain\":null,\"name\":\"tune\",\"values\":[1,2,65535],\"big\":1099511627777}");
  }
}

TEST_CASE("optional members of appendable structs decode present and absent", "[bus][cdr]") {
  const auto participant = make_participant();
  const auto type = local_type(participant, bustest_WithOptional_desc, "bus_test/optional");
  REQUIRE(type->members.at(1).optional);
  std::int32_t y = 9;
  bustest_WithOptional sample{};
  sample.x = -7;
  std::strcpy(sample.z, "zed");
  for (const Encoding& encoding : kXcdr2) {
    INFO(encoding.name);
    sample.y = &y;
    auto bytes = serialize(&sample, bustest_WithOptional_desc, encoding, true);
    auto value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    INFO(value.status().to_string());
    REQUIRE(value);
    CHECK(usvt::bus::to_json(*value) == "{\"x\":-7,\"y\":9,\"z\":\"zed\"}");
    sample.y = nullptr;
    bytes = serialize(&sample, bustest_WithOptional_desc, encoding, true);
    value = usvt::bus::decode_cdr(bytes.data(), bytes.size(), *type);
    REQUIRE(value);
    CHECK(usvt::bus::to_json(*value) == "{\"x\":-7,\"y\":null,\"z\":\"zed\"}");
  }
}
