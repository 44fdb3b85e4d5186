#include "solvers/structure/static_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace swashplate::structure {

StaticSolver::StaticSolver(StructuralModel& model, StaticSolverOptions options)
    : model_(model), options_(options), solver_(options.linearSolver) {
  jacobian_ = model_.jacobianPattern();
  solver_.analyze(jacobian_);  // pattern fixed by the mesh: analyzed once for all iterations
  residual_.setZero(model_.freeDofCount());
  diagonalSlots_.resize(static_cast<std::size_t>(model_.freeDofCount()));
  for (int i = 0; i < model_.freeDofCount(); ++i) diagonalSlots_[static_cast<std::size_t>(i)] = jacobian_.slot(i, i);
  delta_.setZero(model_.freeDofCount());
}

namespace {
constexpr double kFloorFactor = 1e3;

// Scale of the forces in the current equilibrium: the larger of applied and internal forces, so
// that a zero-load step (or pure self-equilibrated internal forces) still has a meaningful norm.
double forceScale(const StructuralModel& model, double loadFactor, const Eigen::VectorXd& residual) {
  const Eigen::VectorXd fext = model.externalForces(loadFactor);
  const double ext = fext.lpNorm<Eigen::Infinity>();
  const double internal = (residual + fext).lpNorm<Eigen::Infinity>();
  return std::max({ext, internal, 1e-300});
}
}  // namespace

StaticStepReport StaticSolver::newton(double loadFactor) {
  StaticStepReport rep;
  rep.loadFactor = loadFactor;
  const int nFree = model_.freeDofCount();
  const double length = model_.characteristicLength();
  double firstResidual = -1.0;
  // Pass maxIterations + 1 only checks convergence of the last increment.
  for (int it = 1; it <= options_.maxIterations + 1; ++it) {
    model_.assemble(loadFactor, residual_, jacobian_);
    const double rNorm = residual_.lpNorm<Eigen::Infinity>();
    if (!std::isfinite(rNorm)) {
      rep.failure = "non-finite residual";
      return rep;
    }
    // Round-off floor: evaluating f_int costs about eps * |K| * L of absolute accuracy (axial
    // stiffness times coordinates), which for stiff members under tiny loads exceeds any relative
    // tolerance. Residuals below kFloorFactor * eps * max|K_ii| * L are treated as converged.
    double maxDiag = 0.0;
    for (const int sl : diagonalSlots_) {
      if (sl >= 0) maxDiag = std::max(maxDiag, std::abs(jacobian_.values[static_cast<std::size_t>(sl)]));
    }
    const double floor = kFloorFactor * std::numeric_limits<double>::epsilon() * maxDiag * length;
    const double scale = std::max(forceScale(model_, loadFactor, residual_), floor / options_.residualTolerance);
    rep.scaledResidual = rNorm / scale;
    if (firstResidual < 0.0) firstResidual = std::max(rep.scaledResidual, 1e-300);
    // Converged state: small residual and the previous increment was small (checked below). The
    // residual test is done before solving so a converged state costs no extra factorization.
    if (it > 1 && rep.scaledResidual <= options_.residualTolerance &&
        rep.scaledIncrement <= options_.incrementTolerance) {
      rep.converged = true;
      return rep;
    }
    if (it > options_.maxIterations) break;
    if (rep.scaledResidual > options_.divergenceFactor * firstResidual) {
      std::ostringstream msg;
      msg << "diverging: scaled residual " << rep.scaledResidual << " at iteration " << it;
      rep.failure = msg.str();
      return rep;
    }
    try {
      solver_.factor(jacobian_);
      delta_ = -residual_;
      solver_.solve(delta_);
    } catch (const SparseSolverError& e) {
      rep.failure = std::string("linear solver: ") + e.what();
      return rep;
    }
    double inc = 0.0;
    for (int n = 0; n < nFree; n += 6) {
      inc = std::max(inc, delta_.segment<3>(n).lpNorm<Eigen::Infinity>() / length);
      inc = std::max(inc, delta_.segment<3>(n + 3).lpNorm<Eigen::Infinity>());
    }
    rep.scaledIncrement = inc;
    rep.iterations = it;
    if (!std::isfinite(inc)) {
      rep.failure = "non-finite Newton increment";
      return rep;
    }
    model_.applyIncrement(delta_);
  }
  std::ostringstream msg;
  msg << "no convergence in " << options_.maxIterations << " iterations (scaled residual "
      << rep.scaledResidual << ", scaled increment " << rep.scaledIncrement << ")";
  rep.failure = msg.str();
  return rep;
}

StaticResult StaticSolver::solve(double finalLoadFactor, const StepCallback& onStep) {
  StaticResult res;
  const int steps = std::max(options_.loadSteps, 1);
  const double nominal = finalLoadFactor / steps;
  double increment = nominal;
  double lambda = 0.0;
  int consecutiveCuts = 0;
  std::vector<NodeState> lastConverged = model_.state();
  while (std::abs(finalLoadFactor - lambda) > 1e-12 * std::max(1.0, std::abs(finalLoadFactor))) {
    double target = lambda + increment;
    // Never overshoot the final load (and do not leave a sliver of a step behind).
    if ((finalLoadFactor - target) * (finalLoadFactor >= 0.0 ? 1.0 : -1.0) < 1e-9 * std::abs(nominal)) {
      target = finalLoadFactor;
    }
    StaticStepReport rep = newton(target);
    res.totalIterations += rep.iterations;
    res.steps.push_back(rep);
    if (rep.converged) {
      lambda = target;
      lastConverged = model_.state();
      consecutiveCuts = 0;
      if (onStep) onStep(lambda, model_);
      // Recover the nominal increment gradually after cuts.
      increment = std::copysign(std::min(std::abs(2.0 * increment), std::abs(nominal)), nominal);
      continue;
    }
    model_.setState(lastConverged);
    if (++consecutiveCuts > options_.maxStepCuts) {
      std::ostringstream msg;
      msg << "static solve failed at load factor " << lambda << " -> " << target << " after "
          << options_.maxStepCuts << " step cuts: " << rep.failure;
      res.failure = msg.str();
      res.loadFactor = lambda;
      return res;
    }
    ++res.stepCuts;
    increment *= 0.5;
  }
  res.converged = true;
  res.loadFactor = lambda;
  return res;
}

}  // namespace swashplate::structure
