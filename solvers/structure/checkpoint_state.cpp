// Checkpoint/restore of the structural model and of its dynamic solver: the state a time step
// carries (structural_model.hpp StructuralModel::CarriedState, dynamic_solver.hpp
// DynamicSolver::CarriedState). Serialization to bytes is the server's (adapters/structure).
#include "solvers/structure/dynamic_solver.hpp"
#include "solvers/structure/structural_model.hpp"

#include <stdexcept>
#include <string>

namespace swashplate::structure {

namespace {
void requireSize(const char* field, std::size_t found, std::size_t expected) {
  if (found != expected) {
    throw std::invalid_argument(std::string("restoreCarriedState: ") + field + " has " + std::to_string(found) +
                                " entries, expected " + std::to_string(expected) + " (the model restoring it)");
  }
}
}  // namespace

StructuralModel::CarriedState StructuralModel::carriedState() const {
  if (!finalized_) throw std::logic_error("StructuralModel::carriedState before finalize()");
  CarriedState c;
  c.state = state_;
  c.velocity = velocity_;
  c.acceleration = acceleration_;
  c.multipliers = lambda_;
  c.time = time_;
  c.constraintScale = constraintScale_;
  for (const JointData& j : joints_) {
    c.jointUnwrapped.push_back(j.angle);
    for (const double q : j.coordinates) c.jointUnwrapped.push_back(q);
  }
  for (const JointSpringDamper& s : jointSprings_) c.jointSpringForces.push_back(s.force);
  return c;
}

void StructuralModel::restoreCarriedState(const CarriedState& c) {
  if (!finalized_) throw std::logic_error("StructuralModel::restoreCarriedState before finalize()");
  requireSize("state", c.state.size(), state_.size());
  requireSize("velocity", c.velocity.size(), velocity_.size());
  requireSize("acceleration", c.acceleration.size(), acceleration_.size());
  requireSize("multipliers", static_cast<std::size_t>(c.multipliers.size()), static_cast<std::size_t>(lambda_.size()));
  requireSize("jointUnwrapped", c.jointUnwrapped.size(), 4 * joints_.size());
  requireSize("jointSpringForces", c.jointSpringForces.size(), jointSprings_.size());
  // setTime moves the prescribed nodes; the saved states (bit-identical for them) then win.
  setTime(c.time);
  state_ = c.state;
  velocity_ = c.velocity;
  acceleration_ = c.acceleration;
  lambda_ = c.multipliers;
  constraintScale_ = c.constraintScale;
  std::size_t k = 0;
  for (JointData& j : joints_) {
    j.angle = c.jointUnwrapped[k++];
    for (double& q : j.coordinates) q = c.jointUnwrapped[k++];
  }
  for (std::size_t i = 0; i < jointSprings_.size(); ++i) jointSprings_[i].force = c.jointSpringForces[i];
}

DynamicSolver::CarriedState DynamicSolver::carriedState() const { return {a_, roundOffFloor_}; }

void DynamicSolver::restoreCarriedState(const CarriedState& c) {
  requireSize("pseudoAcceleration", c.pseudoAcceleration.size(), a_.size());
  a_ = c.pseudoAcceleration;
  roundOffFloor_ = c.roundOffFloor;
  discardFactorization();
}

// Also restarts the extrapolated predictor's history, which is not part of the carried state:
// the checkpointed and the restored solver then both start it afresh and stay bit-identical.
void DynamicSolver::discardFactorization() {
  historyCount_ = 0;
  historyStep_ = -1.0;
  factoredStep_ = -1.0;
  factoredRotation_ = Mat3::Identity();
  solver_.discardFactorization();
}

}  // namespace swashplate::structure
