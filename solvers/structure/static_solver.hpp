#pragma once
// Static equilibrium by Newton-Raphson with load stepping and step cutting.
//
// Each step solves r(q, lambda) = f_int(q) - lambda f_ext(q) = 0 from the last converged state.
// Rotations are updated multiplicatively, R <- exp(dtheta) R, so no rotation parametrization is
// ever accumulated and nothing is singular at large angles.
// Convergence requires BOTH
//   scaled residual  |r|_inf / max(|lambda f_ext|_inf, |f_int|_inf, floor/tol) <= residualTolerance
//     (floor = 1e3 eps max|K_ii| L: the round-off level of the residual of stiff members)
//   scaled increment max(|dx|_inf / L, |dtheta|_inf)                      <= incrementTolerance
// (L = model characteristic length). A step that fails (iteration limit, divergence, singular or
// ill-conditioned tangent, non-finite numbers) is retried with half the load increment from the
// last converged state, up to maxStepCuts consecutive halvings; the report then says why.
#include "solvers/structure/sparse_solver.hpp"
#include "solvers/structure/structural_model.hpp"

#include <functional>
#include <string>
#include <vector>

namespace swashplate::structure {

struct StaticSolverOptions {
  int loadSteps = 10;          // initial uniform load increments to reach the final load factor
  int maxIterations = 30;      // per load step
  double residualTolerance = 1e-9;
  double incrementTolerance = 1e-9;
  int maxStepCuts = 10;        // consecutive halvings before giving up
  double divergenceFactor = 1e8;  // residual growth (vs. the step's first) that aborts a step
  SparseSolverOptions linearSolver{};
};

struct StaticStepReport {
  double loadFactor = 0.0;   // load factor at the end of this (attempted) step
  int iterations = 0;
  double scaledResidual = 0.0;
  double scaledIncrement = 0.0;
  bool converged = false;
  std::string failure;       // empty if converged
};

struct StaticResult {
  bool converged = false;
  double loadFactor = 0.0;     // last converged load factor
  int totalIterations = 0;
  int stepCuts = 0;
  std::vector<StaticStepReport> steps;  // every attempt, converged or not, in order
  std::string failure;         // human-readable reason when !converged
};

class StaticSolver {
 public:
  // Called after every converged step with the current load factor (model holds the state).
  using StepCallback = std::function<void(double loadFactor, const StructuralModel& model)>;

  explicit StaticSolver(StructuralModel& model, StaticSolverOptions options = {});

  // Ramps the loads from the current load factor 0 (current model state) to finalLoadFactor.
  StaticResult solve(double finalLoadFactor = 1.0, const StepCallback& onStep = {});

  // One Newton solve at a fixed load factor from the current state (no stepping).
  StaticStepReport newton(double loadFactor);

  const SparseLuSolver& linearSolver() const { return solver_; }

 private:
  StructuralModel& model_;
  StaticSolverOptions options_;
  SparseLuSolver solver_;
  CscMatrix jacobian_;
  Eigen::VectorXd residual_;
  Eigen::VectorXd delta_;
  std::vector<int> diagonalSlots_;
};

}  // namespace swashplate::structure
