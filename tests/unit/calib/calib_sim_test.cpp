// usvt::calib on sequences of the simulator (usvt::sim): ships, boats and vessels with hull-shaped radar
// returns, gt boxes of the whole silhouette, a radar clock 37 ms behind the camera and a radar mounted away
// from the camera. The two-stage estimate (PnP start, waterline refinement) must recover the extrinsic within
// 0.5 deg and 0.1 m and the offset within 5 ms on the first sequence; the PnP start alone does not (the
// reason for the refinement). The hull's water-line inset (ObservationOptions::waterline_scale) fits the box
// bottoms better than the radar outline. Instances associated from clusters and boxes (files without an
// instance column) give the same bounds on the first sequence, and so do the simulator's detections linked
// into tracks with the border margin that grows with the box. The jackknife over targets tells a sequence
// whose translation one near target decides from one with targets spread in bearing and range. A drive
// made for calibration (preset calibration_drive) meets the bounds and passes usvt-calib's spread check.

#include <unistd.h>
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "usvt/calib/estimate.hpp"
#include "usvt/calib/sequence_observations.hpp"
#include "usvt/calib/target_jackknife.hpp"
#include "usvt/calib/waterline_refinement.hpp"
#include "usvt/sim/generator.hpp"
#include "usvt/sim/scenario.hpp"

