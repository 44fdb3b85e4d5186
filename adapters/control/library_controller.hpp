// Control server, model "library": a user's controller in a shared library behind the C ABI of
// swashplate_controller.h, with sensor faults (solvers/control/sensor_faults.hpp) injected on the
// sensors before the library sees them.
#pragma once

#include "hub/runtime/server.hpp"

#include <memory>

namespace swashplate::adapters {

std::unique_ptr<runtime::Server> makeLibraryController(const casefile::Case&, const casefile::Participant&);
std::vector<protocol::Channel> libraryControllerSensorChannels();

}  // namespace swashplate::adapters
