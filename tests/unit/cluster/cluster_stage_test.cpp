// Cluster stage: configuration, pre-filters, per-cluster features, the offline CLI.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "usvt/cluster/clusterer.hpp"
#include "usvt/common/config.hpp"

namespace {

using usvt::RadarCluster;
using usvt::RadarPoint;
using usvt::cluster::ClusterConfig;
using usvt::cluster::Clusterer;

constexpr double kPi = 3.14159265358979323846;

usvt::Expected<ClusterConfig> load(const std::string& yaml) {
  auto reader = usvt::config::ConfigReader::from_string(yaml, "test.yaml");
  REQUIRE(reader.has_value());
  return usvt::cluster::load_cluster_config(*reader, "cluster");
}

RadarPoint point_at(double x, double y, double z = 0.0, double power = 10.0) {
  RadarPoint p;
  p.x_m = static_cast<float>(x);
  p.y_m = static_cast<float>(y);
  p.z_m = static_cast<float>(z);
  p.range_m = static_cast<float>(std::sqrt(x * x + y * y + z * z));
  p.azimuth_deg = static_cast<float>(std::atan2(y, x) * 180.0 / kPi);
  p.power_db = static_cast<float>(power);
  return p;
}

ClusterConfig basic_config(double eps = 1.0, std::size_t min_points = 2) {
  ClusterConfig c;
  c.dbscan = {eps, min_points};
  return c;
}

}  // namespace

TEST_CASE("config loads eps, min points, weights and velocity feature", "[cluster][config]") {
  auto c = load(
      "cluster:\n  dbscan: {eps: 2.0, min_points: 4}\n  features: {weight_z: 0.25, velocity: doppler}\n");
  REQUIRE(c.has_value());
  CHECK(c->dbscan.eps == 2.0);
  CHECK(c->dbscan.min_samples == 4);
  CHECK(c->features.weight_z == 0.25);
  CHECK(c->features.velocity == usvt::cluster::VelocityFeature::kDoppler);
}

TEST_CASE("config rejects eps <= 0 naming the key", "[cluster][config]") {
  for (const char* eps : {"0", "-1.5"}) {
    auto c = load(std::string("cluster:\n  dbscan: {eps: ") + eps + ", min_points: 3}\n");
    REQUIRE_FALSE(c.has_value());
    CHECK_THAT(c.status().message(), Catch::Contains("cluster.dbscan.eps") && Catch::Contains("> 0"));
  }
}

TEST_CASE("config rejects min points < 1 naming the key", "[cluster][config]") {
  auto c = load("cluster:\n  dbscan: {eps: 1.0, min_points: 0}\n");
  REQUIRE_FALSE(c.has_value());
  CHECK_THAT(c.status().message(), Catch::Contains("cluster.dbscan.min_points"));
}

TEST_CASE("config names a missing required key and a bad velocity feature", "[cluster][config]") {
  auto missing = load("cluster:\n  dbscan: {min_points: 3}\n");
  REQUIRE_FALSE(missing.has_value());
  CHECK_THAT(missing.status().message(), Catch::Contains("cluster.dbscan.eps"));
  auto bad = load("cluster:\n  dbscan: {eps: 1.0, min_points: 3}\n  features: {velocity: speed}\n");
  REQUIRE_FALSE(bad.has_value());
  CHECK_THAT(bad.status().message(), Catch::Contains("cluster.features.velocity"));
}

TEST_CASE("deployed cluster.yaml loads", "[cluster][config]") {
  auto reader =
      usvt::config::ConfigReader::from_file(std::string(USVT_SOURCE_DIR) + "/deploy/config/cluster.yaml");
  REQUIRE(reader.has_value());
  auto c = usvt::cluster::load_cluster_config(*reader, "cluster");
  REQUIRE(c.has_value());
  CHECK(reader->finish().is_ok());
}

