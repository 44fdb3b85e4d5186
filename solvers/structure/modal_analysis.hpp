#pragma once
// Linear modal analysis about the model's current state: K phi = omega^2 M phi over the free DOFs.
//
// K is the static tangent (including load stiffness of follower and centrifugal loads at the load
// factor given), M the consistent mass. Both are symmetric at an equilibrium of conservative loads;
// the tiny finite-difference asymmetry of K is removed by symmetrization. Gyroscopic (Coriolis)
// terms of a rotating frame are NOT included: valid for modes they do not couple (e.g. flap of a
// straight untwisted blade); coupled rotating modes need the damped/gyroscopic eigenproblem.
// Dense generalized symmetric eigensolver: intended for reduced systems of a few thousand DOFs.
#include "solvers/structure/structural_model.hpp"

#include <Eigen/Core>

namespace swashplate::structure {

struct ModalResult {
  Eigen::VectorXd frequencies;  // rad/s, ascending
  Eigen::MatrixXd modes;        // columns: mass-normalized shapes over the free DOFs
};

ModalResult modalAnalysis(const StructuralModel& model, double loadFactor = 0.0);

}  // namespace swashplate::structure
