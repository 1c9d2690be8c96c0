#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <catch2/catch.hpp>

#include "text_util.hpp"

using namespace usvt::dataset::detail;

TEST_CASE("number parsing agrees with strtod", "[dataset][text]") {
  double value = 0.0;
  CHECK(parse_double("12", value));
  CHECK(value == 12.0);
  CHECK(parse_double("-3.25e-2", value));
  CHECK(value == -0.0325);
  CHECK(parse_double(".5", value));
  CHECK(value == 0.5);
  CHECK(parse_double("5.", value));
  CHECK(value == 5.0);
  CHECK(parse_double("NaN", value));
  CHECK(std::isnan(value));
  CHECK(parse_double("-inf", value));
  CHECK(std::isinf(value));
  for (const char* bad : {"", ".", "-", "1e", "1e+", "abc", "1.2.3", "0x10", "1,5", "12a", "e5", " "}) {
    INFO(bad);
    CHECK_FALSE(parse_double(bad, value));
  }
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> digits(1, 22);
  std::uniform_int_distribution<int> exponent(-330, 330);
  std::uniform_int_distribution<int> digit(0, 9);
  for (int i = 0; i < 20000; ++i) {
    std::string text;
    if (i % 2 == 0) text += '-';
    const int n = digits(rng);
    const int point = std::uniform_int_distribution<int>(0, n)(rng);
    for (int d = 0; d < n; ++d) {
      if (d == point) text += '.';
      text += static_cast<char>('0' + digit(rng));
    }
    if (i % 3 == 0) text += "e" + std::to_string(i % 6 == 0 ? exponent(rng) : exponent(rng) / 20);
    INFO(text);
    REQUIRE(parse_double(text, value));
    CHECK(value == std::strtod(text.c_str(), nullptr));
  }
}

TEST_CASE("number formatting reads back exactly", "[dataset][text]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> wide(-1e6, 1e6);
  for (int i = 0; i < 20000; ++i) {
    const double d = wide(rng) * std::pow(10.0, (i % 17) - 8);
    std::string text;
    append_double(text, d);
    double back = 0.0;
    INFO(text);
    REQUIRE(parse_double(text, back));
    CHECK(back == d);
    const float f = static_cast<float>(d);
    text.clear();
    append_float(text, f);
    REQUIRE(parse_double(text, back));
    CHECK(static_cast<float>(back) == f);
  }
  std::string text;
  append_double(text, 42.0);
  CHECK(text == "42");
  text.clear();
  append_double(text, 0.1);
  CHECK(text == "0.1");
  text.clear();
  append_float(text, 0.1F);
  CHECK(text == "0.1");
}

TEST_CASE("integers accept integral decimals", "[dataset][text]") {
  int v = 0;
  CHECK(parse_int("7", v));
  CHECK(v == 7);
  CHECK(parse_int("-1", v));
  CHECK(v == -1);
  CHECK(parse_int("3.0", v));
  CHECK(v == 3);
  CHECK_FALSE(parse_int("3.5", v));
  CHECK_FALSE(parse_int("99999999999", v));
  CHECK_FALSE(parse_int("", v));
  CHECK_FALSE(parse_int("nan", v));
}

TEST_CASE("header names are normalised", "[dataset][text]") {
  CHECK(normalize_column_name(" Range (m) ") == "range");
  CHECK(normalize_column_name("\"power\"") == "power");
  CHECK(normalize_column_name("\xEF\xBB\xBFtimestamp") == "timestamp");
  CHECK(normalize_column_name("comp_velocity (ego-compensated m/s)") == "comp_velocity");
  CHECK(is_index_column_name(normalize_column_name("Unnamed: 0")));
  CHECK(is_index_column_name(normalize_column_name("")));
  CHECK(frame_from_file_name("radar/seq/000123.csv") == 123);
  CHECK(frame_from_file_name("radar/seq/scan.csv") == 0);
}
