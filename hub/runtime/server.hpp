// The one server life cycle shared by every role (DESIGN.md section 1; Chrono's co-simulation node).
//
// Call order, driven by ParticipantRuntime from the orchestrator's step commands:
//   1. the factory builds the server from the case and its participant entry (after RunConfig);
//   2. sensorChannels() and actuatorChannels() once, to publish the channel directories, then
//      connect() with the directories of the signals it receives;
//   3. initialize(inputs, outputs) once: step-0 exchange (structure: no inputs, kinematics(0) out;
//      aero: kinematics(0) in, loads(0) out; control: sensors(0) in, actuators(0) out);
//   4. advance(context, inputs, outputs) per ADVANCE n: structure gets coupled loads(n) and
//      returns kinematics(n+1); aero gets kinematics(n+1) (serial) or kinematics(n) (parallel)
//      and returns loads(n+1); control gets sensors(n+1) (serial) or sensors(n) (parallel) and
//      returns actuators(n+1), which the structure applies over step n+1.
//      A server may take any number of internal steps; it never
//      communicates itself: the runtime does all exchange;
//   5. checkpoint/restore at step boundaries when commanded;
//   6. finish() on FINISH.
// Exceptions thrown by any call become a FAILED report carrying the message.
#pragma once

#include "hub/protocol/messages.hpp"

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::casefile {
class Case;
class Participant;
}  // namespace swashplate::casefile

namespace swashplate::runtime {

// Thrown by a server for a command its model does not implement; reported as NOT_SUPPORTED.
class NotSupported : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StepContext {
  protocol::Tag tag;  // tag.step = n: from t_n to t_n+1
  double time = 0.0;  // t_n, s
  double dt = 0.0;    // s
  protocol::Scheme scheme = protocol::Scheme::Serial;
};

// Node data per surface name (layouts: hub/protocol/layout.hpp), at time level `level`.
struct StepInputs {
  int32_t level = 0;
  double time = 0.0;
  std::map<std::string, std::vector<double>> surfaces;
  // Control: sensor values per producer; structure: actuator values per control participant.
  // Values are in the order of that producer's channel directory (see Server::connect).
  std::map<std::string, std::vector<double>> signals;
};

struct StepOutputs {
  std::map<std::string, std::vector<double>> surfaces;  // every surface the server produces
  std::vector<double> sensors;                          // one value per sensor channel
  std::vector<double> actuators;                        // control: one value per actuator channel
};

// Channel directories of the other participants, by producer name.
using Directories = std::map<std::string, std::vector<protocol::Channel>>;

class Server {
 public:
  virtual ~Server() = default;
  virtual std::vector<protocol::Channel> sensorChannels() const = 0;
  // Control servers publish actuators; the others none.
  virtual std::vector<protocol::Channel> actuatorChannels() const { return {}; }
  // Once, before initialize: the directories of the signals this server will receive (control:
  // every sensor producer's; structure: every controller's actuators), so it can resolve the
  // channels it uses to indices once instead of by name every step.
  virtual void connect(const Directories& /*sensors*/, const Directories& /*actuators*/) {}
  virtual void initialize(const StepInputs& inputs, StepOutputs& outputs) = 0;
  virtual void advance(const StepContext& context, const StepInputs& inputs, StepOutputs& outputs) = 0;
  // Until the coupled-run work lands, models say by name that they cannot checkpoint.
  virtual void checkpoint(const std::filesystem::path& /*directory*/) { throw NotSupported(model() + ": checkpoint is not supported"); }
  virtual void restore(const std::filesystem::path& /*directory*/) { throw NotSupported(model() + ": restore is not supported"); }
  virtual void finish() {}
  virtual std::string model() const = 0;
};

// Builds the server of one participant of the case. Provided by adapters/, which knows the models.
using ServerFactory =
    std::function<std::unique_ptr<Server>(const casefile::Case&, const casefile::Participant&)>;

}  // namespace swashplate::runtime
