// usvt-detect as a DDS process.
#include "dds_node.hpp"

#include <functional>
#include <iterator>
#include <vector>

#include <CLI/CLI.hpp>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
#include "usvt/dds/stage_loop.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace usvt::detect {

namespace {

// The stage's work on the camera images one loop pass takes: detect, publish, report health.
class DetectStage {
 public:
  // `dataset`: the file backend follows the replayed sequence (a detector per sequence); else `detector`
  // (null only then) is used for every frame.
  DetectStage(dds::Node& node, dds::Input<usvt_msg_CameraImage>& input,
              dds::Writer<usvt_msg_Detections2D>& writer, const DetectorConfig& config,
              std::optional<dataset::Dataset> dataset, std::unique_ptr<Detector> detector)
      : node_(node),
        input_(input),
        writer_(writer),
        config_(config),
        dataset_(std::move(dataset)),
        detector_(std::move(detector)),
        backend_(to_string(config.backend)) {}

  [[nodiscard]] const std::string& backend() const { return backend_; }

  dds::Pass pass() {
    auto& health = node_.health();
    std::vector<CameraFrame> frames;
    std::vector<std::int64_t> entered_ns;
    for (auto& sample : dds::take_some(input_, 8, health)) {
      health.record_received(dds::topics::kCameraImage, sample->header.seq);
      // When the image entered this run (usvt-play's write time for a replayed one), passed on downstream.
      entered_ns.push_back(entry_time_.of(input_.reader, sample, sample->header.source_stamp_ns));
      frames.push_back(dds::from_message(sample.get()));
    }
    // One batch per sequence (the file backend switches detectors between them): the detector decodes the
    // next frames while it works on one; each result is published as soon as it is ready.
    bool cancelled = false;
    for (std::size_t begin = 0; begin < frames.size() && !cancelled;) {
      std::size_t end = begin + 1;
      while (end < frames.size() && frames[end].sequence == frames[begin].sequence)
        ++end;
      if (dataset_ && frames[begin].sequence != detector_sequence_) switch_sequence(frames[begin].sequence);
      const std::vector<CameraFrame> batch(std::make_move_iterator(frames.begin() + begin),
                                           std::make_move_iterator(frames.begin() + end));
      detect_each(batch, [&](std::size_t i, FrameDetections detections) {
        if (!cancelled) cancelled = !publish(detections, entered_ns[begin + i]);
      });
      begin = end;
    }
    publish_health();
    return dds::Pass::kContinue;
  }

 private:
  // The file backend: the detector of `sequence`'s det.txt (none if it cannot be made: frames then count
  // as errors).
  void switch_sequence(const std::string& sequence) {
    detector_sequence_ = sequence;
    auto paths = dataset_->sequence(sequence);
    DetectorConfig sequence_config = config_;
    if (paths) sequence_config.file.det_path = paths->det;
    auto made = paths ? make_detector(sequence_config) : Expected<std::unique_ptr<Detector>>(paths.status());
    if (!made) {
      log::get().error("{}", made.status().to_string());
      detector_.reset();
    } else {
      detector_ = std::move(*made);
      log::get().info("{}", detector_->describe());
    }
  }

  // Detections of each frame in order; a frame the detector fails on (or with no detector) is handed on
  // empty, so the tracker's per-frame join never waits for it, and counts as an error.
  void detect_each(const std::vector<CameraFrame>& frames,
                   const std::function<void(std::size_t, FrameDetections)>& done) {
    const auto empty = [](const CameraFrame& frame) {
      FrameDetections detections;
      detections.sequence = frame.sequence;
      detections.frame = frame.frame;
      detections.stamp_ns = frame.stamp_ns;
      return detections;
    };
    if (!detector_) {
      for (std::size_t i = 0; i < frames.size(); ++i) {
        node_.health().add_error();
        done(i, empty(frames[i]));
      }
      return;
    }
    detector_->detect_each(frames, [&](std::size_t i, Expected<FrameDetections> result) {
      if (result) {
        done(i, std::move(*result));
        return;
      }
      log::get().warn("{}", result.status().to_string());
      node_.health().add_error();
      done(i, empty(frames[i]));
    });
  }

  // Writes one frame's detections; false when the stage is stopping.
  bool publish(const FrameDetections& detections, std::int64_t entered_ns) {
    dds::DetectionsMessage message;
    dds::to_message(detections, backend_, {++seq_, entered_ns}, message);
    const auto written = dds::write_output(node_, writer_, message.msg);
    if (written == dds::WriteResult::kCancelled) return false;
    if (written == dds::WriteResult::kDropped) return true;
    node_.health().add_processed();
    node_.health().record_latency_ns(runtime::wall_time_ns() - entered_ns);
    return true;
  }

