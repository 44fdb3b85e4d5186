// Vortex-lattice aero server (aero role, model "vlm"): binds solvers/aero/vlm to the participant
// runtime with the same topics as the strip server, so the two are interchangeable. One lifting
// surface per surface it loads, one lattice column per station; all blades and wakes interact.
// Kinematics in, force and moment per station out (inertial, at the station reference point,
// docs/FRAMES.md). VlmAero in idl/case.proto carries the lattice, wake and rotor options.
#pragma once

#include "hub/runtime/server.hpp"

#include <memory>
#include <vector>

namespace swashplate::adapters {

// Independent of the case (the model catalog validates output.channels without it): rotor
// totals, then alpha and circulation at the first surface's stations nearest r/R = 0.25, 0.50,
// 0.75 and 0.95 by strip mid-span.
std::vector<protocol::Channel> vlmChannels();
std::unique_ptr<runtime::Server> makeVlmAero(const casefile::Case&, const casefile::Participant&);

}  // namespace swashplate::adapters
