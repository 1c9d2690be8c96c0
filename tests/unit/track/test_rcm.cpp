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