TEST_CASE("offline defaults are the deployed cluster.yaml's DBSCAN settings without pre-filters",
          "[cluster][config]") {
  auto reader =
      usvt::config::ConfigReader::from_file(std::string(USVT_SOURCE_DIR) + "/deploy/config/cluster.yaml");
  REQUIRE(reader.has_value());
  auto deployed = usvt::cluster::load_cluster_config(*reader, "cluster");
  REQUIRE(deployed.has_value());
  const usvt::cluster::ClusterConfig defaults = usvt::cluster::offline_defaults();
  CHECK(defaults.dbscan.eps == deployed->dbscan.eps);
  CHECK(defaults.dbscan.min_samples == deployed->dbscan.min_samples);
  CHECK(defaults.features.weight_x == deployed->features.weight_x);
  CHECK(defaults.features.weight_y == deployed->features.weight_y);
  CHECK(defaults.features.weight_z == deployed->features.weight_z);
  CHECK(defaults.features.velocity == usvt::cluster::VelocityFeature::kNone);
  const usvt::cluster::PreFilterConfig off;
  CHECK(defaults.filter.min_range_m == off.min_range_m);
  CHECK(defaults.filter.max_azimuth_deg == off.max_azimuth_deg);
  CHECK_FALSE(defaults.filter.outlier.enabled);
}

TEST_CASE("velocity feature names are read alike by the config and the command line", "[cluster][config]") {
  using usvt::cluster::VelocityFeature;
  CHECK(usvt::cluster::velocity_feature_from_string("none") == VelocityFeature::kNone);
  CHECK(usvt::cluster::velocity_feature_from_string("comp") == VelocityFeature::kCompensated);
  CHECK(usvt::cluster::velocity_feature_from_string("comp_velocity") == VelocityFeature::kCompensated);
  CHECK(usvt::cluster::velocity_feature_from_string("doppler") == VelocityFeature::kDoppler);
  CHECK_FALSE(usvt::cluster::velocity_feature_from_string("speed").has_value());
  CHECK_FALSE(usvt::cluster::velocity_feature_from_string("").has_value());
}

TEST_CASE("NaN and inf points are dropped, counted and labelled -1", "[cluster][filter]") {
  std::vector<RadarPoint> pts = {point_at(0, 0), point_at(0.5, 0), point_at(1.0, 0)};
  pts.push_back(point_at(0.2, 0));
  pts.back().x_m = std::nanf("");
  pts.push_back(point_at(0.3, 0));
  pts.back().power_db = INFINITY;
  Clusterer clusterer(basic_config());
  const auto out = clusterer.cluster_points(pts);
  CHECK(out.labels == std::vector<int>{0, 0, 0, -1, -1});
  CHECK(out.filtered_points == 2);
  CHECK(clusterer.health().non_finite_dropped == 2);
  CHECK(out.clusters.size() == 1);
  CHECK(out.clusters[0].point_count == 3);
}

TEST_CASE("range, field-of-view and power gates remove points", "[cluster][filter]") {
  ClusterConfig cfg = basic_config(1.0, 1);
  cfg.filter.max_range_m = 50.0;
  cfg.filter.min_azimuth_deg = -45.0;
  cfg.filter.max_azimuth_deg = 45.0;
  cfg.filter.min_power_db = 5.0;
  const std::vector<RadarPoint> pts = {point_at(10, 0), point_at(60, 0), point_at(0, 10),
                                       point_at(20, 0, 0, 1.0)};
  Clusterer clusterer(cfg);
  const auto out = clusterer.cluster_points(pts);
  CHECK(out.labels == std::vector<int>{0, -1, -1, -1});
  CHECK(clusterer.health().range_gated == 1);
  CHECK(clusterer.health().fov_gated == 1);
  CHECK(clusterer.health().power_gated == 1);
}

TEST_CASE("statistical outlier removal drops isolated water clutter", "[cluster][filter]") {
  ClusterConfig cfg = basic_config(1.0, 3);
  cfg.filter.outlier.enabled = true;
  cfg.filter.outlier.mean_k = 4;
  cfg.filter.outlier.stddev_mul = 1.0;
  std::vector<RadarPoint> pts;
  for (int i = 0; i < 20; ++i)
    pts.push_back(point_at(30.0 + 0.1 * (i % 5), 0.1 * (i / 5)));
  pts.push_back(point_at(80.0, 40.0));
  pts.push_back(point_at(5.0, -30.0));
  Clusterer clusterer(cfg);
  const auto out = clusterer.cluster_points(pts);
  CHECK(clusterer.health().outliers_removed >= 2);
  CHECK(out.labels[20] == -1);
  CHECK(out.labels[21] == -1);
  CHECK(out.labels[0] == 0);
}

