// usvt-track's offline det.txt reader: rows refused with file:line (frames out of range, scores outside
// [0, 1]), exact duplicates counted; the offline command on an empty det.txt exits non-zero with a reason.
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <string>

#include "det_file.hpp"

using usvt::track::DetFile;
using usvt::track::parse_det;

namespace {

DetFile parse(const std::string& text, int class_column = 0) {
  return parse_det(text, "det.txt", class_column);
}

struct Run {
  int status = -1;
  std::string output;
};

// Runs a shell command line, with its stderr, and returns its exit status and output.
Run run(const std::string& command) {
  Run r;
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0)
    r.output.append(buffer, n);
  const int status = ::pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string temp_path(const std::string& name) {
  return "/tmp/usvt_det_file_test_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST_CASE("det.txt: a frame beyond the integer range is refused with file:line, never wrapped", "[track]") {
  const DetFile f = parse("1,-1,10,20,30,40,0.9\n4294967297,-1,10,20,30,40,0.9\n2,-1,1,2,3,4,0.5\n");
  CHECK(f.rows == 2);
  CHECK(f.refused == 1);
  CHECK(f.last_frame == 2);
  CHECK(f.frames.at(1).size() == 1);  // frame 1 got no second detection from the wrapped row
  REQUIRE(f.problems.size() == 1);
  CHECK_THAT(f.problems[0], Catch::StartsWith("det.txt:2: frame (column 1): '4294967297' is out of range"));
}

TEST_CASE("det.txt: frames that are not integers >= 1 are refused", "[track]") {
  const DetFile f =
      parse("0,-1,1,2,3,4,0.5\n1.5,-1,1,2,3,4,0.5\n-3,-1,1,2,3,4,0.5\n3.000000,-1,1,2,3,4,0.5\n");
  CHECK(f.refused == 3);
  CHECK(f.rows == 1);
  CHECK(f.frames.count(3) == 1);  // an integral decimal as float writers give it is a frame
  CHECK_THAT(f.problems[1], Catch::StartsWith("det.txt:2:") && Catch::Contains("not an integer"));
}

TEST_CASE("det.txt: a score outside [0, 1] is refused with file:line", "[track]") {
  const DetFile f =
      parse("1,-1,1,2,3,4,7.5\n1,-1,1,2,3,4,-0.1\n1,-1,1,2,3,4,1\n1,-1,1,2,3,4,0\n1,-1,1,2,3,4,nan\n");
  CHECK(f.rows == 2);
  CHECK(f.refused == 3);
  CHECK_THAT(f.problems[0], Catch::Equals("det.txt:1: conf (column 7): score 7.5 is outside [0, 1]"));
  CHECK_THAT(f.problems[1], Catch::StartsWith("det.txt:2: conf (column 7): score -0.1"));
  CHECK(f.problems[2] == "det.txt:5: conf (column 7): non-finite value 'nan'");
}

TEST_CASE("det.txt: exact duplicate rows are counted with the first one's lines", "[track]") {
  const std::string row_a = "1,-1,10,20,30,40,0.9\n", row_b = "1,-1,50,20,30,40,0.8\n";
  const DetFile f = parse("# comment\n" + row_a + row_b + row_a + row_b + row_a);
  CHECK(f.rows == 5);  // tracked as given
  CHECK(f.duplicates == 3);
  CHECK(f.first_duplicate == "det.txt:4 repeats line 2");
  CHECK(f.frames.at(1).size() == 5);
  const DetFile distinct = parse(row_a + row_b);
  CHECK(distinct.duplicates == 0);
}

TEST_CASE("det.txt: classes from the 11th field or a chosen column", "[track]") {
  const DetFile f =
      parse("1,-1,1,2,3,4,0.5,-1,-1,-1,2\n1,-1,1,2,3,4,0.5,-1,-1,-1,0\n1,-1,1,2,3,4,0.5,-1,-1,-1,-1\n");
  REQUIRE(f.rows == 2);
  CHECK(f.frames.at(1)[0].class_id == 1);  // one-based boat -> zero-based 1
  CHECK(f.frames.at(1)[1].class_id == 0);  // -1: none
  CHECK_THAT(f.problems.at(0), Catch::StartsWith("det.txt:2: class (column 11)"));
  const DetFile c = parse("1,-1,1,2,3,4,0.5,2\n1,-1,1,2,3,4,0.5\n", 8);
  CHECK(c.rows == 1);
  CHECK(c.frames.at(1)[0].class_id == 2);
  CHECK_THAT(c.problems.at(0), Catch::Contains("no field 8"));
}

TEST_CASE("usvt-track offline: an empty det.txt is an error with a reason, refused rows are named",
          "[track]") {
  const std::string exe = std::string(USVT_BINARY_DIR) + "/services/track/usvt-track";
  const std::string det = temp_path("det.txt"), out = temp_path("tracks.txt");
  { std::ofstream(det) << "# only a comment\n\n"; }
  const Run empty = run(exe + " --det " + det + " --out " + out);
  CHECK(empty.status == 1);
  CHECK_THAT(empty.output, Catch::Contains(det + ": no detection rows (empty file): nothing to track"));
  { std::ofstream(det) << "4294967297,-1,1,2,3,4,0.5\n1,-1,1,2,3,4,7.5\n"; }
  const Run refused = run(exe + " --det " + det + " --out " + out);
  CHECK(refused.status == 1);
  CHECK_THAT(refused.output, Catch::Contains(det + ":1: frame (column 1)") &&
                                 Catch::Contains(det + ":2: conf (column 7)") &&
                                 Catch::Contains("no detection rows usable (2 refused)"));
  { std::ofstream(det) << "1,-1,10,20,30,40,0.9\n1,-1,10,20,30,40,0.9\n2,-1,10,20,30,40,0.9\n"; }
  const Run duplicated = run(exe + " --det " + det + " --out " + out);
  CHECK(duplicated.status == 0);
  CHECK_THAT(duplicated.output,
             Catch::Contains("1 exact duplicate rows (first: " + det + ":2 repeats line 1)"));
  std::remove(det.c_str());
  std::remove(out.c_str());
}

TEST_CASE("usvt-track offline: a tracks file that cannot be written is an error naming it and errno",
          "[track]") {
  const std::string exe = std::string(USVT_BINARY_DIR) + "/services/track/usvt-track";
  const std::string det = temp_path("det_full.txt");
  { std::ofstream(det) << "1,-1,10,20,30,40,0.9\n2,-1,10,20,30,40,0.9\n3,-1,10,20,30,40,0.9\n"; }
  const Run full = run(exe + " --det " + det + " --out /dev/full");
  CHECK(full.status == 2);
  CHECK_THAT(full.output, Catch::Contains("error while writing '/dev/full': No space left on device"));
  const Run missing = run(exe + " --det " + det + " --out /nonexistent/dir/tracks.txt");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.output,
             Catch::Contains("cannot write '/nonexistent/dir/tracks.txt': No such file or directory"));
  std::remove(det.c_str());
}