namespace usvt::calib {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// The simulator's hulls: the water line is 0.9 of the deck outline the radar returns lie on.
constexpr double kSimulatorWaterlineScale = 0.9;

// usvt-calib's default box bottom: the face-fitted rectangle, corners at the simulator's water line.
ObservationOptions usvt_calib_defaults() {
  ObservationOptions options;
  options.waterline_scale = kSimulatorWaterlineScale;
  options.waterline_from_rectangle = true;
  return options;
}

struct SimulatedSequence {
  std::string root;
  std::string name;
  std::vector<SequenceObservations> observations;  // one per ObservationOptions asked for
};

// Writes the simulated sequence `name` (no images) under root.
void write_sequence(const std::string& root, const std::string& name, const std::string& preset,
                    std::uint64_t seed, double duration_s, double offset_ms,
                    const std::string& mount_offset) {
  const std::string yaml = "preset: " + preset + "\nname: " + name + "\nseed: " + std::to_string(seed) +
                           "\nduration_s: " + std::to_string(duration_s) +
                           "\nradar: {time_offset_ms: " + std::to_string(offset_ms) +
                           ", offset_in_calibration: false, mount_offset_m: " + mount_offset + "}\n";
  auto scenario = sim::load_scenario_text(yaml, "test scenario");
  REQUIRE(scenario);
  sim::GenerateOptions generate;
  generate.write_images = false;
  REQUIRE(sim::generate_sequence(*scenario, root, generate));
}

SimulatedSequence simulate(const std::string& preset, std::uint64_t seed, double offset_ms,
                           const std::string& mount_offset, const std::vector<ObservationOptions>& options,
                           double duration_s = 20.0) {
  SimulatedSequence s;
  s.root = "/tmp/usvt-calib-sim-" + std::to_string(::getpid()) + "-" + preset + "-" + std::to_string(seed);
  s.name = "t-" + preset + "-" + std::to_string(seed);
  write_sequence(s.root, s.name, preset, seed, duration_s, offset_ms, mount_offset);
  for (const auto& o : options) {
    auto obs = read_sequence_observations(s.root, s.name, o);
    REQUIRE(obs);
    s.observations.push_back(std::move(*obs));
  }
  REQUIRE(std::system(("rm -rf " + s.root).c_str()) == 0);
  return s;
}

struct TwoStageResult {
  double start_angle_deg = 0.0, start_distance_m = 0.0;
  double angle_deg = 0.0, distance_m = 0.0, offset_error_ms = 0.0;
  Refinement refined;
};

// Stage 1 (PnP start), then the waterline refinement; errors against the sequence's true calibration.
TwoStageResult two_stage(const SequenceObservations& obs, double true_offset_ms) {
  TwoStageResult out;
  EstimationConfig start_config;
  start_config.coarse_step_ns = 20 * kMs;  // a start only: stage 2 searches the offset again
  auto start = estimate(obs.radar, obs.image, obs.calibration, start_config);
  REQUIRE(start);
  std::tie(out.start_angle_deg, out.start_distance_m) =
      extrinsic_difference(start->radar_to_camera, obs.calibration.radar_to_camera);
  auto refined = refine_waterline(obs.footprints, obs.boxes, obs.calibration, start->radar_to_camera,
                                  start->time_offset_ns, RefinementConfig{});
  REQUIRE(refined);
  out.refined = *refined;
  std::tie(out.angle_deg, out.distance_m) =
      extrinsic_difference(refined->radar_to_camera, obs.calibration.radar_to_camera);
  out.offset_error_ms =
      static_cast<double>(refined->time_offset_ns) / static_cast<double>(kMs) - true_offset_ms;
  return out;
}

std::string describe(const TwoStageResult& r) {
  return "PnP start: " + std::to_string(r.start_angle_deg) + " deg, " + std::to_string(r.start_distance_m) +
         " m; refined: " + std::to_string(r.angle_deg) + " deg, " + std::to_string(r.distance_m) +
         " m, offset error " + std::to_string(r.offset_error_ms) + " ms, rms u " +
         std::to_string(r.refined.rms_u_px) + " px, v " + std::to_string(r.refined.rms_v_px) + " px, " +
         std::to_string(r.refined.inliers) + "/" + std::to_string(r.refined.boxes) + " boxes";
}

TEST_CASE("calibration estimation recovers extrinsic and offset on a simulated sequence", "[calib][sim]") {
  const double offset_ms = 37.0;
  const ObservationOptions options = usvt_calib_defaults();
  // A lake with strong sway and seven targets spread in bearing and range (docs/calibration.md lists the
  // sequences where the translation bound is not met, and why).
  const SimulatedSequence seq = simulate("lake_day_droplets", 1, offset_ms, "[0.3, -0.2, -0.4]", {options});
  const SequenceObservations& obs = seq.observations.front();
  // The written calibration holds the true extrinsic (the estimate uses only its intrinsics) and offset 0.
  REQUIRE(obs.calibration.radar_time_offset_ns == 0);
  REQUIRE(obs.footprints.size() > 500);
  REQUIRE(obs.scans_without_water_plane == 0);

  const TwoStageResult r = two_stage(obs, offset_ms);
  INFO(describe(r));
  CHECK(r.angle_deg < 0.5);
  CHECK(r.distance_m < 0.1);
  CHECK(std::abs(r.offset_error_ms) < 5.0);
  CHECK(r.refined.inliers > r.refined.boxes * 8 / 10);
  // The centroid-to-box-centre start is biased by the hull: the refinement is what meets the bounds.
  CHECK(r.start_distance_m > r.distance_m);
}

TEST_CASE("a calibration drive meets the bounds with a spread over targets below the warning",
          "[calib][sim]") {
  // The calibration_drive preset: a minute along a narrow river past moored boats on both banks (row 7 of
  // services/tools/calib/scenarios/calibration_drive.txt: a radar clock 40 ms ahead of the camera).
  const double offset_ms = -40.0;
  const ObservationOptions options = usvt_calib_defaults();
  const SimulatedSequence seq =
      simulate("calibration_drive", 12, offset_ms, "[0.3, -0.2, -0.4]", {options}, 60.0);
  const SequenceObservations& obs = seq.observations.front();
  const TwoStageResult r = two_stage(obs, offset_ms);
  auto spread =
      jackknife_by_target(obs.footprints, obs.boxes, obs.calibration, r.refined, RefinementConfig{});
  REQUIRE(spread);
  INFO(describe(r) << "; jackknife sd " << spread->translation_sd_m.norm() << " m over " << spread->targets
                   << " targets");
  CHECK(r.angle_deg < 0.5);
  CHECK(r.distance_m < 0.1);
  CHECK(std::abs(r.offset_error_ms) < 5.0);
  CHECK(spread->targets >= 6);
  CHECK(spread->solved == spread->targets);
  // usvt-calib warns above 0.1 m: this drive is one it accepts.
  CHECK(spread->translation_sd_m.norm() < 0.1);
}

TEST_CASE("the hull's water line inside its radar outline fits the box bottoms better than the outline",
          "[calib][sim]") {
  // Near targets (9-15 m) whose deck outline, where the radar returns lie, is up to 0.8 m nearer than their
  // water line. The better fit does not buy a better translation on this sequence (0.19 m with the water
  // line, 0.08 m without; docs/calibration.md): the bound on translation is not met everywhere.
  const double offset_ms = 37.0;
  ObservationOptions as_returned;
  ObservationOptions water_line;
  water_line.waterline_scale = kSimulatorWaterlineScale;
  const SimulatedSequence seq =
      simulate("lake_day_glare", 2, offset_ms, "[0.3, -0.2, -0.4]", {as_returned, water_line});
  const TwoStageResult outline = two_stage(seq.observations[0], offset_ms);
  const TwoStageResult inset = two_stage(seq.observations[1], offset_ms);
  INFO("footprint as returned: " << describe(outline));
  INFO("water line at 0.9: " << describe(inset));
  for (const TwoStageResult* r : {&outline, &inset}) {
    CHECK(r->angle_deg < 0.5);
    CHECK(std::abs(r->offset_error_ms) < 5.0);
    CHECK(r->distance_m < 0.3);
  }
  // The bottom row fits better when it is compared with the water line (0.165 against 0.286 px).
  CHECK(inset.refined.rms_v_px < 0.75 * outline.refined.rms_v_px);
}

TEST_CASE("radar instances associated with the gt boxes, as for files without an instance column",
          "[calib][sim]") {
  // The dataset's radar files carry a class label but no instance: the instances then come from clustering
  // each scan and matching the clusters to the boxes of the frame. The simulator's instance column checks
  // the association, and the estimate from associated instances must still meet the bounds on this sequence.
  const double offset_ms = 37.0;
  ObservationOptions options = usvt_calib_defaults();
  options.instance_source = InstanceSource::kBoxAssociation;
  const SimulatedSequence seq = simulate("lake_day_droplets", 1, offset_ms, "[0.3, -0.2, -0.4]", {options});
  const SequenceObservations& obs = seq.observations.front();
  CHECK(obs.instances_from_association);
  CHECK(obs.clusters_associated > 2000);
  const std::size_t checked = obs.points_association_agrees + obs.points_association_disagrees;
  REQUIRE(checked > 50000);
  INFO("associated points: " << obs.points_association_agrees << " agree, "
                             << obs.points_association_disagrees
                             << " disagree with the instance column; clusters " << obs.clusters_associated
                             << " matched, " << obs.clusters_without_box << " without a box, "
                             << obs.clusters_ambiguous << " ambiguous");
  CHECK(obs.points_association_disagrees * 1000 < checked);  // under 0.1 % (measured: 23 of 99,540)
  const TwoStageResult r = two_stage(obs, offset_ms);
  INFO(describe(r));
  CHECK(r.angle_deg < 0.5);
  CHECK(r.distance_m < 0.1);
  CHECK(std::abs(r.offset_error_ms) < 5.0);
}

TEST_CASE("detected boxes linked into tracks, as for a sequence without ground truth", "[calib][sim]") {
  // The simulator's det.txt (boxes jittered by 3-10 % of their size, misses, false alarms, no ids) linked by
  // a camera-only ByteTrack, the radar instances associated with the tracked boxes. The boxes of a target
  // leaving the image end short of the border by their jitter, so the border margin grows with the box: a
  // 0.15 margin meets the bounds on this sequence (measured 0.03 deg, 0.010 m, 2.5 ms), none does not
  // (0.30 m: a boat cut by the right border).
  const double offset_ms = 37.0;
  ObservationOptions with_margin = usvt_calib_defaults();
  with_margin.box_source = BoxSource::kDetections;
  with_margin.border_margin_frac = 0.15;
  ObservationOptions no_margin = with_margin;
  no_margin.border_margin_frac = 0.0;
  const SimulatedSequence seq =
      simulate("lake_day_droplets", 1, offset_ms, "[0.3, -0.2, -0.4]", {with_margin, no_margin});
  const SequenceObservations& obs = seq.observations.front();
  CHECK(obs.instances_from_association);
  CHECK(obs.detections_read > 2000);
  CHECK(obs.tracked_boxes * 2 > obs.detections_read);
  CHECK(obs.clusters_associated > 1000);
  const std::size_t checked = obs.points_association_agrees + obs.points_association_disagrees;
  REQUIRE(checked > 20000);
  // A track's points are one target's: under 5 % have another column id than most of the track's.
  CHECK(obs.points_association_disagrees * 20 < checked);
  CHECK(obs.boxes.size() < seq.observations[1].boxes.size());
  const TwoStageResult r = two_stage(obs, offset_ms);
  const TwoStageResult without = two_stage(seq.observations[1], offset_ms);
  INFO("margin 0.15: " << describe(r));
  INFO("no margin: " << describe(without));
  CHECK(r.angle_deg < 0.5);
  CHECK(r.distance_m < 0.1);
  CHECK(std::abs(r.offset_error_ms) < 5.0);
  CHECK(without.distance_m > 3.0 * r.distance_m);
}

// The truth turned by 2 deg (about a skew axis) and moved by 0.3 m: a prior from a drawing.
std::vector<double> perturbed(const std::array<double, 16>& truth) {
  Eigen::Matrix4d t = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(truth.data());
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  p.topRightCorner<3, 1>() = Eigen::Vector3d(0.2, -0.1, 0.2);
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> prior = p * t;
  return std::vector<double>(prior.data(), prior.data() + 16);
}

TEST_CASE("a second association with the first estimate undoes most of a wrong prior", "[calib][sim]") {
  // The prior that projects the clusters is 2 deg / 0.3 m off: clusters near the edge of a box go to its
  // neighbour or to none. Associating again with the first estimate (usvt-calib --reassociate 1) brings the
  // disagreements with the instance column down (measured 2,253 -> 26) and associates more points, for gt
  // boxes; with detected boxes the estimate meets the bounds after it (measured 0.063 -> 0.009 m).
  const double offset_ms = 37.0;
  const std::string root = "/tmp/usvt-calib-reassoc-" + std::to_string(::getpid());
  const std::string name = "t-reassoc";
  write_sequence(root, name, "lake_day_droplets", 1, 20.0, offset_ms, "[0.3, -0.2, -0.4]");

  for (const BoxSource boxes : {BoxSource::kGroundTruth, BoxSource::kDetections}) {
    ObservationOptions options = usvt_calib_defaults();
    options.instance_source = InstanceSource::kBoxAssociation;
    options.box_source = boxes;
    options.border_margin_frac = boxes == BoxSource::kDetections ? 0.15 : 0.0;
    auto truth = read_sequence_observations(root, name, options);
    REQUIRE(truth);
    options.association_prior = perturbed(truth->calibration.radar_to_camera);
    auto first = read_sequence_observations(root, name, options);
    REQUIRE(first);
    const TwoStageResult once = two_stage(*first, offset_ms);
    auto again = reassociate_and_refine(root, name, options, once.refined, RefinementConfig{});
    REQUIRE(again);
    const SequenceObservations& second = again->observations;
    const auto [angle_deg, distance_m] =
        extrinsic_difference(again->refinement.radar_to_camera, second.calibration.radar_to_camera);
    const double offset_error_ms =
        static_cast<double>(again->refinement.time_offset_ns) / static_cast<double>(kMs) - offset_ms;
    INFO((boxes == BoxSource::kGroundTruth ? "gt" : "det")
         << " boxes; once: " << describe(once) << ", disagreeing points "
         << first->points_association_disagrees << " of "
         << first->points_association_agrees + first->points_association_disagrees << "; again: " << angle_deg
         << " deg, " << distance_m << " m, " << offset_error_ms << " ms, disagreeing points "
         << second.points_association_disagrees << " of "
         << second.points_association_agrees + second.points_association_disagrees);
    CHECK(angle_deg < 0.5);
    CHECK(distance_m < 0.1);
    CHECK(std::abs(offset_error_ms) < 5.0);
    CHECK(second.points_association_agrees > first->points_association_agrees);
    if (boxes == BoxSource::kGroundTruth) {
      CHECK(second.points_association_disagrees * 10 < first->points_association_disagrees);
    }
  }
  REQUIRE(std::system(("rm -rf " + root).c_str()) == 0);
}

TEST_CASE("a refinement after the second association that spreads the residuals is refused", "[calib][sim]") {
  // moat_day_fog seed 11 (held-out #4): three targets, the rotation weakly determined. Associated with the gt
  // boxes, the first estimate is within bounds (measured 0.12 deg, 0.099 m); refined again after the second
  // association, the solve drifted to 6.3 deg / 4.7 m with the column's median residual 2.5 -> 10 px, because
  // each round re-estimates the residual scale from its own spread. That refinement is refused.
  const double offset_ms = 37.0;
  const std::string root = "/tmp/usvt-calib-refuse-" + std::to_string(::getpid());
  const std::string name = "t-refuse";
  write_sequence(root, name, "moat_day_fog", 11, 30.0, offset_ms, "[0.3, -0.2, -0.4]");

  ObservationOptions options = usvt_calib_defaults();
  options.instance_source = InstanceSource::kBoxAssociation;
  auto first = read_sequence_observations(root, name, options);
  REQUIRE(first);
  const TwoStageResult once = two_stage(*first, offset_ms);
  auto again = reassociate_and_refine(root, name, options, once.refined, RefinementConfig{});
  REQUIRE(again);
  INFO("once: " << describe(once) << "; median |residual| column, row: estimate "
                << again->estimate_spread_px.transpose() << " px, refined again "
                << again->refined_spread_px.transpose() << " px");
  CHECK(again->kept_estimate);
  CHECK(again->refined_spread_px.x() > 1.5 * again->estimate_spread_px.x());
  CHECK(again->refinement.radar_to_camera == once.refined.radar_to_camera);
  CHECK(again->refinement.time_offset_ns == once.refined.time_offset_ns);
  const auto [angle_deg, distance_m] = extrinsic_difference(again->refinement.radar_to_camera,
                                                            again->observations.calibration.radar_to_camera);
  CHECK(angle_deg < 0.5);
  CHECK(distance_m < 0.15);
  REQUIRE(std::system(("rm -rf " + root).c_str()) == 0);
}

TEST_CASE("the jackknife over targets flags the sequence whose translation one near target decides",
          "[calib][sim]") {
  // wide_river_day_clear seed 3: five targets, one ship at 17-24 m whose hull differs most from the footprint
  // model; it alone moves the translation by 0.45 m (the estimate is 0.43 m off). lake_day_droplets seed 1:
  // seven targets spread in bearing and range (0.02 m off).
  const double offset_ms = 37.0;
  const ObservationOptions options = usvt_calib_defaults();
  const SimulatedSequence weak =
      simulate("wide_river_day_clear", 3, offset_ms, "[0.3, -0.2, -0.4]", {options});
  const SimulatedSequence strong =
      simulate("lake_day_droplets", 1, offset_ms, "[0.3, -0.2, -0.4]", {options});
  const auto jackknife = [](const SequenceObservations& obs, const TwoStageResult& r) {
    auto j = jackknife_by_target(obs.footprints, obs.boxes, obs.calibration, r.refined, RefinementConfig{});
    REQUIRE(j);
    return *j;
  };
  const TwoStageResult weak_result = two_stage(weak.observations.front(), offset_ms);
  const TwoStageResult strong_result = two_stage(strong.observations.front(), offset_ms);
  const TargetJackknife weak_spread = jackknife(weak.observations.front(), weak_result);
  const TargetJackknife strong_spread = jackknife(strong.observations.front(), strong_result);
  INFO("weak: " << describe(weak_result) << "; jackknife sd " << weak_spread.translation_sd_m.norm()
                << " m over " << weak_spread.targets << " targets, largest shift "
                << weak_spread.most_influential_shift_m << " m");
  INFO("strong: " << describe(strong_result) << "; jackknife sd " << strong_spread.translation_sd_m.norm()
                  << " m over " << strong_spread.targets << " targets");
  CHECK(weak_spread.targets == 5);
  CHECK(strong_spread.targets == 7);
  CHECK(weak_spread.solved == weak_spread.targets);
  CHECK(strong_spread.solved == strong_spread.targets);
  CHECK(weak_spread.influence.size() == weak_spread.solved);
  // The spread tells the weak sequence from the strong one, and its size is that of the error.
  CHECK(weak_result.distance_m > 0.3);
  CHECK(strong_result.distance_m < 0.1);
  CHECK(weak_spread.translation_sd_m.norm() > 0.25);
  CHECK(weak_spread.translation_sd_m.norm() > 2.0 * strong_spread.translation_sd_m.norm());
  CHECK(strong_result.distance_m < strong_spread.translation_sd_m.norm());
  CHECK(weak_result.distance_m < 1.5 * weak_spread.translation_sd_m.norm());
  // One target decides the weak sequence's translation.
  CHECK(weak_spread.most_influential_shift_m > 0.3);
}

}  // namespace
}  // namespace usvt::calib
