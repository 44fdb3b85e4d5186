// Run control: the requests of `swashplate ctl` and the status an orchestrator publishes
// (docs/PROTOCOL.md, "Run control"). C++ value types of the RunControl and RunStatus samples of
// idl/swashplate.idl and their codecs, apart from the per-step protocol (codec.hpp).
#pragma once

#include "hub/transport/topic.hpp"
#include "swashplate.h"

#include <cstdint>
#include <string>
#include <vector>

SWASHPLATE_TOPIC_TYPE(swashplate_RunControl);
SWASHPLATE_TOPIC_TYPE(swashplate_RunStatus);

namespace swashplate::protocol {

namespace topic {
inline constexpr const char* kRunControl = "swashplate_RunControl";  // Command: ctl -> orchestrator
inline constexpr const char* kRunStatus = "swashplate_RunStatus";    // Latched: orchestrator -> ctl
}  // namespace topic

enum class RunAction { Pause, Resume, Swap, Stop };
enum class RunState { Running, Paused, Stopping, Finished, Failed };

const char* toString(RunAction);  // "pause", "resume", "swap", "stop"
const char* toString(RunState);   // "RUNNING", "PAUSED", ...

struct RunRequest {
  std::string request_id;
  std::string requester;
  std::string run;
  uint32_t epoch = 0;  // 0: the one run of that name
  RunAction action = RunAction::Pause;
  std::string argument;
};

struct ParticipantStatus {
  std::string name;
  std::string role;
  std::string host;
  int32_t pid = 0;
  int32_t step = -1;
  std::string report = "-";
  double wall_time = 0.0;
};

struct ControlReply {
  std::string request_id;
  RunAction action = RunAction::Pause;
  bool accepted = false;
  std::string reason;
  int32_t step = -1;
};

struct RunStatus {
  std::string run;
  uint32_t epoch = 0;
  std::string host;
  int32_t pid = 0;
  RunState state = RunState::Running;
  int32_t step = -1;
  int32_t steps = 0;
  double time = 0.0;
  double start_time = 0.0;
  double end_time = 0.0;
  double steps_per_second = 0.0;
  double eta = -1.0;
  std::string output_dir;
  std::string detail;
  std::vector<ParticipantStatus> participants;
  std::vector<ControlReply> replies;
};

RunRequest decode(const swashplate_RunControl&);
RunStatus decode(const swashplate_RunStatus&);
void publish(const transport::Writer<swashplate_RunControl>&, const RunRequest&);
void publish(const transport::Writer<swashplate_RunStatus>&, const RunStatus&);

}  // namespace swashplate::protocol
