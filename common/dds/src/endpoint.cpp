#include "usvt/dds/endpoint.hpp"

#include "usvt/dds/user_data.hpp"

namespace usvt::dds {

Expected<std::uint32_t> matched_count(dds_entity_t endpoint, bool is_writer) {
  if (is_writer) return matched_stage_readers(endpoint);  // observers (spy, viewers) do not count
  dds_subscription_matched_status_t st;
  const dds_return_t rc = dds_get_subscription_matched_status(endpoint, &st);
  if (rc < 0) return dds_error(rc, "subscription matched status");
  return st.current_count;
}

Status wait_for_matched(dds_entity_t endpoint, bool is_writer, std::uint32_t count,
                        std::chrono::milliseconds timeout, const std::atomic<bool>* cancel) {
  const dds_entity_t participant = dds_get_participant(endpoint);
  if (participant < 0) return dds_error(participant, "participant of endpoint");
  Entity waitset(dds_create_waitset(participant));
  if (!waitset.valid()) return dds_error(waitset.handle(), "create waitset");
  const uint32_t mask = is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS;
  dds_return_t rc = dds_set_status_mask(endpoint, mask);
  if (rc < 0) return dds_error(rc, "set status mask");
  rc = dds_waitset_attach(waitset.handle(), endpoint, 0);
  if (rc < 0) return dds_error(rc, "attach endpoint to waitset");
  const dds_time_t deadline = dds_time() + DDS_MSECS(timeout.count());
  for (;;) {
    auto current = matched_count(endpoint, is_writer);
    if (!current) return current.status();
    if (*current >= count) break;
    if (cancel != nullptr && cancel->load())
      return error(StatusCode::kCancelled, "waiting for matched peers");
    const dds_time_t now = dds_time();
    if (now >= deadline) {
      (void)dds_waitset_detach(waitset.handle(), endpoint);
      return error(StatusCode::kTimeout, "only " + std::to_string(*current) + " of " + std::to_string(count) +
                                             " peers matched after " + std::to_string(timeout.count()) +
                                             " ms");
    }
    // Wake at least every 100 ms to observe `cancel`.
    dds_waitset_wait_until(waitset.handle(), nullptr, 0, std::min(deadline, now + DDS_MSECS(100)));
  }
  (void)dds_waitset_detach(waitset.handle(), endpoint);
  return Status::ok();
}

Expected<WaitSet> WaitSet::create(const Participant& participant) {
  Entity ws(dds_create_waitset(participant.handle()));
  if (!ws.valid()) return dds_error(ws.handle(), "create waitset");
  Entity guard(dds_create_guardcondition(participant.handle()));
  if (!guard.valid()) return dds_error(guard.handle(), "create guard condition");
  const dds_return_t rc = dds_waitset_attach(ws.handle(), guard.handle(), kWakeId);
  if (rc < 0) return dds_error(rc, "attach guard condition");
  return WaitSet(std::move(ws), std::move(guard));
}

Status WaitSet::attach_reader(dds_entity_t reader, dds_attach_t id) {
  Entity condition(dds_create_readcondition(reader, DDS_ANY_STATE));
  if (!condition.valid()) return dds_error(condition.handle(), "create read condition");
  const dds_return_t rc = dds_waitset_attach(waitset_.handle(), condition.handle(), id);
  if (rc < 0) return dds_error(rc, "attach read condition");
  conditions_.push_back(std::move(condition));
  return Status::ok();
}

Expected<std::vector<dds_attach_t>> WaitSet::wait(std::chrono::milliseconds timeout) {
  std::vector<dds_attach_t> triggered(conditions_.size() + 1);
  const dds_return_t n =
      dds_waitset_wait(waitset_.handle(), triggered.data(), triggered.size(), DDS_MSECS(timeout.count()));
  if (n < 0) return dds_error(n, "waitset wait");
  triggered.resize(static_cast<std::size_t>(n));
  for (auto id : triggered) {
    if (id == kWakeId) {
      bool was = false;
      (void)dds_take_guardcondition(guard_.handle(), &was);
    }
  }
  return triggered;
}

void WaitSet::wake() {
  (void)dds_set_guardcondition(guard_.handle(), true);
}

}  // namespace usvt::dds
