// usvt-ros2-bridge: usvt's results for ROS 2 users on the same DDS domain, without ROS 2 (docs/ros2.md).
// Reads usvt/track/tracks and usvt/cluster/clusters and publishes them on ROS 2 topics as
// vision_msgs/Detection2DArray (tracks in the image), usvt_msgs/TrackArray and usvt_msgs/ClusterArray
// (deploy/ros2/usvt_msgs), in ROS 2's topic naming, type naming, QoS and plain CDR. No stage changes: a thin
// process beside the pipeline.

#include <dds/ddsi/ddsi_serdata.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "convert.hpp"
#include "ros2msg_schema.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dds/input.hpp"
#include "usvt/dds/node.hpp"
#include "usvt/dds/types.hpp"
#include "usvt/ingest/ros2_decode.hpp"
#include "usvt/mcap/writer.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace {

using usvt::Expected;
using usvt::Status;

struct Options {
  usvt::dds::NodeOptions node;
  std::string detections_topic = "/usvt/detections";  // vision_msgs/Detection2DArray; "" off
  std::string tracks_topic = "/usvt/tracks";          // usvt_msgs/TrackArray; "" off
  std::string clusters_topic = "/usvt/clusters";      // usvt_msgs/ClusterArray; "" off
  usvt::ros2_bridge::Frames frames;
  std::string qos = "reliable";
  int depth = usvt::ros2::kDefaultDepth;
  std::string mcap;  // also record every message written, ros2msg schemas + cdr; "" off
};

void add_options(CLI::App& app, Options& o) {
  usvt::dds::add_node_options(app, o.node, /*config_required=*/false);
  app.add_option("--detections-topic", o.detections_topic,
                 "ROS 2 topic of vision_msgs/Detection2DArray (tracks in the image); empty: off")
      ->capture_default_str();
  app.add_option("--tracks-topic", o.tracks_topic, "ROS 2 topic of usvt_msgs/TrackArray; empty: off")
      ->capture_default_str();
  app.add_option("--clusters-topic", o.clusters_topic, "ROS 2 topic of usvt_msgs/ClusterArray; empty: off")
      ->capture_default_str();
  app.add_option("--camera-frame", o.frames.camera, "header.frame_id of image-plane messages")
      ->capture_default_str();
  app.add_option("--radar-frame", o.frames.radar, "header.frame_id of radar cluster messages")
      ->capture_default_str();
  app.add_option("--qos", o.qos, "reliable (rclcpp's default profile) or sensor_data (best effort)")
      ->check(CLI::IsMember({"reliable", "sensor_data"}))
      ->capture_default_str();
  app.add_option("--depth", o.depth, "keep-last depth of the ROS 2 writers")->check(CLI::PositiveNumber);
  app.add_option(
      "--mcap", o.mcap,
      "also write every ROS 2 message into this MCAP file (ros2msg schemas, cdr), for Foxglove and "
      "ros2 bag");
}

// The MCAP file of --mcap: one channel per ROS 2 output, the message's .msg definitions as its schema.
class McapSink {
 public:
  static Expected<std::unique_ptr<McapSink>> open(const std::string& path) {
    usvt::mcap::WriterOptions options;
    options.profile = "ros2";
    options.library = "usvt-ros2-bridge";
    auto writer = usvt::mcap::Writer::open(path, options);
    if (!writer) return writer.status();
    return std::unique_ptr<McapSink>(new McapSink(std::move(*writer)));
  }
  // A channel for `ros_topic` ("/usvt/detections") of `ros_type` ("vision_msgs/msg/Detection2DArray").
  Expected<std::uint16_t> add(const std::string& ros_topic, const std::string& ros_type) {
    auto text = usvt::ros2_bridge::ros2msg_schema(ros_type);
    if (!text) return text.status();
    auto schema = writer_.add_schema({0, ros_type, "ros2msg", *text});
    if (!schema) return schema.status();
    const std::string topic = ros_topic[0] == '/' ? ros_topic : "/" + ros_topic;
    return writer_.add_channel({0, *schema, topic, "cdr", {}});
  }
  Status write(std::uint16_t channel, std::int64_t stamp_ns, const std::vector<std::uint8_t>& bytes) {
    const auto now = static_cast<std::uint64_t>(dds_time());
    USVT_RETURN_IF_ERROR(writer_.write(channel, now, static_cast<std::uint64_t>(stamp_ns < 0 ? 0 : stamp_ns),
                                       bytes.data(), bytes.size()));
    return writer_.poll(std::chrono::steady_clock::now());
  }
  Status close() { return writer_.close(); }