  void publish_health() {
    if (!detector_) return;
    auto& health = node_.health();
    const auto h = detector_->health();
    health.set("decode_failures", h.decode_failures);
    health.set("bad_frames", h.bad_frames);
    health.set("inference_failures", h.inference_failures);
    health.set("detections_out", h.detections_out);
    health.set("motion_invalid", h.motion_invalid);
  }

  dds::Node& node_;
  dds::Input<usvt_msg_CameraImage>& input_;
  dds::Writer<usvt_msg_Detections2D>& writer_;
  const DetectorConfig config_;
  std::optional<dataset::Dataset> dataset_;
  std::unique_ptr<Detector> detector_;
  std::string detector_sequence_;
  const std::string backend_;
  dds::EntryTime entry_time_;
  std::uint64_t seq_ = 0;
};

// detect.backend, or the --backend override; false (logged) for an unknown name.
bool apply_backend_override(DetectorConfig& config, const std::string& name) {
  if (!name.empty() && name != "auto") config.backend_note.clear();
  if (name == "auto" || name.empty())
    return true;
  else if (name == "classic")
    config.backend = Backend::kClassic;
  else if (name == "onnx")
    config.backend = Backend::kOnnx;
  else if (name == "file")
    config.backend = Backend::kFile;
  else {
    log::get().error("--backend: unknown backend '{}' (auto, classic, onnx, file)", name);
    return false;
  }
  return true;
}

}  // namespace

int run_dds_node(int argc, char** argv) {
  CLI::App app{"usvt-detect: camera detection stage (DDS process)"};
  dds::NodeOptions options;
  dds::add_node_options(app, options);
  unsigned downstream_readers = 1;
  app.add_option("--downstream-readers", downstream_readers, "lockstep: readers of the output to wait for")
      ->capture_default_str();
  std::string dataset_root, backend_override;
  app.add_option("--dataset", dataset_root,
                 "file backend: read each sequence's det/det.txt from this dataset");
  app.add_option("--backend", backend_override, "override detect.backend: auto, classic, onnx or file");
  CLI11_PARSE(app, argc, argv);
  dds::Node node("detect", options);
  auto& logger = log::get();

  auto config = dds::load_stage_config(
      options.config, [](config::ConfigReader& r) { return load_detect_config(r, "detect"); });
  if (!config) {
    logger.error("{}", config.status().to_string());
    return runtime::kExitUsage;
  }
  if (!apply_backend_override(*config, backend_override)) return runtime::kExitUsage;
  if (!config->backend_note.empty()) logger.info("{}", config->backend_note);
  std::optional<dataset::Dataset> dataset;
  if (!dataset_root.empty()) {
    auto opened = dataset::Dataset::open(dataset_root);
    if (!opened) {
      logger.error("{}", opened.status().to_string());
      return runtime::kExitUsage;
    }
    dataset = std::move(*opened);
  }
  // The file backend follows the sequence being replayed; the others are built once, now.
  const bool per_sequence = config->backend == Backend::kFile && dataset.has_value();
  if (!per_sequence) dataset.reset();
  std::unique_ptr<Detector> detector;
  if (!per_sequence) {
    auto made = make_detector(*config);
    if (!made) {
      logger.error("{}", made.status().to_string());
      return runtime::kExitUsage;
    }
    detector = std::move(*made);
    logger.info("{}", detector->describe());
  }
  if (!node.start().is_ok()) return runtime::kExitDdsSetup;

  const auto& p = node.participant();
  auto input = dds::make_input<usvt_msg_CameraImage>(p, dds::topics::kCameraImage,
                                                     node.data_qos(dds::QosProfile::kSensor), 4);
  auto output = dds::make_output<usvt_msg_Detections2D>(p, dds::topics::kDetections,
                                                        node.data_qos(dds::QosProfile::kReliable));
  auto loop = dds::StageLoop::create(node);
  Status setup = dds::first_error(input, output, loop);
  if (setup.is_ok()) setup = loop->attach(input->reader.handle());
  if (!setup.is_ok()) {
    logger.error("creating DDS endpoints failed: {}", setup.to_string());
    return runtime::kExitDdsSetup;
  }

  DetectStage stage(node, *input, output->writer, *config, std::move(dataset), std::move(detector));
  const auto end =
      loop->run({"detecting (" + stage.backend() + ")", output->writer.handle(), downstream_readers},
                [&](const auto&) { return stage.pass(); });
  if (end == dds::LoopEnd::kStopped) logger.info("stopping after {} frames", node.health().processed());
  return dds::exit_code(end);
}

}  // namespace usvt::detect
