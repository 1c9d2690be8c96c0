// RCM cost: each gate, the weighting, missing radar evidence, evidence association, and its use in stage 2.
#include <catch2/catch.hpp>

#include <cmath>

#include "test_util.hpp"
#include "usvt/track/rcm.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

usvt::RadarCluster cluster(const usvt::BoxTlwh& image_box, double vx, double vy, std::uint32_t points = 20) {
  usvt::RadarCluster c;
  c.image_box = image_box;
  c.velocity_x_mps = vx;
  c.velocity_y_mps = vy;
  c.velocity_cov = {0.1, 0.0, 0.1};
  c.point_count = points;
  c.flags = usvt::kClusterVelocityValid | usvt::kClusterImageBoxValid;
  return c;
}

}  // namespace

TEST_CASE("RCM cost gates and weighting", "[track][rcm]") {
  RcmConfig c;
  SECTION("radar gate: normalised radar distance above theta_rcm costs 1") {
    CHECK(rcm_cost(0.51, 0.1, c) == 1.0);
  }
  SECTION("IoU gate: IoU distance above theta_iou costs 1") {
    CHECK(rcm_cost(0.1, 0.51, c) == 1.0);
  }
  SECTION("at both thresholds exactly the pair is not gated") {
    CHECK(rcm_cost(0.5, 0.5, c) == Approx(0.7 * 0.5 + 0.3 * 0.5));
  }
  SECTION("weighting alpha * radar + (1 - alpha) * iou") {
    CHECK(rcm_cost(0.2, 0.4, c) == Approx(0.7 * 0.2 + 0.3 * 0.4));
  }
}

TEST_CASE("RCM radar distance: Mahalanobis under both covariances, normalised with lambda", "[track][rcm]") {
  RcmConfig c;
  c.radar_gate_probability = 0.0;  // the paper-literal, unscaled distance
  RadarVelocityState track;
  RadarEvidence ev;
  ev.valid = true;
  ev.velocity_mps << 1.0, 0.0;
  ev.covariance = Eigen::Matrix2d::Identity() * 0.5;
  track.update(ev, 10, c);  // first update takes the measurement
  ev.velocity_mps << 2.0, 0.0;
  const double d = radar_mahalanobis(track, ev, 10, c);
  CHECK(d == Approx(1.0));  // |1| / sqrt(0.5 + 0.5)
  CHECK(normalized_radar_distance(track, ev, 10, c) == Approx(1.0 - std::exp(-1.2)));
  SECTION("the track's covariance grows with frames since its last radar update") {
    CHECK(radar_mahalanobis(track, ev, 12, c) < d);
  }
}

TEST_CASE("RCM without radar evidence uses the configured missing distance, never 0", "[track][rcm]") {
  RcmConfig c;
  c.missing_radar_distance = 0.45;
  RadarVelocityState no_track_radar;
  RadarEvidence ev;
  ev.valid = true;
  CHECK(normalized_radar_distance(no_track_radar, ev, 1, c) == 0.45);
  RadarVelocityState track;
  track.update(ev, 1, c);
  CHECK(normalized_radar_distance(track, RadarEvidence{}, 1, c) == 0.45);
  SECTION("a stale track radar state counts as missing") {
    CHECK(normalized_radar_distance(
              track, ev, 1 + static_cast<std::uint32_t>(c.radar_state_max_age_frames) + 1, c) == 0.45);
  }
}

TEST_CASE("Radar evidence: the cluster centred in the box with the largest IoU wins", "[track][rcm]") {
  RcmConfig c;
  const std::vector<usvt::BoxTlwh> boxes{{100, 100, 50, 50}, {400, 400, 20, 20}};
  std::vector<usvt::RadarCluster> clusters{cluster({110, 110, 10, 10}, 1, 0),
                                           cluster({100, 100, 48, 48}, 2, 0), cluster({0, 0, 10, 10}, 3, 0)};
  clusters.push_back(cluster({100, 100, 50, 50}, 4, 0, 0));  // too few points
  usvt::RadarCluster no_velocity = cluster({100, 100, 50, 50}, 5, 0);
  no_velocity.flags = usvt::kClusterImageBoxValid;
  clusters.push_back(no_velocity);
  const auto ev = associate_radar_evidence(boxes, clusters, c);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].valid);
  CHECK(ev[0].cluster_index == 1);
  CHECK_FALSE(ev[1].valid);
}

