#pragma once
// Linear modal analysis about the model's current state: K phi = omega^2 M phi over the free DOFs.
//
// K is the static tangent (including load stiffness of follower and centrifugal loads at the load
// factor given), M the consistent mass. Both are symmetric at an equilibrium of conservative loads
// without applied moments; what asymmetry the spatial-update tangent keeps otherwise is removed by
// symmetrization. Gyroscopic (Coriolis)
// terms of a rotating frame are NOT included: valid for modes they do not couple (e.g. flap of a
// straight untwisted blade); coupled rotating modes need the damped/gyroscopic eigenproblem.
// Dense generalized symmetric eigensolver: intended for reduced systems of a few thousand DOFs.
// complexModalAnalysis (below) is the general one: gyroscopic, damped, with joints.
#include "solvers/structure/linearization.hpp"
#include "solvers/structure/static_solver.hpp"
#include "solvers/structure/structural_model.hpp"

#include <Eigen/Core>

#include <complex>
#include <string>
#include <vector>

namespace swashplate::structure {

struct ModalResult {
  Eigen::VectorXd frequencies;  // rad/s, ascending
  Eigen::MatrixXd modes;        // columns: mass-normalized shapes over the free DOFs
};

ModalResult modalAnalysis(const StructuralModel& model, double loadFactor = 0.0);

// Modes of the linearized equations of motion about the current state (linearization.hpp):
// mass, gyroscopic/damping and stiffness matrices in the chosen frame, joints eliminated by the
// null-space basis N of the constraint Jacobian, q = N y:
//   N^T M N y'' + N^T G N y' + N^T K N y = 0,
// solved as a first-order problem in x = [y; y'] (dense real Schur), in the shifted inverse form
// (see the .cpp) so the low modes keep full precision next to stiff axial and torsion modes. Each complex pair is reported once (Im lambda > 0), real eigenvalues (overdamped,
// divergence, rigid-body zeros) each once. The model state must hold a solution of the equations
// of motion (LinearizedSystem::equilibriumResidual says how well it does): e.g. a static
// equilibrium, or a steady rotation from solveSteadyRotation with frameAngularVelocity = the
// rotor speed (modes in the rotating frame, Coriolis included).
struct ComplexMode {
  std::complex<double> eigenvalue;  // lambda (1/s): x ~ exp(lambda t)
  double frequency = 0.0;           // damped frequency |Im lambda| (rad/s)
  double naturalFrequency = 0.0;    // |lambda| (rad/s)
  double dampingRatio = 0.0;        // -Re lambda / |lambda| (0 when lambda = 0)
  Eigen::VectorXcd shape;           // over the free DOFs, largest component 1
};

struct ComplexModalResult {
  std::vector<ComplexMode> modes;   // ascending damped frequency, then ascending Re lambda
  int coordinates = 0;              // independent coordinates (free DOFs minus constraint rank)
  int constraintRank = 0;
  double equilibriumResidual = 0.0; // see LinearizedSystem
};

ComplexModalResult complexModalAnalysis(const StructuralModel& model, const LinearizationOptions& options = {});
// The modes of an already linearized system (e.g. from linearize()).
ComplexModalResult complexModes(const LinearizedSystem& system);
// Modal assurance criterion |a^H b|^2 / (|a|^2 |b|^2) in [0, 1] (0 for a zero vector).
double modalAssurance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b);

// Static stability limit (modal analysis under preload): the lowest load factor lambda at which
// the tangent stiffness K(lambda) at the equilibrium under lambda * loads, which includes the
// geometric stiffness of the preload, becomes singular. The lowest eigenvalue mu(lambda) of
// (symmetrized) K is bracketed between lowerLoadFactor (mu > 0) and upperLoadFactor (mu < 0) and
// its zero found by the Illinois (modified regula falsi) method; each evaluation solves the static
// equilibrium from the reference with load stepping. For a perfect structure the fundamental path
// continues past the bifurcation (Newton follows it from the reference), so mu changes sign
// there. With joints, K is the static tangent (the multipliers' geometric stiffness included)
// projected on the null space N of the constraint Jacobian (N^T K N: the independent coordinates),
// and the mode is returned over the free DOFs (N v). The model is left at the equilibrium of the
// last evaluation.
struct BucklingOptions {
  double lowerLoadFactor = 0.0;
  double upperLoadFactor = 1.0;
  double tolerance = 1e-6;  // on the bracket width, relative to the load factor
  int maxIterations = 60;
  StaticSolverOptions staticSolver{};
};

struct BucklingResult {
  bool converged = false;
  double loadFactor = 0.0;  // critical load factor
  int evaluations = 0;      // static solutions + eigenproblems
  Eigen::VectorXd mode;     // eigenvector of the lowest eigenvalue at the last evaluation (free DOFs)
  std::string failure;      // why not converged
};

BucklingResult bucklingLoadFactor(StructuralModel& model, const BucklingOptions& options = {});

}  // namespace swashplate::structure
