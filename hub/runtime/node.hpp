// What every process of a run holds on DDS: its participant on the run's domain, the protocol
// topics, its own announcement, its view of the other participants' announcements, and one
// Waiter that DDS samples and process signals both wake. The orchestrator and every server
// are built on one.
#pragma once

#include "hub/protocol/topics.hpp"
#include "hub/runtime/signals.hpp"
#include "hub/runtime/waiter.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace swashplate::casefile {
enum Role : int;
}

namespace swashplate::runtime {

struct Node {
  Node(uint32_t domain, const std::string& profile, std::chrono::milliseconds lease, SignalWatcher& signals);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  SignalWatcher& signals;
  transport::DomainParticipant participant;
  protocol::Topics topics;
  transport::GuardCondition wake;  // raised by the signal thread
  Waiter waiter;
  transport::Writer<swashplate_Participant> announce;
  transport::Reader<swashplate_Participant> peers;
};

// "structure", "aero", "control" or "unspecified": the role names of announcements and the CLI.
std::string roleName(casefile::Role role);
std::string hostName();

}  // namespace swashplate::runtime
