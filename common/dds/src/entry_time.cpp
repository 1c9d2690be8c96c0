#include "usvt/dds/entry_time.hpp"

#include "usvt/dds/user_data.hpp"

namespace usvt::dds {

bool written_by_player(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (ep == nullptr) return false;
  const bool player = qos_has_user_data(ep->qos, kPlayerUserData);
  dds_builtintopic_free_endpoint(ep);
  return player;
}

}  // namespace usvt::dds