TEST_CASE("centroid, range, azimuth, power and oriented extent", "[cluster][features]") {
  // Points along a 10 m line at 30 deg, 1 m wide, centred at (40, 30).
  std::vector<RadarPoint> pts;
  const double yaw = 30.0 * kPi / 180.0;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 1; ++j) {
      const double u = i - 5.0, v = j - 0.5;
      pts.push_back(point_at(40 + u * std::cos(yaw) - v * std::sin(yaw),
                             30 + u * std::sin(yaw) + v * std::cos(yaw), 1.0, 10.0 + j * 4));
    }
  }
  std::vector<std::uint32_t> members(pts.size());
  for (std::uint32_t i = 0; i < members.size(); ++i)
    members[i] = i;
  const RadarCluster c = usvt::cluster::compute_cluster_features(pts, members, 7, {});
  CHECK(c.id == 7);
  CHECK(c.point_count == 22);
  CHECK(c.centroid_x_m == Approx(40.0).margin(1e-4));
  CHECK(c.centroid_y_m == Approx(30.0).margin(1e-4));
  CHECK(c.range_m == Approx(std::sqrt(2500.0 + 1.0)).margin(1e-3));
  CHECK(c.azimuth_deg == Approx(std::atan2(30.0, 40.0) * 180.0 / kPi).margin(1e-3));
  CHECK(c.mean_power_db == Approx(12.0));
  CHECK(c.max_power_db == Approx(14.0));
  CHECK(c.extent_length_m == Approx(10.0).margin(1e-3));
  CHECK(c.extent_width_m == Approx(1.0).margin(1e-3));
  CHECK(c.extent_yaw_deg == Approx(30.0).margin(1e-2));
}

TEST_CASE("2D velocity is recovered from radial velocities spread in azimuth", "[cluster][features]") {
  const double vx = 3.0, vy = -2.0;
  std::vector<RadarPoint> pts;
  for (int i = 0; i < 12; ++i) {
    const double az = (-20.0 + 4.0 * i) * kPi / 180.0;
    RadarPoint p = point_at(20 * std::cos(az), 20 * std::sin(az));
    const double noise = (i % 2 == 0 ? 0.05 : -0.05);
    p.comp_velocity_mps = static_cast<float>(std::cos(az) * vx + std::sin(az) * vy + noise);
    p.flags = usvt::kPointHasCompVelocity;
    pts.push_back(p);
  }
  std::vector<std::uint32_t> members(pts.size());
  for (std::uint32_t i = 0; i < members.size(); ++i)
    members[i] = i;
  const RadarCluster c = usvt::cluster::compute_cluster_features(pts, members, 0, {});
  REQUIRE((c.flags & usvt::kClusterVelocityValid) != 0);
  CHECK((c.flags & usvt::kClusterDopplerOnly) == 0);
  CHECK(c.velocity_x_mps == Approx(vx).margin(0.1));
  CHECK(c.velocity_y_mps == Approx(vy).margin(0.3));
  CHECK(c.direction_deg == Approx(std::atan2(vy, vx) * 180.0 / kPi).margin(5.0));
  CHECK(c.velocity_cov[0] > 0.0);
  CHECK(c.velocity_cov[2] > c.velocity_cov[0]);  // the cross-range component is the uncertain one
  CHECK(c.velocity_residual_mps == Approx(0.05).margin(0.02));
}

TEST_CASE("velocity of a cluster with no azimuth spread is flagged, not invented", "[cluster][features]") {
  std::vector<RadarPoint> pts;
  for (int i = 0; i < 6; ++i) {
    RadarPoint p = point_at(50.0 + 0.5 * i, 0.0);
    p.doppler_mps = 1.5F;
    pts.push_back(p);
  }
  std::vector<std::uint32_t> members(pts.size());
  for (std::uint32_t i = 0; i < members.size(); ++i)
    members[i] = i;
  const RadarCluster c = usvt::cluster::compute_cluster_features(pts, members, 0, {});
  CHECK((c.flags & usvt::kClusterVelocityValid) == 0);
  CHECK((c.flags & usvt::kClusterVelocityIllConditioned) != 0);
  CHECK((c.flags & usvt::kClusterDopplerOnly) != 0);
  CHECK(c.velocity_x_mps == 0.0);
  CHECK(c.velocity_y_mps == 0.0);
  CHECK(c.radial_velocity_mps == Approx(1.5));
}

