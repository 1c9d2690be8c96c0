// The MOT row reader every MOT reader is built on: data lines and their numbers, field splitting (commas, or
// white space on a line without a comma), trimming, trailing separators, and the field readers' messages.
#include <catch2/catch.hpp>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/dataset/mot_rows.hpp"

using namespace usvt::dataset;

namespace {

// Every data line as (line number, fields).
std::vector<std::pair<std::size_t, std::vector<std::string>>> lines_of(const std::string& text) {
  std::vector<std::pair<std::size_t, std::vector<std::string>>> out;
  MotLineReader reader(text);
  MotLine line;
  while (reader.next(line))
    out.emplace_back(line.number, std::vector<std::string>(line.fields.begin(), line.fields.end()));
  return out;
}

// The first data line of `text`; its fields view `text`, here always a string literal.
MotLine line_of(std::string_view text) {
  MotLineReader reader(text);
  MotLine line;
  REQUIRE(reader.next(line));
  return line;
}

}  // namespace

TEST_CASE("MOT lines: blank and comment lines are skipped, line numbers count every line", "[dataset][mot]") {
  const auto lines = lines_of("# header\r\n\r\n1,2,3\r\n   \n  # indented comment\n4,5,6");
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].first == 3);
  CHECK(lines[0].second == std::vector<std::string>{"1", "2", "3"});
  CHECK(lines[1].first == 6);  // the last line has no line end
  CHECK(lines[1].second == std::vector<std::string>{"4", "5", "6"});
  CHECK(lines_of("").empty());
  CHECK(lines_of("\n\n# only comments\n").empty());
}

TEST_CASE("MOT lines: commas separate, else white space; fields are trimmed", "[dataset][mot]") {
  CHECK(lines_of(" 1 , 2,\t3 \n")[0].second == std::vector<std::string>{"1", "2", "3"});
  CHECK(lines_of("1 2\t\t3   4\n")[0].second == std::vector<std::string>{"1", "2", "3", "4"});
  // A line with a comma is split on commas only: "1 2" stays one (bad) field.
  CHECK(lines_of("1 2,3\n")[0].second == std::vector<std::string>{"1 2", "3"});
  // Empty fields inside the line stay (a missing value), trailing ones go (a trailing comma).
  CHECK(lines_of("1,,3,,\n")[0].second == std::vector<std::string>{"1", "", "3"});
  CHECK(lines_of("1,2,3, , ,\r\n")[0].second == std::vector<std::string>{"1", "2", "3"});
}

TEST_CASE("MOT lines: the text of a line is kept without its line end", "[dataset][mot]") {
  MotLineReader reader("a,b\r\nc,d\n");
  MotLine line;
  REQUIRE(reader.next(line));
  CHECK(line.text == "a,b");
  REQUIRE(reader.next(line));
  CHECK(line.text == "c,d");
  CHECK(line.number == 2);
  CHECK_FALSE(reader.next(line));
  CHECK_FALSE(reader.next(line));
}

TEST_CASE("MOT fields: the head of a row, integral floats accepted, fractions refused", "[dataset][mot]") {
  MotHead head;
  std::string why;
  REQUIRE(read_mot_head(line_of("3.000000,-1.000000,1.5,2.5,30,40\n"), head, why));
  CHECK(head.frame == 3);
  CHECK(head.id == -1);
  CHECK(head.box.left == 1.5);
  CHECK(head.box.height == 40.0);
  REQUIRE(read_mot_head(line_of("2147483647 7 0 0 -1 -2\n"), head, why));  // no sign check on boxes
  CHECK(head.frame == 2147483647U);
  CHECK(head.box.width == -1.0);

  CHECK_FALSE(read_mot_head(line_of("1.5,1,0,0,1,1\n"), head, why));
  CHECK(why == "frame (column 1): '1.5' is not an integer");
  CHECK_FALSE(read_mot_head(line_of("0,1,0,0,1,1\n"), head, why));
  CHECK(why == "frame (column 1): '0' is out of range 1..2147483647");
  CHECK_FALSE(read_mot_head(line_of("4294967297.0,1,0,0,1,1\n"), head, why));
  CHECK(why == "frame (column 1): '4294967297.0' is out of range 1..2147483647");
  CHECK_FALSE(read_mot_head(line_of("1,2.5,0,0,1,1\n"), head, why));
  CHECK(why == "id (column 2): '2.5' is not an integer");
  CHECK_FALSE(read_mot_head(line_of("1,1,0,0x10,1,1\n"), head, why));
  CHECK(why == "bb_top (column 4): '0x10' is not a number");
  CHECK_FALSE(read_mot_head(line_of("1,1,0,0,inf,1\n"), head, why));
  CHECK(why == "bb_width (column 5): non-finite value 'inf'");
}

TEST_CASE("MOT fields: counts, numbers and ranged integers name the column", "[dataset][mot]") {
  const MotLine line = line_of("1,-1,0,0,1,1,0.75,4,nan\n");
  std::string why;
  CHECK(mot_has_fields(line, 9, why));
  CHECK_FALSE(mot_has_fields(line, 10, why));
  CHECK(why == "expected at least 10 fields, got 9");
  double value = 0.0;
  REQUIRE(mot_number(line, 6, "conf", value, why));
  CHECK(value == 0.75);
  CHECK_FALSE(mot_number(line, 8, "z", value, why));
  CHECK(why == "z (column 9): non-finite value 'nan'");
  int cls = 0;
  REQUIRE(mot_integer(line, 7, "class", 0, 4, cls, why));
  CHECK(cls == 4);
  CHECK_FALSE(mot_integer(line, 7, "class", -1, 3, cls, why));
  CHECK(why == "class (column 8): '4' is out of range -1..3");
  // The range is clamped to int.
  CHECK_FALSE(mot_integer(line_of("3000000000\n"), 0, "id", std::numeric_limits<std::int64_t>::min(),
                          std::numeric_limits<std::int64_t>::max(), cls, why));
  CHECK(why == "id (column 1): '3000000000' is out of range -2147483648..2147483647");
}
