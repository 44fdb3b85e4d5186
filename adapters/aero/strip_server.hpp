// Strip-theory aero server (aero role, model "strip"): binds solvers/aero/strip to the participant
// runtime. Every station of its surfaces is a blade section; kinematics in, force and moment per
// station out (inertial, at the station reference point, docs/FRAMES.md). One rotor disk
// (StripAero in idl/case.proto) carries the inflow model and the rotor sensor channels.
#pragma once

#include "hub/runtime/server.hpp"

#include <memory>
#include <vector>

namespace swashplate::adapters {

// The channel list does not depend on the case (the model catalog validates output.channels
// without it): rotor totals, then four sample stations of the first surface, the ones nearest to
// r/R = 0.25, 0.50, 0.75 and 0.95 by strip mid-span.
std::vector<protocol::Channel> stripChannels();
std::unique_ptr<runtime::Server> makeStripAero(const casefile::Case&, const casefile::Participant&);

}  // namespace swashplate::adapters
