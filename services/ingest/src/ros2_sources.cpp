#include "ros2_sources.hpp"

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "usvt/common/log.hpp"
#include "usvt/ingest/ros2_decode.hpp"
#include "usvt/ros2/dds.hpp"

namespace usvt::ingest_node {
namespace {

namespace r2 = ingest::ros2;

constexpr const char* kLiveSequence = "live";
constexpr std::uint64_t kLogFirst = 5;    // rejected messages logged one by one ...
constexpr std::uint64_t kLogEvery = 100;  // ... then every this many

// One ROS 2 topic: the DDS reader with ROS 2's QoS and a waitset on its data.
template <typename T>
class Subscription {
 public:
  static Expected<Subscription> open(const dds::Participant& participant,
                                     const ingest::Ros2TopicConfig& config) {
    auto topic = dds::Topic<T>::create(participant, config.dds_topic);
    if (!topic) return topic.status();
    const dds::QosPtr qos =
        ros2::make_qos(config.qos == ingest::Ros2Qos::kReliable, config.depth, /*for_writer=*/false);
    const dds_entity_t reader = dds_create_reader(participant.handle(), topic->handle(), qos.get(), nullptr);
    if (reader < 0) return dds::dds_error(reader, "create reader on '" + config.dds_topic + "'");
    dds::Entity owned_reader(reader);
    const dds_entity_t waitset = dds_create_waitset(participant.handle());
    if (waitset < 0) return dds::dds_error(waitset, "create waitset for '" + config.dds_topic + "'");
    dds::Entity owned_waitset(waitset);
    const dds_entity_t condition = dds_create_readcondition(reader, DDS_ANY_STATE);
    if (condition < 0)
      return dds::dds_error(condition, "create read condition on '" + config.dds_topic + "'");
    const dds_return_t rc = dds_waitset_attach(waitset, condition, 0);
    if (rc < 0) return dds::dds_error(rc, "attach read condition of '" + config.dds_topic + "'");
    return Subscription(std::move(*topic), std::move(owned_reader), std::move(owned_waitset));
  }

  // The next valid sample, waiting at most timeout_ms; nullopt when none came.
  Expected<std::optional<dds::Owned<T>>> next(int timeout_ms) {
    auto taken = take_one();
    if (!taken || taken->has_value()) return taken;
    const dds_return_t rc = dds_waitset_wait(waitset_.handle(), nullptr, 0, DDS_MSECS(timeout_ms));
    if (rc < 0) return dds::dds_error(rc, "wait on '" + topic_.name() + "'");
    if (rc == 0) return std::optional<dds::Owned<T>>();
    return take_one();
  }
  [[nodiscard]] const std::string& topic() const { return topic_.name(); }

 private:
  Subscription(dds::Topic<T> topic, dds::Entity reader, dds::Entity waitset)
      : topic_(std::move(topic)), reader_(std::move(reader)), waitset_(std::move(waitset)) {}

  Expected<std::optional<dds::Owned<T>>> take_one() {
    dds::Owned<T> sample;
    void* pointer = &sample.get();
    dds_sample_info_t info;
    for (;;) {
      const dds_return_t n = dds_take(reader_.handle(), &pointer, &info, 1, 1);
      if (n < 0) return dds::dds_error(n, "take on '" + topic_.name() + "'");
      if (n == 0) return std::optional<dds::Owned<T>>();
      if (!info.valid_data) continue;  // an instance state change, no data
      sample.set_sample_info(info);
      return std::optional<dds::Owned<T>>(std::move(sample));
    }
  }

  // Declared so that the waitset goes first, then the reader (with its read condition), then the topic.
  dds::Topic<T> topic_;
  dds::Entity reader_;
  dds::Entity waitset_;
};

// What every ROS 2 source shares: stamping, counting and logging what it refuses.
class Stream {
 public:
  Stream(std::string sensor, std::string topic, ingest::SensorClockConfig clock)
      : sensor_(std::move(sensor)), topic_(std::move(topic)), stamper_(clock) {}

  std::int64_t stamp(const std_msgs_msg_dds__Header_& header) {
    return stamper_.stamp(r2::to_ns({header.stamp.sec, header.stamp.nanosec}), ingest::realtime_now_ns());
  }
  void accepted() { ++samples_; }
  // Logs (the first few, then every kLogEvery-th) and counts a message that cannot be used.
  void reject(const Status& why) {
    ++rejected_;
    if (rejected_ <= kLogFirst || rejected_ % kLogEvery == 0) {
      log::get().warn("ros2 {} '{}': message rejected: {} (rejected so far: {})", sensor_, topic_,
                      why.message(), rejected_);
    }
  }
  [[nodiscard]] ingest::SourceHealth health() const {
    ingest::SourceHealth h;
    h.name = sensor_;
    h.samples = samples_;
    h.errors = rejected_;
    h.clock_offset_ns = stamper_.offset_estimate_ns();
    h.counters = {{"ros2_rejected", rejected_}};
    return h;
  }

