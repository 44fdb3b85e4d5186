// Structural multibody server (structure role, model "multibody"): a solvers/structure model built
// from the case (idl/case.proto, message Multibody), integrated in time with Lie-group
// generalized-alpha, its wet-surface stations riding on nodes (markers.hpp).
//   initialize: kinematics(0) at the reference configuration (with the initial rigid rotation);
//   advance(n): the coupled station loads(n) mapped to the nodes and the actuators(n), held over the
//               step (actuated joint coordinates follow a rate-continuous ramp; actuated joint forces
//               and torques are held), substeps of t_n -> t_n+1, then
//               kinematics(n+1) and sensors(n+1).
// A Newton failure throws with the solver's report (the run stops FAILED and says where).
//   checkpoint/restore: <directory>/<name>.multibody-state, a versioned blob with exact bit
//               patterns; a restored server continues bit for bit (multibody_server.cpp). The
//               orchestrator does not send checkpoint commands yet: only the unit tests call them.
// Not yet: a static equilibrium under the first aero loads
// (only the steady-rotation one, without rigid bodies and gravity); rigid bodies carry no
// sensors of their own (use their node).
#pragma once

#include "hub/runtime/server.hpp"
#include "solvers/structure/dynamic_solver.hpp"

#include <memory>
#include <optional>
#include <vector>

namespace swashplate::adapters {

// The sensor channels of a participant's Multibody block, in order: the case's sensors, then
// newton_iterations.
std::vector<protocol::Channel> multibodyChannels(const casefile::Participant&);
std::unique_ptr<runtime::Server> makeMultibody(const casefile::Case&, const casefile::Participant&);

// Where a multibody server's advance() calls spent their time, summed over the steps so far
// (steady clock; for benchmarks: adapters/structure/bench/shipped_bench.cpp). The four parts cover
// the whole of advance() except the clock reads themselves.
struct MultibodyProfile {
  long steps = 0;               // advance() calls
  long iterations = 0;          // Newton iterations, all substeps
  double loadSeconds = 0.0;     // station loads -> nodal loads, actuator inputs (applyLoads, ramps)
  double solveSeconds = 0.0;    // DynamicSolver::step over the substeps
  double markerSeconds = 0.0;   // marker kinematics of every surface
  double sensorSeconds = 0.0;   // sensor channels
  structure::DynamicStats solver;  // the solver's own split of solveSeconds
};
// The profile of a server made by makeMultibody; nullopt for any other server.
std::optional<MultibodyProfile> multibodyProfile(const runtime::Server& server);

}  // namespace swashplate::adapters
