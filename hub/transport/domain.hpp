// A DDS domain participant on a domain configured from a named profile (deploy/cyclonedds/).
#pragma once

#include "hub/transport/entity.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace swashplate::transport {

// "loopback" (default) and "lan" are the profiles shipped in deploy/cyclonedds/, compiled in so a
// remote host needs only the binary; anything else is read as a path to a Cyclone DDS XML file.
// Throws std::runtime_error naming the profile when it is unknown or unreadable.
std::string profileXml(const std::string& profile);

class DomainParticipant {
 public:
  DomainParticipant(uint32_t domain_id, const std::string& profile);
  DomainParticipant(DomainParticipant&&) noexcept = default;
  DomainParticipant& operator=(DomainParticipant&&) noexcept = default;
  ~DomainParticipant();

  dds_entity_t handle() const noexcept { return participant_.handle(); }
  uint32_t domainId() const noexcept { return domain_id_; }

 private:
  std::shared_ptr<Entity> domain_;  // shared by every participant of this process on that domain
  Entity participant_;
  uint32_t domain_id_ = 0;
};

}  // namespace swashplate::transport
