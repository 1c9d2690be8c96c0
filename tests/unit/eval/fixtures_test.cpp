// Every field of every committed fixture equals TrackEval's output (data/README.md says how it was produced).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "usvt/eval/mot_input.hpp"
#include "usvt/eval/trackeval.hpp"

namespace {

using usvt::eval::MetricSet;

std::string data_dir(const std::string& name) {
  return std::string(USVT_SOURCE_DIR) + "/tests/unit/eval/data/" + name;
}

std::map<std::string, std::string> read_config(const std::string& path) {
  std::map<std::string, std::string> config;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) config[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return config;
}

void flatten(const std::string& cls, const std::string& seq, const MetricSet& m,
             std::map<std::string, double>& out) {
  const std::string prefix = cls + "|" + seq + "|";
  for (const auto& f : usvt::eval::summary_fields(m)) {
    const bool is_alpha_mean = f.name == "HOTA" || f.name == "DetA" || f.name == "AssA" ||
                               f.name == "DetRe" || f.name == "DetPr" || f.name == "AssRe" ||
                               f.name == "AssPr" || f.name == "LocA" || f.name == "OWTA";
    if (!is_alpha_mean) out[prefix + f.name] = f.value;
  }
  const auto& h = m.hota;
  const std::pair<const char*, const usvt::eval::AlphaArray*> arrays[] = {
      {"HOTA", &h.hota},    {"DetA", &h.det_a},   {"AssA", &h.ass_a},   {"DetRe", &h.det_re},
      {"DetPr", &h.det_pr}, {"AssRe", &h.ass_re}, {"AssPr", &h.ass_pr}, {"LocA", &h.loc_a},
      {"OWTA", &h.owta},    {"HOTA_TP", &h.tp},   {"HOTA_FN", &h.fn},   {"HOTA_FP", &h.fp}};
  for (const auto& [name, values] : arrays) {
    for (std::size_t k = 0; k < values->size(); ++k) {
      out[prefix + name + "[" + std::to_string(k) + "]"] = (*values)[k];
    }
  }
}

// `inputs`: a folder with the fixture's gt/ and tracker/ in another form (default: the fixture's own).
void check_fixture(const std::string& name, const std::string& inputs = "") {
  const std::string dir = data_dir(name);
  const std::string input_dir = inputs.empty() ? dir : inputs;
  const auto config = read_config(dir + "/config.txt");
  REQUIRE(config.count("benchmark") == 1);
  const std::string benchmark = config.at("benchmark");
  const int first_id = std::stoi(config.at("first_class_id"));
  usvt::eval::ClassScheme scheme = benchmark == "mot17"      ? usvt::eval::mot_challenge_scheme()
                                   : benchmark == "agnostic" ? usvt::eval::usvtrack_scheme(first_id, true)
                                                             : usvt::eval::usvtrack_scheme(first_id);
  usvt::eval::EvalOptions options;
  options.preprocessing = config.at("preprocessing") == "1";

  auto paths = usvt::eval::discover_sequences(input_dir + "/gt", input_dir + "/tracker");
  REQUIRE(paths.has_value());
  auto sequences = usvt::eval::load_sequences(*paths);
  REQUIRE(sequences.has_value());
  auto result = usvt::eval::evaluate(*sequences, scheme, options);
  REQUIRE(result.has_value());

  std::map<std::string, double> ours;
  for (const auto& cr : result->classes) {
    for (std::size_t s = 0; s < result->sequences.size(); ++s) {
      flatten(cr.name, result->sequences[s], cr.per_sequence[s], ours);
    }
    flatten(cr.name, "COMBINED_SEQ", cr.combined, ours);
  }
  if (result->has_class_combinations) {
    flatten("cls_comb_cls_av", "COMBINED_SEQ", result->class_averaged, ours);
    flatten("cls_comb_det_av", "COMBINED_SEQ", result->detection_averaged, ours);
  }

  std::ifstream expected_file(dir + "/expected.txt");
  REQUIRE(expected_file.good());
  std::string key;
  std::string value_text;
  std::size_t compared = 0;
  double worst = 0.0;
  std::string worst_key;
  while (expected_file >> key >> value_text) {
    const double expected = std::stod(value_text);
    const auto it = ours.find(key);
    INFO("field " << key);
    REQUIRE(it != ours.end());
    const double diff = std::fabs(it->second - expected);
    if (diff > worst) {
      worst = diff;
      worst_key = key;
    }
    CHECK(diff <= 1e-9);
    ++compared;
  }
  INFO("worst difference " << worst << " at " << worst_key);
  CHECK(compared == ours.size());
  CHECK(worst <= 1e-9);
}

// Every integer field as BoxMOT writes it ("7" -> "7.000000").
std::string as_floats(const std::string& line) {
  std::string out;
  std::stringstream fields(line);
  std::string field;
  while (std::getline(fields, field, ',')) {
    const bool integer = !field.empty() && field.find_first_not_of("-0123456789") == std::string::npos;
    if (!out.empty()) out += ',';
    out += integer ? field + ".000000" : field;
  }
  return out;
}

// A copy of a fixture's gt/ and tracker/ under the build tree with float columns and seqinfo.ini's
// "seqLength" written "seq length".
std::string float_copy(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path from = data_dir(name);
  const fs::path to = fs::path(USVT_BINARY_DIR) / "test-scratch" / "eval" / (name + "_floats");
  fs::remove_all(to);
  for (const auto& entry : fs::recursive_directory_iterator(from)) {
    const fs::path relative = fs::relative(entry.path(), from);
    const std::string top = relative.begin()->string();
    if (!entry.is_regular_file() || (top != "gt" && top != "tracker")) continue;
    fs::create_directories((to / relative).parent_path());
    std::ifstream in(entry.path());
    std::ofstream out(to / relative);
    const bool seqinfo = entry.path().filename() == "seqinfo.ini";
    for (std::string line; std::getline(in, line);) {
      if (seqinfo && line.rfind("seqLength=", 0) == 0) line = "seq length = " + line.substr(10);
      out << (seqinfo ? line : as_floats(line)) << '\n';
    }
  }
  return to.string();
}

}  // namespace

TEST_CASE("fixtures written with BoxMOT's float columns give TrackEval's values", "[eval][parity][input]") {
  for (const char* name : {"mot17_preprocessed", "usvtrack_one_based"}) {
    INFO(name);
    const std::string copy = float_copy(name);
    std::ifstream gt(copy + "/gt/seq00/gt/gt.txt");
    std::string first;
    REQUIRE(std::getline(gt, first));
    CHECK_THAT(first, Catch::Contains(".000000,"));
    check_fixture(name, copy);
  }
}

TEST_CASE("MOT17 preprocessing fixture equals TrackEval on every field", "[eval][parity]") {
  check_fixture("mot17_preprocessed");
}
TEST_CASE("MOT17 no-preprocessing fixture equals TrackEval on every field", "[eval][parity]") {
  check_fixture("mot17_no_preprocessing");
}
TEST_CASE("MOT17 fixture with many ties equals TrackEval on every field", "[eval][parity]") {
  check_fixture("mot17_long_ties");
}
TEST_CASE("USVTrack per-class fixture (1-based classes) equals the reference", "[eval][parity]") {
  check_fixture("usvtrack_one_based");
}
TEST_CASE("USVTrack per-class fixture (0-based, no preprocessing) equals the reference", "[eval][parity]") {
  check_fixture("usvtrack_zero_based_no_preprocessing");
}
TEST_CASE("USVTrack class-agnostic fixture equals the reference", "[eval][parity]") {
  check_fixture("usvtrack_class_agnostic");
}
