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

using usvt::config::Section;

TEST_CASE("config section names its keys under the prefix", "[config][section]") {
  auto reader = ConfigReader::from_string("cluster:\n  dbscan:\n    eps: 2.5\n", "cluster.yaml");
  REQUIRE(reader);
  Section in(*reader, "cluster");
  CHECK(in.key("dbscan.eps") == "cluster.dbscan.eps");
  CHECK(in.has("dbscan.eps"));
  CHECK_FALSE(in.has("dbscan.min_points"));
  CHECK(in.required<double>("dbscan.eps") == 2.5);
  CHECK(in.optional<int>("dbscan.min_points", 5) == 5);
  CHECK(in.ok());
  CHECK(in.first_error().is_ok());
  CHECK(in.status().is_ok());
  CHECK(reader->finish().is_ok());
  Section top(*reader, "");
  CHECK(top.key("cluster") == "cluster");
}

TEST_CASE("config section: an unknown key is rejected with its name and file", "[config][section]") {
  auto reader =
      ConfigReader::from_string("cluster:\n  dbscan:\n    eps: 1.0\n    min_pionts: 3\n", "cluster.yaml");
  REQUIRE(reader);
  Section in(*reader, "cluster");
  (void)in.required<double>("dbscan.eps");
  CHECK(in.ok());  // unknown keys are found by finish(), once every loader has read its keys
  const auto status = reader->finish();
  REQUIRE_FALSE(status.is_ok());
  CHECK_THAT(status.message(), Catch::Contains("cluster.yaml:4: unknown key 'cluster.dbscan.min_pionts'"));
}

TEST_CASE("config section: a missing required key is named with the file", "[config][section]") {
  auto reader = ConfigReader::from_string("cluster:\n  dbscan: {min_points: 3}\n", "cluster.yaml");
  REQUIRE(reader);
  Section in(*reader, "cluster");
  (void)in.required<double>("dbscan.eps");
  (void)in.required<long>("dbscan.min_points");
  REQUIRE_FALSE(in.ok());
  const auto first = in.first_error();
  CHECK(first.code() == usvt::StatusCode::kInvalidArgument);
  CHECK(first.message() == "cluster.yaml: missing required key 'cluster.dbscan.eps'");
  CHECK_FALSE(reader->finish().is_ok());
}

TEST_CASE("config section: a wrong type names key, file:line and value", "[config][section]") {
  auto reader = ConfigReader::from_string("detect:\n  max_detections: many\n", "detect.yaml");
  REQUIRE(reader);
  Section in(*reader, "detect");
  CHECK(in.optional<int>("max_detections", 7) == 7);  // the default is kept
  REQUIRE_FALSE(in.ok());
  CHECK_THAT(in.first_error().message(),
             Catch::Contains("detect.yaml:2: key 'detect.max_detections' must be a integer, got 'many'"));
}

TEST_CASE("config section: the first error is reported first, every one in status()", "[config][section]") {
  auto reader = ConfigReader::from_string("a: 1\ns:\n  x: -1\n  y: text\n  z: 2\n", "s.yaml");
  REQUIRE(reader);
  (void)reader->required<std::string>("missing_before");  // a problem of another section
  Section in(*reader, "s");
  const int x = in.required<int>("x");
  in.require(x >= 0, "x", "must be >= 0");
  (void)in.optional<double>("y", 0.0);
  in.reject("z", "is not allowed here");
  (void)reader->required<int>("a");
  REQUIRE_FALSE(in.ok());
  CHECK(in.first_error().message() == "s.yaml:3: key 's.x' must be >= 0");
  const std::string all = in.status().message();
  CHECK(all.find("s.yaml:3: key 's.x' must be >= 0") == 0);
  CHECK_THAT(all, Catch::Contains("s.yaml:4: key 's.y' must be a number, got 'text'"));
  CHECK_THAT(all, Catch::Contains("s.yaml:5: key 's.z' is not allowed here"));
  CHECK_THAT(all, !Catch::Contains("missing_before"));
  CHECK_THAT(reader->finish().message(), Catch::Contains("missing_before"));
}

TEST_CASE("config problems of nested keys name the key's own line", "[config]") {
  auto reader = ConfigReader::from_string("a:\n  b:\n    c: x\n  d: -1\n", "n.yaml");
  REQUIRE(reader);
  (void)reader->required<double>("a.b.c");
  if (reader->required<int>("a.d") < 0) reader->reject("a.d", "must be >= 0");
  const auto status = reader->finish();
  CHECK_THAT(status.message(), Catch::Contains("n.yaml:3: key 'a.b.c' must be a number, got 'x'"));
  CHECK_THAT(status.message(), Catch::Contains("n.yaml:4: key 'a.d' must be >= 0"));
  CHECK_FALSE(reader->has("a.e"));
  CHECK(reader->finish().message().find("unknown key 'a.e'") == std::string::npos);  // has() inserts nothing
}