TEST_CASE("RCM second stage prefers the low-score detection whose radar velocity agrees", "[track][rcm]") {
  TrackerConfig config = make_preset(TrackerKind::kByteTrack, Preset::kReference);
  config.rcm.enabled = true;
  for (bool rcm : {false, true}) {
    config.rcm.enabled = rcm;
    auto t = make(config);
    // A track moving right with radar velocity +3 m/s.
    for (std::uint32_t f = 1; f <= 5; ++f) {
      FrameInput in = frame(f, {det(100.0 + 2 * f, 100, 50, 50, 0.9)});
      in.radar_available = true;
      in.clusters = {cluster({100.0 + 2 * f, 100, 50, 50}, 3.0, 0.0)};
      t->update(in);
    }
    // Two low-score candidates: A overlaps a little better but its radar says -3 m/s; B agrees with the
    // track.
    FrameInput in = frame(6, {det(112, 100, 50, 50, 0.3), det(117, 100, 50, 50, 0.3)});
    in.radar_available = true;
    in.clusters = {cluster({112, 100, 50, 50}, -3.0, 0.0), cluster({117, 100, 50, 50}, 3.0, 0.0)};
    const auto out = t->update(in);
    REQUIRE(out.size() == 1);
    if (rcm) {
      CHECK(out[0].box.left > 113.5);
    } else {
      CHECK(out[0].box.left < 113.0);
    }
    if (rcm) CHECK(t->stats().rcm_matches == 1);
  }
}

namespace {

// A cluster whose 2-D velocity fit was ill-conditioned: only its mean radial velocity along the line of sight
// to its centroid is known (what distant, narrow targets give).
usvt::RadarCluster radial_cluster(const usvt::BoxTlwh& image_box, double radial_mps, double azimuth_rad) {
  usvt::RadarCluster c = cluster(image_box, 0.0, 0.0);
  c.velocity_x_mps = c.velocity_y_mps = 0.0;
  c.velocity_cov = {0.0, 0.0, 0.0};
  c.radial_velocity_mps = radial_mps;
  c.centroid_x_m = 80.0 * std::cos(azimuth_rad);
  c.centroid_y_m = 80.0 * std::sin(azimuth_rad);
  c.flags = usvt::kClusterImageBoxValid | usvt::kClusterVelocityIllConditioned;
  return c;
}

// Runs a track on radial-only clusters, then offers two low-score candidates: `near` overlaps the prediction
// better but its radar says the opposite velocity, `far` agrees. Returns the left edge of the output box.
double second_stage_choice(TrackerConfig config, bool rcm, std::uint64_t* rcm_matches) {
  config.rcm.enabled = rcm;
  auto t = make(config);
  for (std::uint32_t f = 1; f <= 6; ++f) {
    FrameInput in = frame(f, {det(100.0 + 2 * f, 100, 50, 50, 0.9)});
    in.radar_available = true;
    in.clusters = {radial_cluster({100.0 + 2 * f, 100, 50, 50}, 3.0, 0.1)};
    t->update(in);
  }
  FrameInput in = frame(7, {det(114, 100, 50, 50, 0.3), det(119, 100, 50, 50, 0.3)});
  in.radar_available = true;
  in.clusters = {radial_cluster({114, 100, 50, 50}, -3.0, 0.1), radial_cluster({119, 100, 50, 50}, 3.0, 0.1)};
  const auto out = t->update(in);
  *rcm_matches = t->stats().rcm_matches;
  return out.size() == 1 ? out[0].box.left : -1.0;
}

}  // namespace

