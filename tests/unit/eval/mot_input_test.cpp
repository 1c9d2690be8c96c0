// Bad input gives a clear error naming file and line; good variants parse.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "usvt/eval/mot_input.hpp"
#include "usvt/eval/trackeval.hpp"

namespace {

using usvt::eval::MotFileKind;
using usvt::eval::parse_mot_file;

std::string error_of(const std::string& text, MotFileKind kind = MotFileKind::kGroundTruth, int frames = 5) {
  auto result = parse_mot_file(text, "seq/gt.txt", frames, kind);
  REQUIRE_FALSE(result.has_value());
  CHECK(result.status().code() == usvt::StatusCode::kParseError);
  return result.status().message();
}

}  // namespace

TEST_CASE("a malformed number names its file and line", "[eval][input]") {
  CHECK_THAT(error_of("1,1,0,0,10,10,1,1,1\n2,1,0,x,10,10,1,1,1\n"), Catch::StartsWith("seq/gt.txt:2:"));
  CHECK(error_of("1,1,0,0,10,nan,1,1,1\n") == "seq/gt.txt:1: bb_height (column 6): non-finite value 'nan'");
}

TEST_CASE("too few fields is an error", "[eval][input]") {
  CHECK(error_of("1,1,0,0,10,10,1\n") ==
        "seq/gt.txt:1: expected at least 8 fields, got 7 (frame,id,left,top,width,height,active,class)");
  CHECK_THAT(error_of("1,1,0,0,10\n", MotFileKind::kTracker), Catch::Contains("expected at least 6 fields"));
}

TEST_CASE("an id given twice in one frame is an error at its second line", "[eval][input]") {
  const std::string message = error_of("1,4,0,0,10,10,1,1,1\n2,4,0,0,10,10,1,1,1\n2,4,5,5,10,10,1,1,1\n");
  CHECK_THAT(message, Catch::StartsWith("seq/gt.txt:3:") && Catch::Contains("first at line 2"));
}

TEST_CASE("frames outside 1..seqLength or not integral are errors naming the column", "[eval][input]") {
  CHECK_THAT(error_of("6,1,0,0,10,10,1,1,1\n"), Catch::Contains("beyond seqLength 5"));
  CHECK(error_of("0,1,0,0,10,10,1,1,1\n") ==
        "seq/gt.txt:1: frame (column 1): '0' is out of range 1..2147483647");
  CHECK(error_of("1.5,1,0,0,10,10,1,1,1\n") == "seq/gt.txt:1: frame (column 1): '1.5' is not an integer");
  // 4294967297 = 2^32 + 1 must not wrap to frame 1.
  CHECK(error_of("1,1,0,0,10,10,1,1,1\n4294967297,1,0,0,10,10,1,1,1\n") ==
        "seq/gt.txt:2: frame (column 1): '4294967297' is out of range 1..2147483647");
  CHECK(error_of("4294967297.000000,1,0,0,10,10,1,1,1\n") ==
        "seq/gt.txt:1: frame (column 1): '4294967297.000000' is out of range 1..2147483647");
  CHECK_THAT(error_of("x,1,0,0,10,10,1,1,1\n"), Catch::EndsWith("frame (column 1): 'x' is not a number"));
}

TEST_CASE("integral columns written as floats are read as TrackEval reads them", "[eval][input]") {
  // BoxMOT writes every column as a float; TrackEval takes the frame as int(float(text)).
  auto file = parse_mot_file(
      "1.000000,1.000000,137.38,42.50,20.00,10.00,1.000000,2.000000,1.000000\n"
      "01,2,0,0,10,10,0.000000,1e0,1\n",
      "seq/gt.txt", 1, MotFileKind::kGroundTruth);
  REQUIRE(file.has_value());
  REQUIRE(file->frames[0].ids.size() == 2);
  CHECK(file->frames[0].ids[0] == 1);
  CHECK(file->frames[0].classes[0] == 2);
  CHECK(file->frames[0].zero_marked[0] == 1);
  CHECK(file->frames[0].boxes[0].left == 137.38);
  CHECK(file->frames[0].zero_marked[1] == 0);
  CHECK(file->frames[0].classes[1] == 1);
  auto tracker = parse_mot_file("1.000000,3.000000,5.0,6.0,10.0,10.0,0.9,1.000000,-1.000000,-1.000000\n",
                                "t.txt", 1, MotFileKind::kTracker);
  REQUIRE(tracker.has_value());
  CHECK(tracker->frames[0].ids[0] == 3);
  CHECK(tracker->frames[0].classes[0] == 1);
}

