#include "usvt/dds/entity.hpp"

#include <algorithm>

namespace usvt::dds {

Status dds_error(dds_return_t rc, const std::string& what) {
  return error(StatusCode::kDdsError, what + ": " + dds_strretcode(rc));
}

const char* to_string(QosProfile profile) {
  switch (profile) {
    case QosProfile::kSensor:
      return "sensor";
    case QosProfile::kLockstep:
      return "lockstep";
    case QosProfile::kLatched:
      return "latched";
    case QosProfile::kReliable:
      return "reliable";
  }
  return "unknown";
}

Expected<QosProfile> parse_qos_profile(const std::string& name) {
  if (name == "sensor") return QosProfile::kSensor;
  if (name == "lockstep") return QosProfile::kLockstep;
  if (name == "latched") return QosProfile::kLatched;
  if (name == "reliable") return QosProfile::kReliable;
  return error(StatusCode::kInvalidArgument,
               "unknown QoS profile '" + name + "' (expected sensor, lockstep, latched or reliable)");
}

QosPtr make_qos(QosProfile profile, int depth) {
  QosPtr qos(dds_create_qos());
  switch (profile) {
    case QosProfile::kSensor:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
      break;
    case QosProfile::kLockstep:
      // Writer: a write blocks for up to 1 s when readers are full (Writer::write retries); readers: a
      // bounded queue, so a slow reader stops acknowledging and the writer waits instead of dropping. With
      // ingest's flow control the queues are deep enough never to fill; the bound is the fallback.
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(qos.get(), std::max(depth, kLockstepMinSamples), DDS_LENGTH_UNLIMITED,
                               DDS_LENGTH_UNLIMITED);
      break;
    case QosProfile::kLatched:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
      break;
    case QosProfile::kReliable:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
      break;
  }
  return qos;
}

}  // namespace usvt::dds
