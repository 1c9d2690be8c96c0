#include "usvt/dds/participant.hpp"

namespace usvt::dds {

std::string config_uri_for(const std::string& path) {
  if (path.rfind("file://", 0) == 0 || path.find('<') != std::string::npos) return path;
  return "file://" + path;
}

Expected<Participant> Participant::create(const ParticipantOptions& options) {
  Participant p;
  dds_domainid_t domain = options.domain_id;
  if (!options.config.empty()) {
    if (domain == DDS_DOMAIN_DEFAULT) domain = 0;
    const std::string config = config_uri_for(options.config);
    const dds_entity_t d = dds_create_domain(domain, config.c_str());
    if (d < 0)
      return dds_error(d, "create domain " + std::to_string(domain) + " with config '" + config + "'");
    p.domain_ = Entity(d);
  }
  const dds_entity_t h = dds_create_participant(domain, nullptr, nullptr);
  if (h < 0) return dds_error(h, "create participant on domain " + std::to_string(domain));
  p.participant_ = Entity(h);
  dds_domainid_t actual = 0;
  if (dds_get_domainid(h, &actual) == DDS_RETCODE_OK) p.domain_id_ = actual;
  return p;
}

}  // namespace usvt::dds
