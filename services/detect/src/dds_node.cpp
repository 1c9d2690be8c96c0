// usvt-detect as a DDS process.
#include "dds_node.hpp"

#include <CLI/CLI.hpp>

#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dds/convert.hpp"
#include "usvt/dds/entry_time.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/stage_config.hpp"
#include "usvt/detect/detector.hpp"

namespace usvt::detect {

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
  app.add_option("--backend", backend_override, "override detect.backend: classic, onnx or file");
  CLI11_PARSE(app, argc, argv);
  dds::Node node("detect", options);
  auto& logger = log::get();

  auto config = dds::load_stage_config(
      options.config, [](config::ConfigReader& r) { return load_detect_config(r, "detect"); });
  if (!config) {
    logger.error("{}", config.status().to_string());
    return 2;
  }
  if (backend_override == "classic")
    config->backend = Backend::kClassic;
  else if (backend_override == "onnx")
    config->backend = Backend::kOnnx;
  else if (backend_override == "file")
    config->backend = Backend::kFile;
  else if (!backend_override.empty()) {
    logger.error("--backend: unknown backend '{}' (classic, onnx, file)", backend_override);
    return 2;
  }
  std::optional<dataset::Dataset> dataset;
  if (!dataset_root.empty()) {
    auto opened = dataset::Dataset::open(dataset_root);
    if (!opened) {
      logger.error("{}", opened.status().to_string());
      return 2;
    }
    dataset = std::move(*opened);
  }
  // The file backend follows the sequence being replayed; the others are built once, now.
  const bool per_sequence = config->backend == Backend::kFile && dataset.has_value();
  std::unique_ptr<Detector> detector;
  std::string detector_sequence;
  if (!per_sequence) {
    auto made = make_detector(*config);
    if (!made) {
      logger.error("{}", made.status().to_string());
      return 2;
    }
    detector = std::move(*made);
    logger.info("{}", detector->describe());
  }
  if (!node.start().is_ok()) return 3;

  const auto& p = node.participant();
  auto in_topic = dds::Topic<usvt_msg_CameraImage>::create(p, dds::topics::kCameraImage);
  auto out_topic = dds::Topic<usvt_msg_Detections2D>::create(p, dds::topics::kDetections);
  if (!in_topic || !out_topic) {
    logger.error("creating DDS topics: {}", dds::first_error(in_topic, out_topic).to_string());
    return 3;
  }
  auto reader =
      dds::Reader<usvt_msg_CameraImage>::create(p, *in_topic, node.data_qos(dds::QosProfile::kSensor), 4);
  auto writer =
      dds::Writer<usvt_msg_Detections2D>::create(p, *out_topic, node.data_qos(dds::QosProfile::kReliable));
  auto waitset = dds::WaitSet::create(p);
  if (!reader || !writer || !waitset || !waitset->attach_reader(reader->handle(), 1).is_ok()) {
    logger.error("creating DDS endpoints failed: {}", dds::first_error(reader, writer, waitset).to_string());
    return 3;
  }
  auto registration_1 = node.service().on_stop([&] { waitset->wake(); });

  std::uint64_t seq = 0;
  auto& health = node.health();
  const std::string backend = to_string(config->backend);
  // Lockstep: take no input before the consumer of the output is there (its samples would be lost).
  if (!node.wait_for_downstream(writer->handle(), downstream_readers).is_ok()) return 0;
  node.service().ready("detecting (" + backend + ")");
  std::vector<dds::Owned<usvt_msg_CameraImage>> samples;
  dds::EntryTime entry_time;
  while (!node.service().stop_requested()) {
    node.service().heartbeat();
    auto woke = waitset->wait(std::chrono::milliseconds(200));
    if (!woke) {
      logger.error("{}", woke.status().to_string());
      return 4;
    }
    samples.clear();
    if (auto taken = reader->take(samples, 4); !taken) {
      logger.error("{}", taken.status().to_string());
      health.add_error();
      continue;
    }
    for (auto& sample : samples) {
      health.record_received(dds::topics::kCameraImage, sample->header.seq);
      // When the image entered this run (usvt-play's write time for a replayed one), passed on downstream.
      const std::int64_t entered_ns = entry_time.of(*reader, sample, sample->header.source_stamp_ns);
      const CameraFrame frame = dds::from_message(sample.get());
      if (per_sequence && frame.sequence != detector_sequence) {
        detector_sequence = frame.sequence;
        auto paths = dataset->sequence(frame.sequence);
        DetectorConfig sequence_config = *config;
        if (paths) sequence_config.file.det_path = paths->det;
        auto made =
            paths ? make_detector(sequence_config) : Expected<std::unique_ptr<Detector>>(paths.status());
        if (!made) {
          logger.error("{}", made.status().to_string());
          detector.reset();
        } else {
          detector = std::move(*made);
          logger.info("{}", detector->describe());
        }
      }
      FrameDetections detections;
      detections.sequence = frame.sequence;
      detections.frame = frame.frame;
      detections.stamp_ns = frame.stamp_ns;
      if (detector) {
        auto result = detector->detect(frame);
        if (result) {
          detections = std::move(*result);
        } else {
          // The frame is still published (empty), so the tracker's per-frame join never waits for it.
          logger.warn("{}", result.status().to_string());
          health.add_error();
        }
      } else {
        health.add_error();
      }
      dds::DetectionsMessage message;
      dds::to_message(detections, backend, {++seq, entered_ns}, message);
      if (auto s = writer->write(message.msg, node.cancel_flag()); !s.is_ok()) {
        if (s.code() == StatusCode::kCancelled) break;
        logger.error("{}", s.to_string());
        health.add_dropped();
        continue;
      }
      health.add_processed();
      health.record_latency_ns(runtime::wall_time_ns() - entered_ns);
    }
    if (detector) {
      const auto h = detector->health();
      health.set("decode_failures", h.decode_failures);
      health.set("bad_frames", h.bad_frames);
      health.set("inference_failures", h.inference_failures);
      health.set("detections_out", h.detections_out);
      health.set("motion_invalid", h.motion_invalid);
    }
  }
  logger.info("stopping after {} frames", health.processed());
  return 0;
}

}  // namespace usvt::detect
