// Cluster stage: configuration, pre-filters, per-cluster features, the offline CLI.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
