#include "hub/transport/qos.hpp"

#include <stdexcept>

namespace swashplate::transport {

Qos::Qos(QosProfile profile, std::chrono::milliseconds lease, Endpoint endpoint) : qos_(dds_create_qos()) {
  if (!qos_) throw std::bad_alloc();
  dds_qos_t* q = qos_.get();
  // A reliable writer blocks when a KEEP_ALL reader falls behind; a generous bound keeps a slow
  // recorder from failing the writer, and a truly stuck reader still surfaces as a timeout.
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(30));
  switch (profile) {
    case QosProfile::StepData:
    case QosProfile::Command:
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::Latched:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case QosProfile::Announcement:
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease.count()));
      break;
  }
  // A reader keeps every sample until taken: with KEEP_LAST 1 two writers of one key (two
  // processes announcing the same name) would overwrite each other unseen in the reader cache.
  if (endpoint == Endpoint::Reader) dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
}

}  // namespace swashplate::transport