TEST_CASE("negative ids are rejected except in detection files", "[eval][input]") {
  CHECK_THAT(error_of("1,-1,0,0,10,10,0.5\n", MotFileKind::kTracker), Catch::Contains("negative id"));
  auto det = parse_mot_file("1,-1,0,0,10,10,0.5\n1,-1,5,5,10,10,0.4\n", "d.txt", 1, MotFileKind::kDetection);
  REQUIRE(det.has_value());
  CHECK(det->frames[0].ids.size() == 2);
}

TEST_CASE("spaces, CRLF, blank lines, trailing commas and whitespace separators are accepted",
          "[eval][input]") {
  auto file = parse_mot_file("1, 3, 0, 0, 10, 10, 1, 1, 1,\r\n\r\n2 3 1 1 10 10 1 2 0.5\n", "seq/gt.txt", 2,
                             MotFileKind::kGroundTruth);
  REQUIRE(file.has_value());
  CHECK(file->rows == 2);
  CHECK(file->frames[1].classes[0] == 2);
  CHECK(file->frames[1].lines[0] == 3);
  CHECK(file->has_class_column);
}

TEST_CASE("non-integral ids, active flags and classes are refused, not truncated", "[eval][input]") {
  CHECK(error_of("1,3.7,0,0,10,10,1,1,1\n") == "seq/gt.txt:1: id (column 2): '3.7' is not an integer");
  CHECK(error_of("1,3,0,0,10,10,0.5,1,1\n") == "seq/gt.txt:1: active (column 7): '0.5' is not an integer");
  CHECK(error_of("1,3,0,0,10,10,1,1.9,1\n") == "seq/gt.txt:1: class (column 8): '1.9' is not an integer");
  CHECK(error_of("1,3,0,0,10,10,0.9,1.5\n", MotFileKind::kTracker) ==
        "seq/gt.txt:1: class (column 8): '1.5' is not an integer");
  CHECK(error_of("1,3,0,x,10,10,1,1,1\n") == "seq/gt.txt:1: bb_top (column 4): 'x' is not a number");
}

TEST_CASE("tracker files without a class column get class 1", "[eval][input]") {
  auto file = parse_mot_file("1,3,0,0,10,10,0.7\n", "t", 1, MotFileKind::kTracker);
  REQUIRE(file.has_value());
  CHECK(file->frames[0].classes[0] == 1);
  CHECK_FALSE(file->has_class_column);
  CHECK(file->frames[0].confidences[0] == 0.7);
}

TEST_CASE("seqLength is read from the Sequence section, case-insensitively", "[eval][input]") {
  auto length = usvt::eval::parse_seq_length("[Sequence]\nname=a\nSEQLENGTH = 42\n", "a/seqinfo.ini");
  REQUIRE(length.has_value());
  CHECK(*length == 42);
  auto missing = usvt::eval::parse_seq_length("[Other]\nseqLength=3\n", "b/seqinfo.ini");
  REQUIRE_FALSE(missing.has_value());
  CHECK_THAT(missing.status().message(), Catch::Contains("b/seqinfo.ini"));
  auto bad = usvt::eval::parse_seq_length("[Sequence]\nseqLength=ten\n", "c/seqinfo.ini");
  REQUIRE_FALSE(bad.has_value());
  CHECK_THAT(bad.status().message(), Catch::StartsWith("c/seqinfo.ini:2:"));
}

TEST_CASE("seqLength keys as other tools write them are read, or the keys there are named", "[eval][input]") {
  for (const char* key : {"seqLength", "SeqLength", "seq length", "Seq_Length"}) {
    INFO(key);
    auto length =
        usvt::eval::parse_seq_length(std::string("[sequence]\nname=a\n") + key + ": 7.000000\n", "s");
    REQUIRE(length.has_value());
    CHECK(*length == 7);
  }
  auto fractional = usvt::eval::parse_seq_length("[Sequence]\nseqLength=7.5\n", "s");
  REQUIRE_FALSE(fractional.has_value());
  CHECK(fractional.status().message() == "s:2: seqLength '7.5' is not a non-negative integer");
  auto missing = usvt::eval::parse_seq_length("[Sequence]\nname=a\nlength=7\n", "s");
  REQUIRE_FALSE(missing.has_value());
  CHECK(missing.status().message() ==
        "s: no seqLength in a [Sequence] section (keys there: 'name', 'length')");
}

