// The three MOT readers (usvt::dataset's results reader, usvt-eval's TrackEval-style reader, usvt-track's
// offline det.txt reader) read rows with the one row reader of usvt::dataset: the same text is accepted or
// refused by each of them, with the same message for the same field.
#include <catch2/catch.hpp>

#include <string>

#include "det_file.hpp"
#include "usvt/dataset/mot.hpp"
#include "usvt/eval/mot_input.hpp"

namespace {

// What each reader made of one row: accepted, or the message without its "file:line: " prefix.
struct Verdicts {
  std::string dataset, eval, track;
};

std::string after_location(const std::string& message) {
  const auto colon = message.find(": ");
  return colon == std::string::npos ? message : message.substr(colon + 2);
}

// `row`: frame, id, box, score; class and the -1 columns are added per reader as its format has them.
Verdicts read_by_all(const std::string& row) {
  Verdicts v;
  usvt::dataset::ParseReport report;
  auto tracks = usvt::dataset::parse_tracks(row + ",1,-1,-1\n", "res.txt",
                                            usvt::dataset::ClassNumbering::kOneBased, &report);
  REQUIRE(tracks.has_value());
  v.dataset = tracks->rows.size() == 1 ? "ok" : after_location(report.messages().at(0));
  auto file =
      usvt::eval::parse_mot_file(row + ",1,-1,-1\n", "res.txt", 5, usvt::eval::MotFileKind::kDetection);
  v.eval = file.has_value() ? "ok" : after_location(file.status().message());
  const usvt::track::DetFile det = usvt::track::parse_det(row + ",-1,-1,-1,1\n", "det.txt", 0);
  v.track = det.rows == 1 ? "ok" : after_location(det.problems.at(0));
  return v;
}

}  // namespace

TEST_CASE("MOT readers agree on frames and ids written as floats, fractions and ranges", "[eval][input]") {
  for (const char* frame : {"1", "3", "1.0", "1.000000", "1e0", " 2 ", "+4", "005"}) {
    INFO(frame);
    const Verdicts v = read_by_all(std::string(frame) + ",-1,10,20,30,40,0.9");
    CHECK(v.dataset == "ok");
    CHECK(v.eval == "ok");
    CHECK(v.track == "ok");
  }
  const std::pair<const char*, const char*> refused[] = {
      {"1.5", "frame (column 1): '1.5' is not an integer"},
      {"0", "frame (column 1): '0' is out of range 1..2147483647"},
      {"4294967297", "frame (column 1): '4294967297' is out of range 1..2147483647"},
      {"4294967297.000000", "frame (column 1): '4294967297.000000' is out of range 1..2147483647"},
      {"x", "frame (column 1): 'x' is not a number"},
      {"nan", "frame (column 1): 'nan' is not an integer"},
  };
  for (const auto& [frame, message] : refused) {
    INFO(frame);
    const Verdicts v = read_by_all(std::string(frame) + ",-1,10,20,30,40,0.9");
    CHECK(v.dataset == message);
    CHECK(v.eval == message);
    CHECK(v.track == message);
  }
  const Verdicts id = read_by_all("1,-1.5,10,20,30,40,0.9");
  CHECK(id.dataset == "id (column 2): '-1.5' is not an integer");
  CHECK(id.eval == id.dataset);
  CHECK(id.track == id.dataset);
}

TEST_CASE("MOT readers agree on numbers, separators and comments", "[eval][input]") {
  for (const char* row :
       {"1,-1,10.5,2e1,30,40,0.9", "1 , -1 , 10 , 20 , 30 , 40 , 0.9", "1,-1,.5,20,30,40,1"}) {
    INFO(row);
    const Verdicts v = read_by_all(row);
    CHECK(v.dataset == "ok");
    CHECK(v.eval == "ok");
    CHECK(v.track == "ok");
  }
  const Verdicts bad_box = read_by_all("1,-1,10,0x14,30,40,0.9");
  CHECK(bad_box.dataset == "bb_top (column 4): '0x14' is not a number");
  CHECK(bad_box.eval == bad_box.dataset);
  CHECK(bad_box.track == bad_box.dataset);
  const Verdicts infinite = read_by_all("1,-1,10,20,inf,40,0.9");
  CHECK(infinite.dataset == "bb_width (column 5): non-finite value 'inf'");
  CHECK(infinite.eval == infinite.dataset);
  CHECK(infinite.track == infinite.dataset);

  // White-space separated rows, comment lines and trailing commas are read alike.
  const std::string text = "# written by hand\n1 -1 10 20 30 40 0.9 1 -1 -1\n2,-1,10,20,30,40,0.8,1,-1,-1,\n";
  usvt::dataset::ParseReport report;
  auto tracks =
      usvt::dataset::parse_tracks(text, "res.txt", usvt::dataset::ClassNumbering::kOneBased, &report);
  REQUIRE(tracks.has_value());
  CHECK(tracks->rows.size() == 2);
  CHECK(report.clean());
  auto file = usvt::eval::parse_mot_file(text, "res.txt", 2, usvt::eval::MotFileKind::kDetection);
  REQUIRE(file.has_value());
  CHECK(file->rows == 2);
  CHECK(file->frames[0].lines[0] == 2);
  const usvt::track::DetFile det = usvt::track::parse_det(text, "det.txt", 0);
  CHECK(det.rows == 2);
  CHECK(det.refused == 0);
}