TEST_CASE("image box uses only projected in-image points and expands vertically", "[cluster][features]") {
  std::vector<RadarPoint> pts(4, point_at(10, 0));
  const float us[] = {100, 140, 120, 900};
  const float vs[] = {200, 220, 210, 50};
  for (int i = 0; i < 4; ++i) {
    pts[i].u_px = us[i];
    pts[i].v_px = vs[i];
    pts[i].flags = usvt::kPointHasUv;
  }
  pts[3].flags |= usvt::kPointOutsideImage;
  usvt::cluster::ClusterFeatureConfig cfg;
  cfg.image_box_expand_top = 1.0;
  cfg.image_box_expand_bottom = 0.5;
  const RadarCluster c = usvt::cluster::compute_cluster_features(pts, {0, 1, 2, 3}, 0, cfg);
  REQUIRE((c.flags & usvt::kClusterImageBoxValid) != 0);
  CHECK(c.image_box.left == 100.0);
  CHECK(c.image_box.width == 40.0);
  CHECK(c.image_box.top == Approx(180.0));       // 200 - 1.0 * 20
  CHECK(c.image_box.bottom() == Approx(230.0));  // 220 + 0.5 * 20
  const RadarCluster none = usvt::cluster::compute_cluster_features(pts, {3}, 1, cfg);
  CHECK((none.flags & usvt::kClusterImageBoxValid) == 0);
}

TEST_CASE("process keys the clusters by the camera frame", "[cluster][stage]") {
  usvt::SyncedFrame frame;
  frame.sequence = "s1";
  frame.frame = 42;
  frame.stamp_ns = 123;
  frame.points = {point_at(10, 0), point_at(10.5, 0), point_at(30, 5)};
  Clusterer clusterer(basic_config());
  const usvt::FrameClusters out = clusterer.process(frame);
  CHECK(out.sequence == "s1");
  CHECK(out.frame == 42);
  CHECK(out.stamp_ns == 123);
  CHECK(out.input_points == 3);
  CHECK(out.clusters.size() == 1);
  usvt::SyncedFrame empty;
  empty.flags = usvt::kSyncRadarLess;
  const usvt::FrameClusters none = clusterer.process(empty);
  CHECK(none.radar_less);
  CHECK(none.clusters.empty());
  CHECK(clusterer.health().frames == 2);
}

TEST_CASE("offline mode writes one label per input row in input order", "[cluster][offline]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("usvt_cluster_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream csv(dir / "000001.csv");
    csv << "timestamp,range (m),doppler (radial m/s),azimuth (deg),elevation (deg),power (dB),x,y,z,"
           "comp_height (m),comp_velocity (ego-compensated m/s),u,v,label\n";
    // two groups 0.1 apart (not binary-representable), one isolated point
    const double xs[] = {10.0, 10.1, 10.2, 30.0, 30.1, 30.2, 50.0};
    for (const double x : xs)
      csv << "1669876543.0," << x << ",0.5,0,0,12," << x << ",0.3,0.1,0,0.4,,,-1\n";
  }
  const std::string cmd = std::string(USVT_CLUSTER_EXE) + " --input " + (dir / "000001.csv").string() +
                          " --output " + (dir / "labels.csv").string() + " --features " +
                          (dir / "features.csv").string() +
                          " --eps 0.1 --min-points 2 --weights 1,1,1 --log-level warn";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(dir / "labels.csv");
  std::vector<int> labels;
  int v = 0;
  while (in >> v)
    labels.push_back(v);
  // sklearn.cluster.DBSCAN(eps=0.1, min_samples=2) on these rows' (x, y, z) in float64 gives exactly this
  // (with 7 rows sklearn decides "<= eps" by |a|^2 - 2 a.b + |b|^2, which puts 30.1 and 30.2 just outside
  // eps).
  const std::vector<int> expected = {0, 0, 0, -1, -1, -1, -1};
  usvt::cluster::FeatureMatrix f;
  for (const double x : {10.0, 10.1, 10.2, 30.0, 30.1, 30.2, 50.0})
    f.values.insert(f.values.end(), {x, 0.3, 0.1});
  CHECK(usvt::cluster::dbscan(f, {0.1, 2}).labels == expected);
  CHECK(labels == expected);
  std::ifstream features(dir / "features.csv");
  std::string header;
  std::getline(features, header);
  CHECK_THAT(header, Catch::StartsWith("id,point_count,centroid_x_m"));
  const std::string bad = std::string(USVT_CLUSTER_EXE) + " --input " + (dir / "missing.csv").string() +
                          " --output " + (dir / "x.csv").string() + " --log-level off";
  CHECK(std::system(bad.c_str()) != 0);
  const std::string bad_eps = std::string(USVT_CLUSTER_EXE) + " --input " + (dir / "000001.csv").string() +
                              " --output " + (dir / "x.csv").string() + " --eps 0 --log-level off";
  CHECK(std::system(bad_eps.c_str()) != 0);
  fs::remove_all(dir);
}