 private:
  std::string sensor_;
  std::string topic_;
  ingest::SensorStamper stamper_;
  std::uint64_t samples_ = 0;
  std::uint64_t rejected_ = 0;
};

// The members of a received PointCloud2 as the decoder's view (the data stays in the sample).
r2::PointCloudView view_of(const sensor_msgs_msg_dds__PointCloud2_& m) {
  r2::PointCloudView v;
  v.height = m.height;
  v.width = m.width;
  for (std::uint32_t i = 0; i < m.fields._length; ++i) {
    const sensor_msgs_msg_dds__PointField_& f = m.fields._buffer[i];
    v.fields.push_back({f.name != nullptr ? f.name : "", f.offset, f.datatype, f.count});
  }
  v.is_bigendian = m.is_bigendian;
  v.point_step = m.point_step;
  v.row_step = m.row_step;
  v.data = m.data._buffer;
  v.size = m.data._length;
  v.is_dense = m.is_dense;
  return v;
}

// Takes the next message off `sub`, converts it with `convert` (Expected<Sample>), counts what it refuses.
template <typename Sample, typename Message, typename Convert>
Expected<std::optional<Sample>> next_converted(Subscription<Message>& sub, Stream& stream, int timeout_ms,
                                               Convert convert) {
  auto message = sub.next(timeout_ms);
  if (!message) return message.status();
  if (!message->has_value()) return std::optional<Sample>();
  Expected<Sample> sample = convert((*message)->get());
  if (!sample) {
    stream.reject(sample.status());
    return std::optional<Sample>();
  }
  stream.accepted();
  return std::optional<Sample>(std::move(*sample));
}

class Ros2RadarSource final : public ingest::RadarSource {
 public:
  Ros2RadarSource(Subscription<sensor_msgs_msg_dds__PointCloud2_> sub, const ingest::Ros2RadarConfig& config)
      : sub_(std::move(sub)), stream_("radar", sub_.topic(), config.topic.clock), fields_(config.fields) {}

  Expected<std::optional<RadarScan>> next(int timeout_ms) override {
    return next_converted<RadarScan>(sub_, stream_, timeout_ms, [this](const auto& m) { return convert(m); });
  }
  [[nodiscard]] ingest::SourceHealth health() const override {
    ingest::SourceHealth h = stream_.health();
    h.counters.emplace_back("ros2_invalid_points", invalid_points_);
    return h;
  }

 private:
  Expected<RadarScan> convert(const sensor_msgs_msg_dds__PointCloud2_& m) {
    auto cloud = r2::decode_point_cloud(view_of(m), fields_);
    if (!cloud) return cloud.status();
    invalid_points_ += cloud->invalid_points;
    RadarScan scan;
    scan.sequence = kLiveSequence;
    scan.stamp_ns = stream_.stamp(m.header);
    scan.points = std::move(cloud->points);
    return scan;
  }

  Subscription<sensor_msgs_msg_dds__PointCloud2_> sub_;
  Stream stream_;
  r2::RadarFieldMap fields_;
  std::uint64_t invalid_points_ = 0;
};

// sensor_msgs/Image or sensor_msgs/CompressedImage (M) as camera frames, numbered from 1.
template <typename M>
class Ros2CameraSource final : public ingest::CameraSource {
 public:
  Ros2CameraSource(Subscription<M> sub, const ingest::Ros2CameraConfig& config)
      : sub_(std::move(sub)), stream_("camera", sub_.topic(), config.topic.clock), output_(config.output) {}

  Expected<std::optional<CameraFrame>> next(int timeout_ms) override {
    return next_converted<CameraFrame>(sub_, stream_, timeout_ms, [this](const M& m) {
      Expected<CameraFrame> frame = decode(m);
      if (frame) {
        frame->sequence = kLiveSequence;
        frame->frame = ++frames_;
        frame->stamp_ns = stream_.stamp(m.header);
      }
      return frame;
    });
  }
  [[nodiscard]] ingest::SourceHealth health() const override { return stream_.health(); }

 private:
  Expected<CameraFrame> decode(const sensor_msgs_msg_dds__Image_& m) const {
    r2::ImageView v;
    v.height = m.height;
    v.width = m.width;
    v.encoding = m.encoding != nullptr ? m.encoding : "";
    v.step = m.step;
    v.data = m.data._buffer;
    v.size = m.data._length;
    return r2::decode_image(v, output_);
  }
  Expected<CameraFrame> decode(const sensor_msgs_msg_dds__CompressedImage_& m) const {
    return r2::decode_compressed_image(m.format != nullptr ? m.format : "", m.data._buffer, m.data._length,
                                       output_);
  }

