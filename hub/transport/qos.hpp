// Named QoS profiles: the only QoS the protocol uses (docs/PROTOCOL.md lists which topic takes which).
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <memory>

namespace swashplate::transport {

enum class QosProfile {
  StepData,      // reliable, KEEP_ALL, volatile: accepted per-step data and iteration traffic
  Command,       // reliable, KEEP_ALL, volatile: step commands and reports
  Latched,       // reliable, KEEP_LAST 1 per instance, transient-local: run config, channel directory
  Announcement,  // Latched plus automatic liveliness with a lease: participant announcements
};

enum class Endpoint { Writer, Reader };

// Owns a dds_qos_t.
class Qos {
 public:
  explicit Qos(QosProfile profile, std::chrono::milliseconds lease = std::chrono::seconds(4),
               Endpoint endpoint = Endpoint::Writer);
  const dds_qos_t* get() const noexcept { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

}  // namespace swashplate::transport
