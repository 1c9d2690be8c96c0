// Fusion on one simulated droplet sequence (river_heavy_droplets, 20 s, seed 12: not a seed the parameters
// were chosen on, nor a test seed of docs/fusion.md): the whole in-process pipeline (replay, sync, DBSCAN,
// tracking) camera-only and with fusion, scored the TrackEval way. Fusion must raise HOTA and IDF1 and not
// raise IDSW, for ByteTrack and OC-SORT.
#include <catch2/catch.hpp>

#include <filesystem>

#include "usvt/bench/bench.hpp"
#include "usvt/sim/generator.hpp"

namespace fs = std::filesystem;

namespace {

usvt::bench::TrackingScores score(const usvt::dataset::SequencePaths& paths,
                                  const usvt::bench::SequenceTruth& truth,
                                  usvt::pipeline::PipelineConfig config) {
  auto result = usvt::pipeline::run_sequence(paths, config);
  REQUIRE(result);
  auto metrics = usvt::bench::evaluate_tracks(truth, result->tracks, paths.name);
  REQUIRE(metrics);
  return usvt::bench::scores_of(*metrics);
}

}  // namespace

TEST_CASE("Fusion beats camera-only on a simulated heavy-droplet sequence", "[bench][fusion][slow]") {
  const fs::path dir = fs::temp_directory_path() / "usvt_fusion_gain_test";
  fs::remove_all(dir);
  auto scenario = usvt::sim::preset("river_heavy_droplets");
  REQUIRE(scenario);
  scenario->name = "droplets";
  scenario->split = "test";
  scenario->seed = 12;
  scenario->duration_s = 20.0;
  usvt::sim::GenerateOptions gen;
  gen.write_images = false;  // the file detector and these trackers need no pixels
  REQUIRE(usvt::sim::generate_sequence(*scenario, dir.string(), gen));
  const auto paths =
      usvt::dataset::SequencePaths::make(dir.string(), usvt::dataset::Split::kTest, "droplets");
  auto truth = usvt::bench::load_truth("droplets", paths.seqinfo, paths.gt);
  REQUIRE(truth);
  auto base = usvt::pipeline::load_pipeline_config(USVT_SOURCE_DIR "/deploy/config");
  REQUIRE(base);
  base->detect.backend = usvt::detect::Backend::kFile;
  base->detect.motion.enabled = false;
  for (const auto kind : {usvt::track::TrackerKind::kByteTrack, usvt::track::TrackerKind::kOcSort}) {
    CAPTURE(usvt::track::to_string(kind));
    usvt::pipeline::PipelineConfig camera = *base;
    camera.track.kind = kind;
    REQUIRE(usvt::track::apply_rcm_mode(camera.track, "off"));
    usvt::pipeline::PipelineConfig fused = camera;
    REQUIRE(usvt::track::apply_rcm_mode(fused.track, "fusion"));
    const auto a = score(paths, *truth, camera);
    const auto b = score(paths, *truth, fused);
    CAPTURE(a.hota, b.hota, a.idf1, b.idf1, a.idsw, b.idsw);
    CHECK(b.hota >= a.hota + 3.0);
    CHECK(b.idf1 > a.idf1);
    CHECK(b.idsw <= a.idsw);
  }
  fs::remove_all(dir);
}
