#include <catch2/catch.hpp>

#include "usvt/common/config.hpp"

using usvt::config::ConfigReader;

TEST_CASE("config reads typed values and defaults", "[config]") {
  auto reader = ConfigReader::from_string("tracker:\n  high_thresh: 0.6\n  name: bytetrack\n", "track.yaml");
  REQUIRE(reader);
  CHECK(reader->required<double>("tracker.high_thresh") == Approx(0.6));
  CHECK(reader->required<std::string>("tracker.name") == "bytetrack");
  CHECK(reader->optional<int>("tracker.buffer_frames", 30) == 30);
  CHECK(reader->finish().is_ok());
  CHECK(reader->effective_yaml().find("buffer_frames: 30") != std::string::npos);
}

TEST_CASE("config missing required key names the key", "[config]") {
  auto reader = ConfigReader::from_string("tracker:\n  name: x\n", "track.yaml");
  REQUIRE(reader);
  (void)reader->required<std::string>("tracker.name");
  (void)reader->required<double>("tracker.high_thresh");
  const auto status = reader->finish();
  REQUIRE_FALSE(status.is_ok());
  CHECK(status.message().find("missing required key 'tracker.high_thresh'") != std::string::npos);
  CHECK(status.message().find("track.yaml") != std::string::npos);
}

TEST_CASE("config unknown key is rejected with its line", "[config]") {
  auto reader = ConfigReader::from_string("tracker:\n  name: x\n  hgh_thresh: 0.5\n", "track.yaml");
  REQUIRE(reader);
  (void)reader->required<std::string>("tracker.name");
  const auto status = reader->finish();
  REQUIRE_FALSE(status.is_ok());
  CHECK(status.message().find("track.yaml:3: unknown key 'tracker.hgh_thresh'") != std::string::npos);
}

TEST_CASE("config wrong type names key, line and value", "[config]") {
  auto reader = ConfigReader::from_string("eps_m: abc\nmin_points: -3\n", "cluster.yaml");
  REQUIRE(reader);
  (void)reader->required<double>("eps_m");
  (void)reader->required<unsigned>("min_points");
  const auto status = reader->finish();
  REQUIRE_FALSE(status.is_ok());
  CHECK(status.message().find("cluster.yaml:1: key 'eps_m' must be a number, got 'abc'") !=
        std::string::npos);
  CHECK(status.message().find("key 'min_points' must be a unsigned integer") != std::string::npos);
}

TEST_CASE("config reject records a domain error", "[config]") {
  auto reader = ConfigReader::from_string("eps_m: -1\n", "cluster.yaml");
  REQUIRE(reader);
  if (reader->required<double>("eps_m") <= 0.0) reader->reject("eps_m", "must be > 0");
  const auto status = reader->finish();
  CHECK(status.message().find("cluster.yaml:1: key 'eps_m' must be > 0") != std::string::npos);
}

TEST_CASE("config invalid YAML and missing file are clear errors", "[config]") {
  auto bad = ConfigReader::from_string("a: [1, 2\n", "bad.yaml");
  REQUIRE_FALSE(bad);
  CHECK(bad.status().code() == usvt::StatusCode::kParseError);
  CHECK(bad.status().message().find("bad.yaml") != std::string::npos);
  auto missing = ConfigReader::from_file("/nonexistent/usvt.yaml");
  REQUIRE_FALSE(missing);
  CHECK(missing.status().code() == usvt::StatusCode::kNotFound);
}

TEST_CASE("config subtree accepted for another loader is not unknown", "[config]") {
  auto reader = ConfigReader::from_string("a: 1\nplugin:\n  x: 2\n  y: 3\n", "p.yaml");
  REQUIRE(reader);
  (void)reader->required<int>("a");
  reader->accept_subtree("plugin");
  CHECK(reader->finish().is_ok());
}
