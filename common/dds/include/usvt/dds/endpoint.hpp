#pragma once
// Typed topics, writers and readers over the idlc-generated C types. A TypeSupport<T> specialisation maps
// each C type to its descriptor (usvt/dds/types.hpp has them for every usvt message).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "usvt/dds/entity.hpp"
#include "usvt/dds/participant.hpp"

namespace usvt::dds {

template <typename T>
struct TypeSupport;  // static const dds_topic_descriptor_t* descriptor();

// A sample of an idlc-generated type that owns the memory Cyclone allocated inside it (sequences, strings).
// A sample taken by Reader<T>::take also carries the writer's instance handle and DDS source timestamp.
template <typename T>
class Owned {
 public:
  Owned() { std::memset(&value_, 0, sizeof(T)); }
  ~Owned() { dds_sample_free(&value_, TypeSupport<T>::descriptor(), DDS_FREE_CONTENTS); }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Owned(Owned&& other) noexcept
      : publication_handle_(other.publication_handle_), source_timestamp_ns_(other.source_timestamp_ns_) {
    std::memcpy(&value_, &other.value_, sizeof(T));
    std::memset(&other.value_, 0, sizeof(T));
  }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      dds_sample_free(&value_, TypeSupport<T>::descriptor(), DDS_FREE_CONTENTS);
      std::memcpy(&value_, &other.value_, sizeof(T));
      std::memset(&other.value_, 0, sizeof(T));
      publication_handle_ = other.publication_handle_;
      source_timestamp_ns_ = other.source_timestamp_ns_;
    }
    return *this;
  }
  T& get() { return value_; }
  const T& get() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  // The writer that wrote the sample (0 if it was not taken from a reader).
  [[nodiscard]] dds_instance_handle_t publication_handle() const { return publication_handle_; }
  // When the writer wrote it (DDS source timestamp, ns since the Unix epoch; 0 if not taken from a reader).
  [[nodiscard]] std::int64_t source_timestamp_ns() const { return source_timestamp_ns_; }
  void set_sample_info(const dds_sample_info_t& info) {
    publication_handle_ = info.publication_handle;
    source_timestamp_ns_ = info.source_timestamp;
  }

 private:
  T value_;
  dds_instance_handle_t publication_handle_ = 0;
  std::int64_t source_timestamp_ns_ = 0;
};

template <typename T>
class Topic {
 public:
  static Expected<Topic> create(const Participant& participant, const std::string& name) {
    const dds_entity_t h =
        dds_create_topic(participant.handle(), TypeSupport<T>::descriptor(), name.c_str(), nullptr, nullptr);
    if (h < 0) return dds_error(h, "create topic '" + name + "'");
    return Topic(Entity(h), name);
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  Topic(Entity entity, std::string name) : entity_(std::move(entity)), name_(std::move(name)) {}
  Entity entity_;
  std::string name_;
};

// Blocks until `count` peers are matched (matched_count) or the timeout passes.
Status wait_for_matched(dds_entity_t endpoint, bool is_writer, std::uint32_t count,
                        std::chrono::milliseconds timeout, const std::atomic<bool>* cancel = nullptr);
// Currently matched peers of a writer (its readers but the observers: user_data.hpp) or of a reader.
Expected<std::uint32_t> matched_count(dds_entity_t endpoint, bool is_writer);

template <typename T>
class Writer {
 public:
  static Expected<Writer> create(const Participant& participant, const Topic<T>& topic, QosProfile profile,
                                 int depth = 8) {
    const QosPtr qos = make_qos(profile, depth);
    const dds_entity_t h = dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr);
    if (h < 0) return dds_error(h, "create writer on '" + topic.name() + "'");
    return Writer(Entity(h), topic.name(), profile);
  }