 private:
  explicit McapSink(usvt::mcap::Writer writer) : writer_(std::move(writer)) {}
  usvt::mcap::Writer writer_;
};

// A ROS 2 writer (rt/ topic, ROS 2 QoS, XCDR1) of message type T, or none when its topic is empty.
template <typename T>
class Output {
 public:
  static Expected<Output> open(const usvt::dds::Participant& p, const std::string& ros_topic,
                               const Options& o, McapSink* mcap) {
    Output out;
    if (ros_topic.empty()) return out;
    auto name = usvt::ingest::ros2::dds_topic_name(ros_topic);
    if (!name) return name.status();
    auto topic = usvt::dds::Topic<T>::create(p, *name);
    if (!topic) return topic.status();
    const auto qos = usvt::ros2::make_qos(o.qos == "reliable", o.depth, /*for_writer=*/true);
    const dds_entity_t w = dds_create_writer(p.handle(), topic->handle(), qos.get(), nullptr);
    if (w < 0) return usvt::dds::dds_error(w, "create writer on '" + *name + "'");
    usvt::log::get().info("ros2: writing '{}' ({}, {})", *name,
                          usvt::dds::TypeSupport<T>::descriptor()->m_typename, o.qos);
    out.writer_ = usvt::dds::Entity(w);
    if (mcap != nullptr) {
      // The bytes recorded are those a subscriber gets: taken off a reader of this process on the same topic
      // (Cyclone delivers to local readers within the write).
      const auto rqos = usvt::ros2::make_qos(true, o.depth, /*for_writer=*/false);
      const dds_entity_t r = dds_create_reader(p.handle(), topic->handle(), rqos.get(), nullptr);
      if (r < 0) return usvt::dds::dds_error(r, "create the recording reader on '" + *name + "'");
      out.recorder_ = usvt::dds::Entity(r);
      auto channel = mcap->add(ros_topic, ros_type());
      if (!channel) return channel.status();
      out.channel_ = *channel;
      out.mcap_ = mcap;
    }
    out.topic_.emplace(std::move(*topic));
    return out;
  }
  [[nodiscard]] bool on() const { return writer_.valid(); }
  // Converts with fill(T&) and writes; a failed write is logged and counted.
  template <typename Fill>
  void publish(Fill fill, usvt::runtime::Health& health, const char* counter) {
    if (!on()) return;
    usvt::dds::Owned<T> message;
    fill(message.get());
    const dds_return_t rc = dds_write(writer_.handle(), &message.get());
    if (rc < 0) {
      usvt::log::get().error("{}", usvt::dds::dds_error(rc, "write on '" + topic_->name() + "'").to_string());
      health.add_error();
      return;
    }
    health.add(counter);
    if (mcap_ != nullptr) record(message.get().header, health);
  }

 private:
  // "vision_msgs/msg/Detection2DArray" from "vision_msgs::msg::dds_::Detection2DArray_".
  static std::string ros_type() {
    std::string name = usvt::dds::TypeSupport<T>::descriptor()->m_typename;
    const auto dds = name.find("::dds_::");
    name = name.substr(0, dds) + "::" + name.substr(dds + 8, name.size() - dds - 9);
    for (std::size_t at = name.find("::"); at != std::string::npos; at = name.find("::"))
      name.replace(at, 2, "/");
    return name;
  }
  void record(const std_msgs_msg_dds__Header_& header, usvt::runtime::Health& health) {
    ddsi_serdata* serdata = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(recorder_.handle(), &serdata, 1, &info, 0) != 1) {
      usvt::log::get().error("--mcap: the message written on '{}' did not reach the recorder",
                             topic_->name());
      health.add("mcap_missed");
      return;
    }
    std::vector<std::uint8_t> bytes(ddsi_serdata_size(serdata));
    ddsi_serdata_to_ser(serdata, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(serdata);
    const std::int64_t stamp =
        static_cast<std::int64_t>(header.stamp.sec) * 1'000'000'000LL + header.stamp.nanosec;
    if (const Status s = mcap_->write(channel_, stamp, bytes); !s.is_ok()) {
      usvt::log::get().error("--mcap: {}", s.to_string());
      health.add("mcap_write_errors");
      return;
    }
    health.add("mcap_messages");
  }

  std::optional<usvt::dds::Topic<T>> topic_;
  usvt::dds::Entity writer_;
  usvt::dds::Entity recorder_;
  McapSink* mcap_ = nullptr;
  std::uint16_t channel_ = 0;
};

