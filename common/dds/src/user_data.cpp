#include "usvt/dds/user_data.hpp"

#include <cstring>
#include <vector>

#include "usvt/dds/entity.hpp"

namespace usvt::dds {

bool qos_has_user_data(const dds_qos_t* qos, const char* tag) {
  void* value = nullptr;
  std::size_t size = 0;
  if (qos == nullptr || !dds_qget_userdata(qos, &value, &size) || value == nullptr) return false;
  const std::size_t n = std::strlen(tag);
  const bool same = size == n && std::memcmp(value, tag, n) == 0;
  dds_free(value);
  return same;
}

Expected<std::uint32_t> matched_stage_readers(dds_entity_t writer) {
  std::vector<dds_instance_handle_t> readers(16);
  dds_return_t n = 0;
  for (;;) {  // the list can grow between the calls
    n = dds_get_matched_subscriptions(writer, readers.data(), readers.size());
    if (n < 0) return dds_error(n, "matched subscriptions");
    if (static_cast<std::size_t>(n) <= readers.size()) break;
    readers.resize(static_cast<std::size_t>(n) + 16);
  }
  std::uint32_t stages = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    dds_builtintopic_endpoint_t* ep =
        dds_get_matched_subscription_data(writer, readers[static_cast<std::size_t>(i)]);
    if (ep == nullptr) continue;  // unmatched meanwhile
    if (!qos_has_user_data(ep->qos, kObserverUserData)) ++stages;
    dds_builtintopic_free_endpoint(ep);
  }
  return stages;
}

}  // namespace usvt::dds