TEST_CASE("sequence discovery finds the USVTrack layout and reports missing tracker files", "[eval][input]") {
  const std::string data = std::string(USVT_SOURCE_DIR) + "/tests/unit/eval/data/mot17_preprocessed";
  auto found = usvt::eval::discover_sequences(data + "/gt", data + "/tracker");
  REQUIRE(found.has_value());
  CHECK(found->size() == 3);
  CHECK(found->front().name == "seq00");
  auto missing = usvt::eval::discover_sequences(data + "/gt", data + "/gt");
  REQUIRE_FALSE(missing.has_value());
  CHECK_THAT(missing.status().message(), Catch::Contains("tracker file not found for sequence seq00"));
}

TEST_CASE("the USVTrack dataset layout images/<split>/<seq> is found", "[eval][input]") {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(USVT_BINARY_DIR) / "eval_layout_test";
  fs::remove_all(root);
  const fs::path seq = root / "images" / "test" / "harbour01";
  fs::create_directories(seq / "gt");
  fs::create_directories(root / "results");
  std::ofstream(seq / "seqinfo.ini") << "[Sequence]\nname=harbour01\nseqLength=2\n";
  std::ofstream(seq / "gt" / "gt.txt") << "1,1,0,0,10,10,1,0,1\n2,1,0,0,10,10,1,2,1\n";
  std::ofstream(root / "results" / "harbour01.txt") << "1,1,0,0,10,10,0.9,0,-1,-1\n";
  auto found = usvt::eval::discover_sequences(root.string(), (root / "results").string(), "test");
  REQUIRE(found.has_value());
  REQUIRE(found->size() == 1);
  CHECK(found->front().gt == (seq / "gt" / "gt.txt").string());
  auto loaded = usvt::eval::load_sequences(*found);
  REQUIRE(loaded.has_value());
  bool ambiguous = true;
  auto first_id = usvt::eval::detect_first_class_id(*loaded, ambiguous);
  REQUIRE(first_id.has_value());
  CHECK(*first_id == 0);
  CHECK_FALSE(ambiguous);
  auto none = usvt::eval::discover_sequences(root.string(), (root / "results").string(), "train");
  CHECK_FALSE(none.has_value());
  // A sequence folder without gt: the message names the missing file.
  fs::create_directories(root / "images" / "test" / "harbour02");
  auto no_gt =
      usvt::eval::discover_sequences(root.string(), (root / "results").string(), "test", {"harbour02"});
  REQUIRE_FALSE(no_gt.has_value());
  CHECK(no_gt.status().message() == "sequence harbour02: '" +
                                        (root / "images" / "test" / "harbour02" / "gt" / "gt.txt").string() +
                                        "' is missing");
  fs::remove(seq / "seqinfo.ini");
  auto no_seqinfo = usvt::eval::load_sequences(*found);
  REQUIRE_FALSE(no_seqinfo.has_value());
  CHECK_THAT(no_seqinfo.status().message(), Catch::Contains((seq / "seqinfo.ini").string()));
  fs::remove_all(root);
}

TEST_CASE("class numbering detection rejects gt that mixes 0 and 3", "[eval][input]") {
  usvt::eval::SequenceInput s;
  s.name = "m";
  s.num_frames = 1;
  auto gt =
      parse_mot_file("1,1,0,0,10,10,1,0,1\n1,2,20,0,10,10,1,3,1\n", "m/gt.txt", 1, MotFileKind::kGroundTruth);
  REQUIRE(gt.has_value());
  s.gt = *gt;
  bool ambiguous = false;
  auto first_id = usvt::eval::detect_first_class_id({s}, ambiguous);
  REQUIRE_FALSE(first_id.has_value());
  CHECK_THAT(first_id.status().message(), Catch::Contains("m/gt.txt:1") && Catch::Contains("m/gt.txt:2"));
}
