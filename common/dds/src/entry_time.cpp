#include "usvt/dds/entry_time.hpp"

#include <cstring>

namespace usvt::dds {

bool written_by_player(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (ep == nullptr) return false;
  bool player = false;
  void* value = nullptr;
  std::size_t size = 0;
  if (ep->qos != nullptr && dds_qget_userdata(ep->qos, &value, &size) && value != nullptr) {
    const std::size_t n = std::strlen(kPlayerUserData);
    player = size == n && std::memcmp(value, kPlayerUserData, n) == 0;
  }
  dds_free(value);
  dds_builtintopic_free_endpoint(ep);
  return player;
}

}  // namespace usvt::dds
