#include "hub/transport/domain.hpp"

#include "hub/transport/dds_error.hpp"
#include "hub/transport/profiles.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace swashplate::transport {

std::string profileXml(const std::string& profile) {
  if (profile.empty() || profile == "loopback") return std::string(kLoopbackProfileXml);
  if (profile == "lan") return std::string(kLanProfileXml);
  std::ifstream in(profile);
  if (!in) {
    throw std::runtime_error(fmt::format(
        "DDS profile '{}': not a shipped profile (expected 'loopback' or 'lan') and not a readable file",
        profile));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

// Cyclone DDS allows one explicitly configured domain per id and process; participants share it.
std::shared_ptr<Entity> acquireDomain(uint32_t id, const std::string& profile) {
  static std::mutex mutex;
  static std::map<uint32_t, std::weak_ptr<Entity>> domains;
  std::lock_guard lock(mutex);
  if (auto existing = domains[id].lock()) return existing;
  const std::string xml = profileXml(profile);
  const dds_entity_t handle = dds_create_domain(id, xml.c_str());
  check(handle, fmt::format("create domain {} with profile '{}' (check the XML and the variables it uses)",
                            id, profile.empty() ? "loopback" : profile));
  auto domain = std::make_shared<Entity>(handle);
  domains[id] = domain;
  return domain;
}

}  // namespace

DomainParticipant::DomainParticipant(uint32_t domain_id, const std::string& profile)
    : domain_(acquireDomain(domain_id, profile)), domain_id_(domain_id) {
  participant_ = Entity(check(dds_create_participant(domain_id, nullptr, nullptr),
                              fmt::format("create participant on domain {}", domain_id)));
}

// The participant goes before the domain, which the shared_ptr deletes with the last participant.
DomainParticipant::~DomainParticipant() { participant_.reset(); }

}  // namespace swashplate::transport
