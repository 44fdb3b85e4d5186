// TEST PHYSICS controller server: u = -kp * position - kd * rate on two sensor channels, one
// actuator channel out. It proves the control path against an analytic closed loop.
#pragma once

#include "hub/runtime/server.hpp"

#include <memory>

namespace swashplate::adapters {

std::unique_ptr<runtime::Server> makePdController(const casefile::Case&, const casefile::Participant&);
std::vector<protocol::Channel> pdControllerSensorChannels();

}  // namespace swashplate::adapters
