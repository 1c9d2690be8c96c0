// Integral MOT fields written as floats (BoxMOT, pandas), refused non-integral and out-of-range values, and
// seqinfo.ini keys as other tools spell them.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "usvt/dataset/fields.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/seqinfo.hpp"

using namespace usvt;
using namespace usvt::dataset;

namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

IntegralStatus status_of(const std::string& text, std::int64_t min = kMin, std::int64_t max = kMax) {
  std::int64_t value = 0;
  return parse_integral(text, min, max, value);
}

std::int64_t value_of(const std::string& text) {
  std::int64_t value = -12345;
  REQUIRE(parse_integral(text, kMin, kMax, value) == IntegralStatus::kOk);
  return value;
}

// BoxMOT's MOT output: every column as a float with six decimals, boxes with two.
const char* const kBoxMotGt =
    "1.000000,1.000000,137.38,42.50,20.00,10.00,1.000000,2.000000,1.000000\n"
    "2.000000,1.000000,139.10,42.75,20.00,10.00,1.000000,2.000000,0.750000\n"
    "2.000000,2.000000,300.00,50.00,40.00,20.00,0.000000,3.000000,1.000000\n";
const char* const kIntegerGt =
    "1,1,137.38,42.50,20.00,10.00,1,2,1\n"
    "2,1,139.10,42.75,20.00,10.00,1,2,0.75\n"
    "2,2,300.00,50.00,40.00,20.00,0,3,1\n";

}  // namespace

TEST_CASE("integral fields accept integers written as floats", "[dataset][fields]") {
  CHECK(value_of("1") == 1);
  CHECK(value_of("+3") == 3);
  CHECK(value_of("-1") == -1);
  CHECK(value_of("007") == 7);
  CHECK(value_of("1.0") == 1);
  CHECK(value_of("1.000000") == 1);
  CHECK(value_of("1.") == 1);
  CHECK(value_of("1e0") == 1);
  CHECK(value_of("2.5e1") == 25);
  CHECK(value_of("1E+2") == 100);
  CHECK(value_of("100e-2") == 1);
  CHECK(value_of("-1.000000") == -1);
  CHECK(value_of("-0.0") == 0);
  CHECK(value_of("0.0e5") == 0);
  CHECK(value_of("9223372036854775807") == kMax);
  CHECK(value_of("-9223372036854775808") == kMin);
}

TEST_CASE("integral fields refuse fractions, non-numbers and values out of range", "[dataset][fields]") {
  for (const char* text : {"1.5", "0.5", "1e-1", "1.0000000000000001", "2.55e1", "inf", "-inf", "nan"}) {
    INFO(text);
    CHECK(status_of(text) == IntegralStatus::kNotIntegral);
  }
  for (const char* text : {"", "x", "1,0", "0x10", "+-3", "1.0.0", "1e", "--1", "1 2", "+"}) {
    INFO(text);
    CHECK(status_of(text) == IntegralStatus::kNotNumber);
  }
  const std::int64_t int_max = std::numeric_limits<int>::max();
  for (const char* text : {"4294967297", "4294967297.0", "4.294967297e9", "2147483648", "0", "-1", "0.0"}) {
    INFO(text);
    CHECK(status_of(text, 1, int_max) == IntegralStatus::kOutOfRange);
  }
  CHECK(status_of("99999999999999999999") == IntegralStatus::kOutOfRange);
  CHECK(status_of("1e30") == IntegralStatus::kOutOfRange);
  CHECK(status_of("2147483647.000000", 1, int_max) == IntegralStatus::kOk);
}

TEST_CASE("integral field messages name the column and the text", "[dataset][fields]") {
  const IntegralColumn frame{"frame", 1, 1, std::numeric_limits<int>::max()};
  int value = 0;
  std::string why;
  CHECK_FALSE(read_integral("1.5", frame, value, why));
  CHECK(why == "frame (column 1): '1.5' is not an integer");
  CHECK_FALSE(read_integral("4294967297", frame, value, why));
  CHECK(why == "frame (column 1): '4294967297' is out of range 1..2147483647");
  CHECK_FALSE(read_integral("one", IntegralColumn{"id", 2, kMin, kMax}, value, why));
  CHECK(why == "id (column 2): 'one' is not a number");
  // An int target clamps the range to int.
  CHECK_FALSE(read_integral("3000000000", IntegralColumn{"id", 2, kMin, kMax}, value, why));
  CHECK(why == "id (column 2): '3000000000' is out of range -2147483648..2147483647");
  REQUIRE(read_integral("1.000000", frame, value, why));
  CHECK(value == 1);
}