namespace {

namespace fs = std::filesystem;

// A scratch directory of its own per test case.
fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("usvt_cluster_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct CliRun {
  int status = -1;  // std::system's
  std::vector<int> labels;
  std::string log;  // stderr
};

// usvt-cluster --input csv --output labels.csv <args>, stderr kept.
CliRun run_offline_cli(const fs::path& dir, const fs::path& csv, const std::string& args) {
  const fs::path labels = dir / "labels.csv";
  const fs::path log = dir / "stderr.txt";
  fs::remove(labels);
  const std::string cmd = std::string(USVT_CLUSTER_EXE) + " --input '" + csv.string() + "' --output '" +
                          labels.string() + "' " + args + " 2> '" + log.string() + "'";
  CliRun run;
  run.status = std::system(cmd.c_str());
  std::ifstream in(labels);
  int v = 0;
  while (in >> v)
    run.labels.push_back(v);
  run.log = read_file(log);
  return run;
}

// Rows (x, y, z, doppler, comp_velocity) of two groups and an isolated point; a velocity weight of 1 splits
// the first group by its doppler.
constexpr const char* kRows[] = {
    "10.0,0.3,0.1,10.0,0.5,0,0,12,0.4", "10.1,0.3,0.1,10.1,0.5,0,0,12,0.4",
    "10.2,0.3,0.1,10.2,3.5,0,0,12,0.4", "30.0,0.3,0.1,30.0,0.5,0,0,12,0.4",
    "30.1,0.3,0.1,30.1,0.5,0,0,12,0.4", "50.0,0.3,0.1,50.0,0.5,0,0,12,0.4",
};

std::string csv_text(const std::string& header, const std::string& eol, const std::string& prefix = {}) {
  std::string text = prefix + header + eol;
  for (const char* row : kRows)
    text += std::string(row) + eol;
  return text;
}

}  // namespace

TEST_CASE("offline mode reads the radar CSV as usvt-sync reads it", "[cluster][offline]") {
  const fs::path dir = scratch("headers");
  const std::string plain_header = "x,y,z,range,doppler,azimuth,elevation,power,comp_velocity";
  write_file(dir / "plain.csv", csv_text(plain_header, "\n"));
  const std::string args = "--eps 0.15 --min-points 2 --weights 1,1,1,1 --velocity doppler --log-level warn";
  const CliRun plain = run_offline_cli(dir, dir / "plain.csv", args);
  REQUIRE(plain.status == 0);
  // sklearn.cluster.DBSCAN(eps=0.15, min_samples=2) on (x, y, z, doppler) in float64.
  const std::vector<int> expected = {0, 0, -1, 1, 1, -1};
  CHECK(plain.labels == expected);

  SECTION("unit-suffixed headers") {
    write_file(dir / "units.csv",
               csv_text("x [m],y [m],z [m],range (m),doppler [m/s],azimuth [deg],elevation [deg],power [dB],"
                        "comp_velocity [m/s]",
                        "\n"));
    const CliRun run = run_offline_cli(dir, dir / "units.csv", args);
    CHECK(run.status == 0);
    CHECK(run.labels == expected);
  }
  SECTION("a UTF-8 byte-order mark before the first column x") {
    write_file(dir / "bom.csv", csv_text(plain_header, "\n", "\xEF\xBB\xBF"));
    const CliRun run = run_offline_cli(dir, dir / "bom.csv", args);
    CHECK(run.status == 0);
    CHECK(run.labels == expected);
  }
  SECTION("CRLF line ends") {
    write_file(dir / "crlf.csv", csv_text(plain_header, "\r\n"));
    const CliRun run = run_offline_cli(dir, dir / "crlf.csv", args);
    CHECK(run.status == 0);
    CHECK(run.labels == expected);
  }
  SECTION("'velocity' as the doppler column's header") {
    write_file(dir / "velocity.csv",
               csv_text("x,y,z,range,velocity,azimuth,elevation,power,comp_velocity", "\n"));
    const CliRun run = run_offline_cli(dir, dir / "velocity.csv", args);
    CHECK(run.status == 0);
    CHECK(run.labels == expected);  // before: every point "non-finite", all -1, exit 0
  }
  fs::remove_all(dir);
}

