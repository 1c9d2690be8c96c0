#include <catch2/catch.hpp>

#include "test_util.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/dataset/seqinfo.hpp"

using namespace usvt;
using namespace usvt::dataset;

TEST_CASE("seqinfo round trip and quirks", "[dataset][seqinfo]") {
  SeqInfo info;
  info.name = "river-07";
  info.frame_rate_hz = 30.0;
  info.seq_length = 1234;
  info.im_width_px = 1920;
  info.im_height_px = 1080;
  info.extra = {{"weather", "fog"}};

  SECTION("write then read gives the same fields") {
    const std::string dir = testing::scratch_dir("seqinfo_round_trip");
    REQUIRE(write_seqinfo(dir + "/seqinfo.ini", info).is_ok());
    auto back = read_seqinfo(dir + "/seqinfo.ini");
    REQUIRE(back.has_value());
    CHECK(back->name == info.name);
    CHECK(back->im_dir == "img1");
    CHECK(back->frame_rate_hz == 30.0);
    CHECK(back->seq_length == 1234);
    CHECK(back->im_width_px == 1920);
    CHECK(back->im_height_px == 1080);
    CHECK(back->im_ext == ".jpg");
    REQUIRE(back->extra.size() == 1);
    CHECK(back->extra[0].second == "fog");
  }
  SECTION("CRLF, spaces, key case and other sections are tolerated") {
    const std::string text =
        "; comment\r\n[Other]\r\nname=wrong\r\n[Sequence]\r\n Name = lake-1 \r\nFRAMERATE=15\r\nseqLength = "
        "10\r\n"
        "imExt=png\r\n";
    auto parsed = parse_seqinfo(text, "seqinfo.ini");
    REQUIRE(parsed.has_value());
    CHECK(parsed->name == "lake-1");
    CHECK(parsed->frame_rate_hz == 15.0);
    CHECK(parsed->seq_length == 10);
    CHECK(parsed->im_ext == ".png");
  }
}