TEST_CASE("MOT readers read BoxMOT's float columns like integer ones", "[dataset][mot][fields]") {
  ParseReport report;
  auto floats = parse_gt(kBoxMotGt, "gt.txt", ClassNumbering::kAuto, &report);
  auto integers = parse_gt(kIntegerGt, "gt.txt", ClassNumbering::kAuto, &report);
  REQUIRE(floats.has_value());
  REQUIRE(integers.has_value());
  CHECK(report.clean());
  REQUIRE(floats->rows.size() == 3);
  CHECK(floats->numbering == integers->numbering);
  CHECK(format_gt(floats->rows) == format_gt(integers->rows));
  CHECK(floats->rows[2].frame == 2);
  CHECK(floats->rows[2].id == 2);
  CHECK_FALSE(floats->rows[2].active);
  CHECK(floats->rows[2].class_id == 2);  // one-based 3: vessel

  SECTION("tracker results and detections") {
    auto tracks =
        parse_tracks("1.000000,7.000000,137.38,42.50,20.00,10.00,0.91,2.000000,-1.000000,-1.000000\n",
                     "res.txt", ClassNumbering::kOneBased, &report);
    REQUIRE(tracks.has_value());
    REQUIRE(tracks->rows.size() == 1);
    CHECK(tracks->rows[0].frame == 1);
    CHECK(tracks->rows[0].id == 7);
    CHECK(tracks->rows[0].class_id == 1);
    auto det = parse_det("3.000000,-1.000000,1.5,2.5,3.5,4.5,0.8,-1,-1,-1,1e0\n", "det.txt", &report);
    REQUIRE(det.has_value());
    REQUIRE(det->rows.size() == 1);
    CHECK(det->rows[0].frame == 3);
    CHECK(det->rows[0].class_id == 0);
    CHECK(report.clean());
  }
}

TEST_CASE("MOT readers refuse non-integral and out-of-range integer fields", "[dataset][mot][fields]") {
  ParseReport report;
  const std::string text =
      "1.5,1,0,0,10,10,1,1,1\n"
      "1,2.5,0,0,10,10,1,1,1\n"
      "1,3,0,0,10,10,0.5,1,1\n"
      "1,4,0,0,10,10,1,1.5,1\n"
      "4294967297,5,0,0,10,10,1,1,1\n"
      "4294967297.000000,6,0,0,10,10,1,1,1\n"
      "1,7,0,0,10,10,1,1,1\n";
  auto gt = parse_gt(text, "seq/gt/gt.txt", ClassNumbering::kOneBased, &report);
  REQUIRE(gt.has_value());
  REQUIRE(gt->rows.size() == 1);
  CHECK(gt->rows[0].id == 7);
  const auto& m = report.messages();
  REQUIRE(m.size() == 6);
  CHECK(m[0] == "seq/gt/gt.txt:1: frame (column 1): '1.5' is not an integer");
  CHECK(m[1] == "seq/gt/gt.txt:2: id (column 2): '2.5' is not an integer");
  CHECK(m[2] == "seq/gt/gt.txt:3: active (column 7): '0.5' is not an integer");
  CHECK(m[3] == "seq/gt/gt.txt:4: class_id (column 8): '1.5' is not an integer");
  CHECK(m[4] == "seq/gt/gt.txt:5: frame (column 1): '4294967297' is out of range 1..2147483647");
  CHECK(m[5] == "seq/gt/gt.txt:6: frame (column 1): '4294967297.000000' is out of range 1..2147483647");

  ParseReport det_report;
  auto det = parse_det("2.5,-1,0,0,10,10,0.9\n", "det.txt", &det_report);
  REQUIRE(det.has_value());
  CHECK(det->rows.empty());
  REQUIRE(det_report.messages().size() == 1);
  CHECK(det_report.messages()[0] == "det.txt:1: frame (column 1): '2.5' is not an integer");
}

TEST_CASE("seqinfo keys are read in any case, with spaces, '_' or '-', and ':'", "[dataset][seqinfo]") {
  for (const char* key : {"seqLength", "SeqLength", "seqlength", "SEQLENGTH", "seq length", "Seq Length",
                          "seq_length", "seq-length"}) {
    INFO(key);
    const std::string text =
        std::string("[Sequence]\nname=a\nframe rate=25\n") + key + " = 12\nim_width: 640\nImHeight=480\n";
    auto info = parse_seqinfo(text, "seqinfo.ini");
    REQUIRE(info.has_value());
    CHECK(info->seq_length == 12);
    CHECK(info->frame_rate_hz == 25.0);
    CHECK(info->im_width_px == 640);
    CHECK(info->im_height_px == 480);
    CHECK(info->extra.empty());
  }
  CHECK(seqinfo_key(" Seq_Length ") == "seqlength");
}

TEST_CASE("seqinfo names the key it could not use", "[dataset][seqinfo]") {
  auto duplicate = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\nseqLength=3\nseq length=4\n", "s.ini");
  REQUIRE_FALSE(duplicate.has_value());
  CHECK(duplicate.status().message() == "s.ini:5: duplicate key 'seq length'");
  auto unknown = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\nlength=3\nnum frames=3\n", "s.ini");
  REQUIRE_FALSE(unknown.has_value());
  CHECK(unknown.status().message() ==
        "s.ini: missing required key 'seqLength' in [Sequence]; keys not recognised: 'length', 'num frames'");
  auto fractional = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\nseqLength=3.5\n", "s.ini");
  REQUIRE_FALSE(fractional.has_value());
  CHECK(fractional.status().message() == "s.ini:4: seqLength: '3.5' is not a non-negative integer");
  auto as_float = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\nseqLength=3.000000\n", "s.ini");
  REQUIRE(as_float.has_value());
  CHECK(as_float->seq_length == 3);
}
