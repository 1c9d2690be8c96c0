#pragma once

#include <string>

#include "usvt/dds/entity.hpp"

namespace usvt::dds {

struct ParticipantOptions {
  // DDS domain id; DDS_DOMAIN_DEFAULT uses the configuration's default (0 unless the XML says otherwise).
  dds_domainid_t domain_id = DDS_DOMAIN_DEFAULT;
  // Cyclone configuration: a file path, a "file://" URI or XML text. Empty: $CYCLONEDDS_URI or built-in
  // defaults.
  std::string config;
};

// A domain participant; if a configuration is given, it also owns the domain created with it.
class Participant {
 public:
  // Fails with kDdsError when the configuration is invalid or the domain cannot be created (e.g. the domain
  // already exists in this process with another configuration).
  static Expected<Participant> create(const ParticipantOptions& options = {});

  [[nodiscard]] dds_entity_t handle() const { return participant_.handle(); }
  [[nodiscard]] dds_domainid_t domain_id() const { return domain_id_; }

 private:
  Entity domain_;
  Entity participant_;
  dds_domainid_t domain_id_ = 0;
};

// The loopback configuration shipped in deploy/cyclonedds/loopback.xml, as a file:// URI resolved from a
// source tree.
std::string config_uri_for(const std::string& path);

}  // namespace usvt::dds