TEST_CASE("seqinfo rejects malformed files naming file and line", "[dataset][seqinfo]") {
  SECTION("non-numeric frameRate") {
    auto parsed = parse_seqinfo("[Sequence]\nname=a\nframeRate=fast\nseqLength=3\n", "s.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().code() == StatusCode::kParseError);
    CHECK(parsed.status().message() == "s.ini:3: frameRate: 'fast' is not a positive number");
  }
  SECTION("line without '='") {
    auto parsed = parse_seqinfo("[Sequence]\nname=a\nbroken line\n", "s.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().message() == "s.ini:3: expected key=value, got 'broken line'");
  }
  SECTION("missing required key") {
    auto parsed = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\n", "s.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().message() == "s.ini: missing required key 'seqLength' in [Sequence]");
  }
  SECTION("empty file") {
    auto parsed = parse_seqinfo("", "s.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().message() == "s.ini: no [Sequence] section");
  }
  SECTION("negative seqLength") {
    auto parsed = parse_seqinfo("[Sequence]\nname=a\nframeRate=30\nseqLength=-4\n", "s.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().message() == "s.ini:4: seqLength: '-4' is not a non-negative integer");
  }
  SECTION("missing file") {
    auto parsed = read_seqinfo("/nonexistent/seqinfo.ini");
    REQUIRE_FALSE(parsed.has_value());
    CHECK(parsed.status().code() == StatusCode::kNotFound);
    CHECK(parsed.status().message().find("/nonexistent/seqinfo.ini") != std::string::npos);
  }
}

TEST_CASE("class numbering detection", "[dataset][classes]") {
  CHECK(detect_class_numbering({1, 0, 2}).numbering == ClassNumbering::kZeroBased);
  CHECK_FALSE(detect_class_numbering({1, 0, 2}).ambiguous);
  CHECK(detect_class_numbering({3, 1, -1}).numbering == ClassNumbering::kOneBased);
  CHECK_FALSE(detect_class_numbering({3, 1, -1}).ambiguous);
  const auto ambiguous = detect_class_numbering({1, 2, 2, -1});
  CHECK(ambiguous.numbering == ClassNumbering::kOneBased);
  CHECK(ambiguous.ambiguous);
  CHECK(detect_class_numbering({}).ambiguous);

  CHECK(class_from_file(1, ClassNumbering::kOneBased) == 0);
  CHECK(class_from_file(3, ClassNumbering::kOneBased) == 2);
  CHECK_FALSE(class_from_file(0, ClassNumbering::kOneBased).has_value());
  CHECK(class_from_file(0, ClassNumbering::kZeroBased) == 0);
  CHECK_FALSE(class_from_file(3, ClassNumbering::kZeroBased).has_value());
  CHECK(class_from_file(-1, ClassNumbering::kZeroBased) == -1);
  CHECK(class_to_file(2, ClassNumbering::kOneBased) == 3);
  CHECK(class_to_file(2, ClassNumbering::kZeroBased) == 2);
  CHECK(class_to_file(-1, ClassNumbering::kOneBased) == -1);
  CHECK(class_numbering_from_string("one_based") == ClassNumbering::kOneBased);
  CHECK(class_numbering_from_string("0") == ClassNumbering::kZeroBased);
  CHECK_FALSE(class_numbering_from_string("two").has_value());
}

TEST_CASE("MOT rows round trip", "[dataset][mot]") {
  const std::string dir = testing::scratch_dir("mot_round_trip");
  SECTION("gt in both numberings") {
    std::vector<GtRow> rows;
    rows.push_back({1, 3, {10.5, 20.25, 30.0, 40.125}, true, 0, 1.0});
    rows.push_back({2, 4, {0.1, 0.2, 1e-3, 1234.5678}, false, 2, 0.37});
    rows.push_back({2, 5, {5, 6, 7, 8}, true, -1, 0.0});
    for (const auto numbering : {ClassNumbering::kZeroBased, ClassNumbering::kOneBased}) {
      REQUIRE(write_gt(dir + "/gt.txt", rows, numbering).is_ok());
      ParseReport report;
      auto back = read_gt(dir + "/gt.txt", numbering, &report);
      REQUIRE(back.has_value());
      CHECK(report.clean());
      REQUIRE(back->rows.size() == rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i) {
        CHECK(back->rows[i].frame == rows[i].frame);
        CHECK(back->rows[i].id == rows[i].id);
        CHECK(back->rows[i].box.left == rows[i].box.left);
        CHECK(back->rows[i].box.top == rows[i].box.top);
        CHECK(back->rows[i].box.width == rows[i].box.width);
        CHECK(back->rows[i].box.height == rows[i].box.height);
        CHECK(back->rows[i].active == rows[i].active);
        CHECK(back->rows[i].class_id == rows[i].class_id);
        CHECK(back->rows[i].visibility == rows[i].visibility);
      }
    }
  }
  SECTION("det") {
    std::vector<DetRow> rows = {{7, {1.5, 2.5, 3.5, 4.5}, 0.87654321, -1, -1, -1},
                                {8, {0, 0, 1, 1}, 0.1, 1, 2, 3}};
    REQUIRE(write_det(dir + "/det.txt", rows).is_ok());
    auto back = read_det(dir + "/det.txt");
    REQUIRE(back.has_value());
    REQUIRE(back->rows.size() == 2);
    CHECK(back->rows[0].confidence == 0.87654321);
    CHECK(back->rows[1].frame == 8);
    CHECK(back->rows[1].z == 3.0);
    CHECK(back->rows[0].box.left == 1.5);
  }
  SECTION("tracker results") {
    std::vector<TrackRow> rows = {{1, 1, {1, 2, 3, 4}, 0.5, 1}, {1, 2, {5, 6, 7, 8}, 0.25, -1}};
    REQUIRE(write_tracks(dir + "/res.txt", rows).is_ok());
    auto back = read_tracks(dir + "/res.txt", ClassNumbering::kOneBased);
    REQUIRE(back.has_value());
    REQUIRE(back->rows.size() == 2);
    CHECK(back->rows[0].class_id == 1);
    CHECK(back->rows[1].class_id == -1);
    CHECK(back->rows[1].score == 0.25);
  }
}

TEST_CASE("MOT readers accept real-format quirks", "[dataset][mot]") {
  ParseReport report;
  const std::string text =
      "# comment\r\n1, 1, 10, 20, 30, 40, 1, 3, 0.5, extra, fields\r\n\r\n2.0,1,10,20,30,40,1,1.0,1,\r\n"
      "3,2,1,2,3,4\n";
  auto gt = parse_gt(text, "gt.txt", ClassNumbering::kAuto, &report);
  REQUIRE(gt.has_value());
  CHECK(report.bad_rows() == 0);
  CHECK(gt->numbering == ClassNumbering::kOneBased);
  REQUIRE(gt->rows.size() == 3);
  CHECK(gt->rows[0].class_id == 2);
  CHECK(gt->rows[0].visibility == 0.5);
  CHECK(gt->rows[1].frame == 2);
  CHECK(gt->rows[1].class_id == 0);
  CHECK(gt->rows[2].class_id == -1);  // six fields: no class
  CHECK(gt->rows[2].active);

  SECTION("zero-based ids are detected") {
    auto zero = parse_gt("1,1,0,0,1,1,1,0,1\n1,2,0,0,1,1,1,2,1\n", "gt.txt", ClassNumbering::kAuto, &report);
    REQUIRE(zero.has_value());
    CHECK(zero->numbering == ClassNumbering::kZeroBased);
    CHECK(zero->rows[1].class_id == 2);
  }
  SECTION("an empty file has no rows") {
    auto empty = parse_gt("", "gt.txt", ClassNumbering::kAuto, &report);
    REQUIRE(empty.has_value());
    CHECK(empty->rows.empty());
  }
}

TEST_CASE("MOT readers skip and report malformed rows", "[dataset][mot]") {
  ParseReport report;
  const std::string text =
      "1,1,10,20,30,40,1,1,1\n"
      "1,2,10,20\n"
      "x,3,10,20,30,40,1,1,1\n"
      "1,4,10,abc,30,40,1,1,1\n"
      "1,5,10,20,nan,40,1,1,1\n"
      "0,6,10,20,30,40,1,1,1\n"
      "1,7,10,20,30,40,1,9,1\n"
      "1,8,10,20,-3,40,1,1,1\n";
  auto gt = parse_gt(text, "gt.txt", ClassNumbering::kOneBased, &report);
  REQUIRE(gt.has_value());
  REQUIRE(gt->rows.size() == 1);
  CHECK(report.good_rows() == 1);
  CHECK(report.bad_rows() == 7);
  const auto& m = report.messages();
  REQUIRE(m.size() == 7);
  CHECK(m[0] == "gt.txt:2: expected at least 6 fields, got 4");
  CHECK(m[1] == "gt.txt:3: frame (column 1): 'x' is not a number");
  CHECK(m[2] == "gt.txt:4: bb_top (column 4): 'abc' is not a number");
  CHECK(m[3] == "gt.txt:5: bb_width (column 5): non-finite value 'nan'");
  CHECK(m[4] == "gt.txt:6: frame (column 1): '0' is out of range 1..2147483647");
  CHECK(m[5] == "gt.txt:8: negative box size");
  CHECK(m[6] == "gt.txt:7: class_id 9 is not a class in one_based numbering");

  SECTION("det needs the confidence field") {
    ParseReport det_report;
    auto det = parse_det("1,-1,1,2,3,4\n", "det.txt", &det_report);
    REQUIRE(det.has_value());
    CHECK(det->rows.empty());
    REQUIRE(det_report.messages().size() == 1);
    CHECK(det_report.messages()[0] == "det.txt:1: expected at least 7 fields, got 6");
  }
  SECTION("missing file is kNotFound naming the path") {
    auto missing = read_gt("/nonexistent/gt/gt.txt");
    REQUIRE_FALSE(missing.has_value());
    CHECK(missing.status().code() == StatusCode::kNotFound);
    CHECK(missing.status().message().find("/nonexistent/gt/gt.txt") != std::string::npos);
  }
  SECTION("the report keeps only the first N messages but counts all") {
    ParseReport small(2);
    auto again = parse_gt(text, "gt.txt", ClassNumbering::kOneBased, &small);
    REQUIRE(again.has_value());
    CHECK(small.messages().size() == 2);
    CHECK(small.bad_rows() == 7);
    CHECK(small.suppressed_messages() == 5);
  }
}