  // Writes one sample. For kLockstep a full reader queue blocks the call (back-pressure); it retries until
  // the sample is accepted or *cancel becomes true (then kCancelled).
  Status write(const T& sample, const std::atomic<bool>* cancel = nullptr) {
    for (;;) {
      const dds_return_t rc = dds_write(entity_.handle(), &sample);
      if (rc == DDS_RETCODE_OK) return Status::ok();
      if (rc != DDS_RETCODE_TIMEOUT || profile_ != QosProfile::kLockstep) {
        return dds_error(rc, "write on '" + topic_ + "'");
      }
      if (cancel != nullptr && cancel->load())
        return error(StatusCode::kCancelled, "write on '" + topic_ + "'");
    }
  }
  Status wait_for_readers(std::uint32_t count, std::chrono::milliseconds timeout,
                          const std::atomic<bool>* cancel = nullptr) const {
    return wait_for_matched(entity_.handle(), true, count, timeout, cancel);
  }
  [[nodiscard]] Expected<std::uint32_t> matched_readers() const {
    return matched_count(entity_.handle(), true);
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] const std::string& topic_name() const { return topic_; }

 private:
  Writer(Entity entity, std::string topic, QosProfile profile)
      : entity_(std::move(entity)), topic_(std::move(topic)), profile_(profile) {}
  Entity entity_;
  std::string topic_;
  QosProfile profile_;
};

template <typename T>
class Reader {
 public:
  static Expected<Reader> create(const Participant& participant, const Topic<T>& topic, QosProfile profile,
                                 int depth = 8) {
    const QosPtr qos = make_qos(profile, depth);
    const dds_entity_t h = dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr);
    if (h < 0) return dds_error(h, "create reader on '" + topic.name() + "'");
    return Reader(Entity(h), topic.name());
  }

  // Takes up to `max` samples (valid data only) and appends them to `out`; returns how many were taken.
  Expected<std::size_t> take(std::vector<Owned<T>>& out, std::size_t max = 16) {
    std::vector<Owned<T>> buffer(max);
    std::vector<void*> pointers(max);
    std::vector<dds_sample_info_t> infos(max);
    for (std::size_t i = 0; i < max; ++i)
      pointers[i] = &buffer[i].get();
    const dds_return_t n =
        dds_take(entity_.handle(), pointers.data(), infos.data(), max, static_cast<uint32_t>(max));
    if (n < 0) return dds_error(n, "take on '" + topic_ + "'");
    std::size_t taken = 0;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
      buffer[static_cast<std::size_t>(i)].set_sample_info(infos[static_cast<std::size_t>(i)]);
      out.push_back(std::move(buffer[static_cast<std::size_t>(i)]));
      ++taken;
    }
    return taken;
  }
  Status wait_for_writers(std::uint32_t count, std::chrono::milliseconds timeout,
                          const std::atomic<bool>* cancel = nullptr) const {
    return wait_for_matched(entity_.handle(), false, count, timeout, cancel);
  }
  [[nodiscard]] Expected<std::uint32_t> matched_writers() const {
    return matched_count(entity_.handle(), false);
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] const std::string& topic_name() const { return topic_; }

 private:
  Reader(Entity entity, std::string topic) : entity_(std::move(entity)), topic_(std::move(topic)) {}
  Entity entity_;
  std::string topic_;
};

// A waitset with a guard condition that wake() triggers (e.g. from Service::on_stop), and read conditions
// for readers.
class WaitSet {
 public:
  static Expected<WaitSet> create(const Participant& participant);
  // Wakes wait() when `reader` has unread data; `id` is returned by wait() for it.
  Status attach_reader(dds_entity_t reader, dds_attach_t id);
  // Returns the ids of triggered entries (empty on timeout); the guard's id is kWakeId.
  Expected<std::vector<dds_attach_t>> wait(std::chrono::milliseconds timeout);
  void wake();
  static constexpr dds_attach_t kWakeId = -1;

 private:
  WaitSet(Entity waitset, Entity guard) : waitset_(std::move(waitset)), guard_(std::move(guard)) {}
  Entity waitset_;
  Entity guard_;
  std::vector<Entity> conditions_;
};

}  // namespace usvt::dds