TEST_CASE("Radar evidence from an ill-conditioned cluster is radial-only, never a 2-D zero velocity",
          "[track][rcm]") {
  RcmConfig c;
  const std::vector<usvt::BoxTlwh> boxes{{100, 100, 50, 50}};
  const std::vector<usvt::RadarCluster> clusters{radial_cluster({100, 100, 50, 50}, 2.0, 0.0)};
  auto ev = associate_radar_evidence(boxes, clusters, c);
  REQUIRE(ev[0].valid);
  CHECK(ev[0].radial_only);
  CHECK(ev[0].degrees_of_freedom() == 1);
  CHECK(ev[0].radial_velocity_mps == 2.0);
  CHECK(ev[0].line_of_sight.x() == Approx(1.0));
  SECTION("a track started from it knows the radial component only") {
    RadarVelocityState track;
    track.update(ev[0], 1, c);
    CHECK(track.velocity_mps.x() == Approx(2.0));
    CHECK(track.covariance(1, 1) == Approx(c.radial_init_std_mps * c.radial_init_std_mps));
    // Any tangential velocity agrees with radial evidence of the same radial speed.
    RadarEvidence sideways;
    sideways.valid = true;
    sideways.velocity_mps << 2.0, 2.5;
    sideways.covariance = Eigen::Matrix2d::Identity() * 0.1;
    CHECK(radar_mahalanobis(track, sideways, 1, c) < 1.0);
    CHECK(radar_mahalanobis(track, ev[0], 1, c) == Approx(0.0).margin(1e-9));
  }
  SECTION("switched off, such a cluster gives no evidence") {
    c.radial_evidence = false;
    CHECK_FALSE(associate_radar_evidence(boxes, clusters, c)[0].valid);
  }
  SECTION("a Doppler-only cluster (velocity relative to ego) gives none") {
    std::vector<usvt::RadarCluster> relative = clusters;
    relative[0].flags |= usvt::kClusterDopplerOnly;
    CHECK_FALSE(associate_radar_evidence(boxes, relative, c)[0].valid);
  }
}

TEST_CASE("Radar distance scale: theta_rcm sits at the chi quantile of the gate probability",
          "[track][rcm]") {
  RcmConfig c;  // gate probability 0.99
  // 2 dof: chi quantile sqrt(-2 ln 0.01) = 3.035; 1 dof: 2.576.
  CHECK(normalize_radar_distance(std::sqrt(-2.0 * std::log(0.01)), 2, c) == Approx(c.theta_rcm));
  CHECK(normalize_radar_distance(2.5758293, 1, c) == Approx(c.theta_rcm).epsilon(1e-6));
  CHECK(normalize_radar_distance(2.0, 2, c) < c.theta_rcm);
  CHECK(normalize_radar_distance(3.2, 2, c) > c.theta_rcm);
  c.radar_gate_probability = 0.0;
  CHECK(normalize_radar_distance(1.0, 2, c) == Approx(1.0 - std::exp(-c.lambda)));
}

TEST_CASE("RCM is not a no-op: with radial-only radar the second stage takes the radar-consistent detection",
          "[track][rcm]") {
  for (TrackerKind kind :
       {TrackerKind::kByteTrack, TrackerKind::kBotSort, TrackerKind::kOcSort, TrackerKind::kHybridSort}) {
    CAPTURE(to_string(kind));
    const TrackerConfig config = make_preset(kind, Preset::kUsvtrack);
    std::uint64_t matches_off = 0, matches_on = 0;
    const double off = second_stage_choice(config, false, &matches_off);
    const double on = second_stage_choice(config, true, &matches_on);
    CHECK(off > 0.0);
    CHECK(off < 116.0);  // IoU alone: the better-overlapping, radar-inconsistent box
    CHECK(on > 116.0);   // RCM: the radar-consistent box
    CHECK(matches_off == 0);
    CHECK(matches_on == 1);
  }
}