TEST_CASE("offline mode refuses a velocity column the file does not have", "[cluster][offline]") {
  const fs::path dir = scratch("missing_column");
  SECTION("a 4-value --weights and a misspelled comp_velocity") {
    write_file(dir / "typo.csv", csv_text("x,y,z,range,doppler,azimuth,elevation,power,comp_velocty", "\n"));
    const CliRun run = run_offline_cli(dir, dir / "typo.csv", "--eps 0.15 --min-points 2 --weights 1,1,1,1");
    CHECK(run.status != 0);
    CHECK(run.labels.empty());
    CHECK_THAT(run.log, Catch::Contains("typo.csv:1: warning: unknown column 'comp_velocty' ignored"));
    CHECK_THAT(run.log, Catch::Contains("typo.csv:1: no column 'comp_velocity'"));
  }
  SECTION("--velocity comp on a file without the column") {
    std::string text = "x,y,z,range,doppler,azimuth,elevation,power\n1,0,0,1,0,0,0,10\n";
    write_file(dir / "none.csv", text);
    const CliRun run = run_offline_cli(dir, dir / "none.csv", "--eps 1 --min-points 1 --velocity comp");
    CHECK(run.status != 0);
    CHECK_THAT(run.log, Catch::Contains("none.csv:1: no column 'comp_velocity'"));
  }
  SECTION("--velocity comp_velocity, as features.velocity takes it, on a file without the column") {
    std::string text = "x,y,z,range,doppler,azimuth,elevation,power\n1,0,0,1,0,0,0,10\n";
    write_file(dir / "none.csv", text);
    const CliRun run =
        run_offline_cli(dir, dir / "none.csv", "--eps 1 --min-points 1 --velocity comp_velocity");
    CHECK(run.status != 0);
    CHECK_THAT(run.log, Catch::Contains("none.csv:1: no column 'comp_velocity'"));
  }
  SECTION("an unknown --velocity is refused naming the option") {
    write_file(dir / "scan.csv", csv_text("x,y,z,range,doppler,azimuth,elevation,power,comp_velocity", "\n"));
    const CliRun run = run_offline_cli(dir, dir / "scan.csv", "--eps 1 --min-points 1 --velocity speed");
    CHECK(run.status != 0);
    CHECK_THAT(run.log, Catch::Contains("--velocity must be none, comp or doppler (got 'speed')"));
  }
  SECTION("without a velocity feature the column is not needed") {
    write_file(dir / "typo.csv", csv_text("x,y,z,range,doppler,azimuth,elevation,power,comp_velocty", "\n"));
    const CliRun run = run_offline_cli(dir, dir / "typo.csv", "--eps 0.15 --min-points 2 --weights 1,1,1");
    CHECK(run.status == 0);
    CHECK(run.labels.size() == 6);
    CHECK_THAT(run.log, Catch::Contains("unknown column 'comp_velocty' ignored"));
  }
  fs::remove_all(dir);
}