  Subscription<M> sub_;
  Stream stream_;
  r2::ImageOutput output_;
  std::uint32_t frames_ = 0;
};

class Ros2GpsSource final : public ingest::GpsSource {
 public:
  Ros2GpsSource(Subscription<sensor_msgs_msg_dds__NavSatFix_> sub, const ingest::Ros2TopicConfig& config)
      : sub_(std::move(sub)), stream_("gps", sub_.topic(), config.clock) {}

  Expected<std::optional<GpsFix>> next(int timeout_ms) override {
    return next_converted<
        GpsFix>(sub_, stream_, timeout_ms, [this](const sensor_msgs_msg_dds__NavSatFix_& m) {
      Expected<GpsFix> fix = r2::decode_nav_sat_fix({m.status.status, m.latitude, m.longitude, m.altitude});
      if (fix) fix->stamp_ns = stream_.stamp(m.header);
      return fix;
    });
  }
  [[nodiscard]] ingest::SourceHealth health() const override { return stream_.health(); }

 private:
  Subscription<sensor_msgs_msg_dds__NavSatFix_> sub_;
  Stream stream_;
};

class Ros2ImuSource final : public ingest::ImuSource {
 public:
  Ros2ImuSource(Subscription<sensor_msgs_msg_dds__Imu_> sub, const ingest::Ros2TopicConfig& config)
      : sub_(std::move(sub)), stream_("imu", sub_.topic(), config.clock) {}

  Expected<std::optional<ImuSample>> next(int timeout_ms) override {
    return next_converted<ImuSample>(sub_, stream_, timeout_ms, [this](const sensor_msgs_msg_dds__Imu_& m) {
      r2::ImuView v;
      v.qx = m.orientation.x;
      v.qy = m.orientation.y;
      v.qz = m.orientation.z;
      v.qw = m.orientation.w;
      v.has_orientation = m.orientation_covariance[0] != -1.0;
      v.angular_velocity_radps[0] = m.angular_velocity.x;
      v.angular_velocity_radps[1] = m.angular_velocity.y;
      v.angular_velocity_radps[2] = m.angular_velocity.z;
      Expected<ImuSample> sample = r2::decode_imu(v);
      if (sample) sample->stamp_ns = stream_.stamp(m.header);
      return sample;
    });
  }
  [[nodiscard]] ingest::SourceHealth health() const override { return stream_.health(); }

 private:
  Subscription<sensor_msgs_msg_dds__Imu_> sub_;
  Stream stream_;
};

// Opens the subscription and wraps it in Source (constructed from it and `config`) into `slot`.
template <typename Message, typename Source, typename Slot, typename Config>
Status open_into(const dds::Participant& participant, const ingest::Ros2TopicConfig& topic,
                 const Config& config, Slot& slot) {
  auto sub = Subscription<Message>::open(participant, topic);
  if (!sub) return sub.status();
  log::get().info("ros2: reading '{}' ({}, {}, depth {})", topic.dds_topic,
                  dds::TypeSupport<Message>::descriptor()->m_typename, ingest::to_string(topic.qos),
                  topic.depth);
  slot = std::make_unique<Source>(std::move(*sub), config);
  return Status::ok();
}

}  // namespace

Status open_ros2_sources(const dds::Participant& participant, const ingest::Ros2LiveConfig& config,
                         ingest::LiveSources& sources) {
  const auto& camera = config.camera;
  if (camera.topic.enabled && camera.type == ingest::Ros2ImageType::kImage) {
    USVT_RETURN_IF_ERROR(
        (open_into<sensor_msgs_msg_dds__Image_, Ros2CameraSource<sensor_msgs_msg_dds__Image_>>(
            participant, camera.topic, camera, sources.camera)));
  }
  if (camera.topic.enabled && camera.type == ingest::Ros2ImageType::kCompressed) {
    USVT_RETURN_IF_ERROR((open_into<sensor_msgs_msg_dds__CompressedImage_,
                                    Ros2CameraSource<sensor_msgs_msg_dds__CompressedImage_>>(
        participant, camera.topic, camera, sources.camera)));
  }
  if (config.radar.topic.enabled) {
    USVT_RETURN_IF_ERROR((open_into<sensor_msgs_msg_dds__PointCloud2_, Ros2RadarSource>(
        participant, config.radar.topic, config.radar, sources.radar)));
  }
  if (config.gps.enabled) {
    USVT_RETURN_IF_ERROR((open_into<sensor_msgs_msg_dds__NavSatFix_, Ros2GpsSource>(
        participant, config.gps, config.gps, sources.gps)));
  }
  if (config.imu.enabled) {
    USVT_RETURN_IF_ERROR((open_into<sensor_msgs_msg_dds__Imu_, Ros2ImuSource>(participant, config.imu,
                                                                              config.imu, sources.imu)));
  }
  return Status::ok();
}

}  // namespace usvt::ingest_node