struct Bridge {
  std::unique_ptr<McapSink> mcap;  // first: the outputs hold a pointer to it
  usvt::dds::Input<usvt_msg_TrackList> tracks_in;
  usvt::dds::Input<usvt_msg_RadarClusters> clusters_in;
  Output<vision_msgs_msg_dds__Detection2DArray_> detections;
  Output<usvt_msgs_msg_dds__TrackArray_> tracks;
  Output<usvt_msgs_msg_dds__ClusterArray_> clusters;
};

Expected<Bridge> open_bridge(usvt::dds::Node& node, const Options& o) {
  const auto& p = node.participant();
  const auto qos = node.data_qos(usvt::dds::QosProfile::kReliable);
  auto tracks_in = usvt::dds::make_input<usvt_msg_TrackList>(p, usvt::dds::topics::kTracks, qos);
  auto clusters_in = usvt::dds::make_input<usvt_msg_RadarClusters>(p, usvt::dds::topics::kClusters, qos);
  std::unique_ptr<McapSink> mcap;
  if (!o.mcap.empty()) {
    auto sink = McapSink::open(o.mcap);
    if (!sink) return sink.status();
    mcap = std::move(*sink);
  }
  auto detections =
      Output<vision_msgs_msg_dds__Detection2DArray_>::open(p, o.detections_topic, o, mcap.get());
  auto tracks = Output<usvt_msgs_msg_dds__TrackArray_>::open(p, o.tracks_topic, o, mcap.get());
  auto clusters = Output<usvt_msgs_msg_dds__ClusterArray_>::open(p, o.clusters_topic, o, mcap.get());
  if (Status s = usvt::dds::first_error(tracks_in, clusters_in, detections, tracks, clusters); !s.is_ok())
    return s;
  return Bridge{std::move(mcap),        std::move(*tracks_in), std::move(*clusters_in),
                std::move(*detections), std::move(*tracks),    std::move(*clusters)};
}

// One pass: every track list and cluster list there is, converted and written.
void forward(Bridge& b, const Options& o, usvt::runtime::Health& health) {
  for (auto& s : usvt::dds::take_all(b.tracks_in, health)) {
    const usvt_msg_TrackList& in = s.get();
    health.add_processed();
    b.detections.publish([&](auto& out) { usvt::ros2_bridge::to_detections(in, o.frames, out); }, health,
                         "detections_out");
    b.tracks.publish([&](auto& out) { usvt::ros2_bridge::to_track_array(in, o.frames, out); }, health,
                     "track_arrays_out");
  }
  for (auto& s : usvt::dds::take_all(b.clusters_in, health)) {
    const usvt_msg_RadarClusters& in = s.get();
    b.clusters.publish([&](auto& out) { usvt::ros2_bridge::to_cluster_array(in, o.frames, out); }, health,
                       "cluster_arrays_out");
  }
}

int run(usvt::dds::Node& node, const Options& o) {
  auto& logger = usvt::log::get();
  auto bridge = open_bridge(node, o);
  if (!bridge) {
    logger.error("{}", bridge.status().to_string());
    return usvt::runtime::kExitDdsSetup;
  }
  auto waitset = usvt::dds::WaitSet::create(node.participant());
  if (!waitset || !waitset->attach_reader(bridge->tracks_in.reader.handle(), 1).is_ok() ||
      !waitset->attach_reader(bridge->clusters_in.reader.handle(), 2).is_ok()) {
    logger.error("ros2 bridge: cannot set up the waitset");
    return usvt::runtime::kExitDdsSetup;
  }
  auto wake = node.service().on_stop([&] { waitset->wake(); });
  node.service().ready("bridging to ROS 2");
  while (!node.service().stop_requested()) {
    node.service().heartbeat();
    if (auto woke = waitset->wait(std::chrono::milliseconds(200)); !woke) {
      logger.error("{}", woke.status().to_string());
      return usvt::runtime::kExitDdsFailure;
    }
    forward(*bridge, o, node.health());
  }
  if (bridge->mcap) {
    if (const Status s = bridge->mcap->close(); !s.is_ok()) {
      logger.error("--mcap: {}", s.to_string());
      return usvt::runtime::kExitFailure;
    }
  }
  return usvt::runtime::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-ros2-bridge")) return 0;
  CLI::App app{"usvt-ros2-bridge: usvt tracks and clusters as ROS 2 messages over DDS"};
  Options options;
  add_options(app, options);
  CLI11_PARSE(app, argc, argv);
  usvt::dds::Node node("ros2_bridge", options.node);
  if (!node.start().is_ok()) return usvt::runtime::kExitDdsSetup;
  return run(node, options);
}