TEST_CASE("offline mode fails loudly when the pre-filters leave nothing to cluster", "[cluster][offline]") {
  const fs::path dir = scratch("all_filtered");
  write_file(dir / "scan.csv", csv_text("x,y,z,range,doppler,azimuth,elevation,power,comp_velocity", "\n"));
  SECTION("every point gated") {
    write_file(dir / "gate.yaml",
               "cluster:\n  dbscan: {eps: 0.15, min_points: 2}\n  filter: {min_power_db: 20}\n");
    const CliRun run =
        run_offline_cli(dir, dir / "scan.csv", "--config '" + (dir / "gate.yaml").string() + "'");
    CHECK(run.status != 0);
    CHECK(run.labels == std::vector<int>(6, -1));  // still written, one per row
    CHECK_THAT(run.log, Catch::Contains("the pre-filters dropped every point"));
    CHECK_THAT(run.log, Catch::Contains("6 points, 0 clusters, 0 noise, 6 filtered"));
    CHECK_THAT(run.log, Catch::Contains("power 6"));
  }
  SECTION("every point non-finite in the selected velocity column") {
    std::string text = "x,y,z,range,doppler,azimuth,elevation,power,comp_velocity\n";
    for (int i = 0; i < 3; ++i)
      text += std::to_string(10 + i) + ",0,0,10,0,0,0,10,\n";
    write_file(dir / "empty_velocity.csv", text);
    const CliRun run =
        run_offline_cli(dir, dir / "empty_velocity.csv", "--eps 2 --min-points 2 --velocity comp");
    CHECK(run.status != 0);
    CHECK_THAT(run.log, Catch::Contains("non-finite 3"));
  }
  SECTION("points survive but DBSCAN finds no cluster: a warning, exit 0") {
    const CliRun run = run_offline_cli(dir, dir / "scan.csv", "--eps 0.01 --min-points 2");
    CHECK(run.status == 0);
    CHECK(run.labels == std::vector<int>(6, -1));
    CHECK_THAT(run.log, Catch::Contains("every label is -1"));
  }
  fs::remove_all(dir);
}

TEST_CASE("field-of-view gate warns when it drops a large share", "[cluster][fov]") {
  ClusterConfig config = basic_config();
  config.filter.min_azimuth_deg = -55.0;
  config.filter.max_azimuth_deg = 55.0;
  config.filter.fov_warn_fraction = 0.2;
  config.filter.fov_warn_window_points = 10;
  // A ±90° radar: `wide` of every ten points lie beyond 55°.
  const auto scan = [](int wide) {
    std::vector<RadarPoint> points;
    for (int i = 0; i < 10; ++i) {
      const double az = (i < wide ? 70.0 : 10.0) * kPi / 180.0;
      points.push_back(point_at(20.0 * std::cos(az), 20.0 * std::sin(az) + 0.01 * i));
    }
    return points;
  };
  SECTION("a share above the threshold is counted per window") {
    Clusterer clusterer(config);
    for (int k = 0; k < 3; ++k)
      (void)clusterer.cluster_points(scan(4), nullptr, "wide_seq");
    CHECK(clusterer.health().fov_gated == 12);
    CHECK(clusterer.health().fov_warnings == 3);
    usvt::SyncedFrame frame;
    frame.sequence = "next_seq";
    frame.points = scan(5);
    (void)clusterer.process(frame);
    CHECK(clusterer.health().fov_warnings == 4);
  }
  SECTION("a share at or below the threshold is not") {
    Clusterer clusterer(config);
    for (int k = 0; k < 3; ++k)
      (void)clusterer.cluster_points(scan(2), nullptr, "s");
    CHECK(clusterer.health().fov_gated == 6);
    CHECK(clusterer.health().fov_warnings == 0);
  }
  SECTION("small scans are judged together over the window") {
    config.filter.fov_warn_window_points = 25;
    Clusterer clusterer(config);
    (void)clusterer.cluster_points(scan(4), nullptr, "s");
    (void)clusterer.cluster_points(scan(4), nullptr, "s");
    CHECK(clusterer.health().fov_warnings == 0);  // 20 points so far: window still open
    (void)clusterer.cluster_points(scan(4), nullptr, "s");
    CHECK(clusterer.health().fov_warnings == 1);
    (void)clusterer.cluster_points(scan(4), nullptr, "s");
    clusterer.finish_sequence();  // the last, partial window
    CHECK(clusterer.health().fov_warnings == 2);
  }
  SECTION("thresholds come from the configuration and are validated") {
    auto c = load(
        "cluster:\n  dbscan: {eps: 1, min_points: 2}\n  filter: {fov_warn_fraction: 0.5, "
        "fov_warn_window_points: 300}\n");
    REQUIRE(c.has_value());
    CHECK(c->filter.fov_warn_fraction == 0.5);
    CHECK(c->filter.fov_warn_window_points == 300);
    CHECK_FALSE(
        load("cluster:\n  dbscan: {eps: 1, min_points: 2}\n  filter: {fov_warn_fraction: 0}\n").has_value());
    CHECK_FALSE(load("cluster:\n  dbscan: {eps: 1, min_points: 2}\n  filter: {fov_warn_fraction: 1.5}\n")
                    .has_value());
  }
}
