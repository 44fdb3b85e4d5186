// Protocol topics: names, types and QoS. docs/PROTOCOL.md documents the same table.
#pragma once

#include "hub/transport/topic.hpp"
#include "swashplate.h"

SWASHPLATE_TOPIC_TYPE(swashplate_SurfaceKinematics);
SWASHPLATE_TOPIC_TYPE(swashplate_SurfaceLoads);
SWASHPLATE_TOPIC_TYPE(swashplate_ChannelDirectory);
SWASHPLATE_TOPIC_TYPE(swashplate_Signals);
SWASHPLATE_TOPIC_TYPE(swashplate_StepCommand);
SWASHPLATE_TOPIC_TYPE(swashplate_StepReport);
SWASHPLATE_TOPIC_TYPE(swashplate_Participant);
SWASHPLATE_TOPIC_TYPE(swashplate_RunConfig);

namespace swashplate::protocol {

namespace topic {
inline constexpr const char* kKinematics = "swashplate_SurfaceKinematics";  // StepData
inline constexpr const char* kLoads = "swashplate_SurfaceLoads";            // StepData, from aero servers
inline constexpr const char* kCoupledLoads = "swashplate_CoupledLoads";     // StepData, from the orchestrator
inline constexpr const char* kChannelDirectory = "swashplate_ChannelDirectory";  // Latched
inline constexpr const char* kSignals = "swashplate_Signals";               // StepData
inline constexpr const char* kStepCommand = "swashplate_StepCommand";       // Command
inline constexpr const char* kStepReport = "swashplate_StepReport";         // Command
inline constexpr const char* kParticipant = "swashplate_Participant";       // Announcement
inline constexpr const char* kRunConfig = "swashplate_RunConfig";           // Latched
}  // namespace topic

// Every protocol topic of one participant. Readers and writers are created by whoever needs them.
struct Topics {
  explicit Topics(const transport::DomainParticipant& p)
      : kinematics(p, topic::kKinematics),
        loads(p, topic::kLoads),
        coupled_loads(p, topic::kCoupledLoads),
        channel_directory(p, topic::kChannelDirectory),
        signals(p, topic::kSignals),
        step_command(p, topic::kStepCommand),
        step_report(p, topic::kStepReport),
        participant(p, topic::kParticipant),
        run_config(p, topic::kRunConfig) {}

  transport::Topic<swashplate_SurfaceKinematics> kinematics;
  transport::Topic<swashplate_SurfaceLoads> loads;
  transport::Topic<swashplate_SurfaceLoads> coupled_loads;
  transport::Topic<swashplate_ChannelDirectory> channel_directory;
  transport::Topic<swashplate_Signals> signals;
  transport::Topic<swashplate_StepCommand> step_command;
  transport::Topic<swashplate_StepReport> step_report;
  transport::Topic<swashplate_Participant> participant;
  transport::Topic<swashplate_RunConfig> run_config;
};

}  // namespace swashplate::protocol
