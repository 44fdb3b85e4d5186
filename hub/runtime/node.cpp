#include "hub/runtime/node.hpp"

#include "case.pb.h"

#include <unistd.h>

namespace swashplate::runtime {

Node::Node(uint32_t domain, const std::string& profile, std::chrono::milliseconds lease, SignalWatcher& s)
    : signals(s),
      participant(domain, profile),
      topics(participant),
      wake(participant),
      waiter(participant),
      announce(participant, topics.participant, transport::QosProfile::Announcement, lease),
      peers(participant, topics.participant, transport::QosProfile::Announcement, lease) {
  signals.onSignal([this](int) { wake.trigger(); });
  waiter.watchGuard(wake, [] {});
}

Node::~Node() { signals.clearCallbacks(); }

std::string roleName(casefile::Role role) {
  switch (role) {
    case casefile::STRUCTURE: return "structure";
    case casefile::AERO: return "aero";
    case casefile::CONTROL: return "control";
    default: return "unspecified";
  }
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace swashplate::runtime
