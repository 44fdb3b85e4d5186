#include "solvers/structure/dynamic_solver.hpp"

#include "solvers/structure/discrete_gradient.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace swashplate::structure {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

DynamicSolver::DynamicSolver(StructuralModel& model, DynamicSolverOptions options)
    : model_(model), options_(options), solver_(options.linearSolver) {
  if (options_.scheme == DynamicScheme::GeneralizedAlpha && !(options_.rhoInf >= 0.0 && options_.rhoInf <= 1.0)) {
    throw std::invalid_argument("DynamicSolver: rho_inf must lie in [0, 1]");
  }
  if (options_.scheme == DynamicScheme::EnergyDecaying && !(options_.rhoInf >= 0.0 && options_.rhoInf < 1.0)) {
    throw std::invalid_argument("DynamicSolver: the energy-decaying scheme needs rho_inf in [0, 1) "
                                "(rho_inf = 1 is the energy-preserving scheme)");
  }
  if (options_.scheme == DynamicScheme::EnergyDecaying) {
    alpha_ = (1.0 - options_.rhoInf) / (2.0 * (1.0 + options_.rhoInf));
  }
  kappa_ = energyScheme() ? 0.5 + alpha_ : 1.0;
  if (!(options_.timeStep > 0.0)) throw std::invalid_argument("DynamicSolver: time step must be > 0");
  if (options_.corotationNode < -1 || options_.corotationNode >= model_.nodeCount()) {
    throw std::invalid_argument("DynamicSolver: corotationNode " + std::to_string(options_.corotationNode) +
                                " is not a node of the model (0.." + std::to_string(model_.nodeCount() - 1) +
                                ", or -1 for off)");
  }
  if (options_.corotateNodes && energyScheme()) {
    throw std::invalid_argument("DynamicSolver: corotateNodes is for the generalized-alpha scheme (the energy "
                                "schemes' midpoint matrix is not tested with it)");
  }
  const double rho = options_.rhoInf;
  alphaM_ = (2.0 * rho - 1.0) / (rho + 1.0);
  alphaF_ = rho / (rho + 1.0);
  gamma_ = 0.5 + alphaF_ - alphaM_;
  beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
  const int nodes = model_.nodeCount();
  for (int n = 0; n < nodes; ++n) {
    if (!model_.isPrescribed(n)) freeNodes_.push_back(n);
  }
  jacobian_ = model_.jacobianPattern();
  solver_.analyze(jacobian_);  // fixed pattern: one symbolic analysis for the whole run
  const int nu = model_.unknownCount();
  residual_.setZero(nu);
  delta_.setZero(nu);
  diagonalSlots_.resize(static_cast<std::size_t>(model_.freeDofCount()));
  for (int i = 0; i < model_.freeDofCount(); ++i) diagonalSlots_[static_cast<std::size_t>(i)] = jacobian_.slot(i, i);
  a_ = model_.accelerations();
  du_.assign(static_cast<std::size_t>(nodes), Vec6::Zero());
  rotationMaps_.assign(static_cast<std::size_t>(nodes), Mat3::Identity());
  if (options_.corotateNodes) factoredNodeRotations_.assign(static_cast<std::size_t>(nodes), Mat3::Identity());
  if (options_.corotateNodes || options_.corotationNode >= 0) {
    corotations_.assign(static_cast<std::size_t>(nodes), Mat3::Identity());
    positionMultipliers_ = model_.positionMultipliers();
  }
  setCoefficients(options_.timeStep);
  if (model_.multiplierCount() > 0) {
    // Scale constraints like the iteration matrix they sit in (Bottasso, Bauchau & Cardona):
    // the largest diagonal entry of beta' M + gamma' G + K at the initial state.
    model_.setConstraintScale(1.0);
    AssemblyOptions opt{1.0, true, betaPrime_, gammaPrime_};
    model_.assembleSystem(opt, residual_, &jacobian_);
    double d = 0.0;
    for (const int sl : diagonalSlots_) {
      if (sl >= 0) d = std::max(d, std::abs(jacobian_.values[static_cast<std::size_t>(sl)]));
    }
    model_.setConstraintScale(d > 0.0 ? d : 1.0);
  }
}

void DynamicSolver::setCoefficients(double h) {
  if (energyScheme()) {
    // v_n+1 = (dU/h - (1/2 - alpha) v_n)/kappa, vdot = (v_n+1 - v_n)/h: the matrix factors of
    // the Jacobian divided by kappa (header).
    betaPrime_ = 1.0 / (h * h * kappa_ * kappa_);
    gammaPrime_ = 1.0 / (h * kappa_);
    accelerationFactor_ = 1.0 / (h * h * kappa_);
    return;
  }
  betaPrime_ = (1.0 - alphaM_) / (h * h * beta_ * (1.0 - alphaF_));
  gammaPrime_ = gamma_ / (h * beta_);
  accelerationFactor_ = betaPrime_;
}

EnergyReport DynamicSolver::energy() const {
  EnergyReport e;
  e.kinetic = model_.kineticEnergy();
  e.strain = model_.strainEnergy();
  e.springs = model_.springPotentialEnergy();
  e.gravity = model_.gravityPotentialEnergy();
  return e;
}

double DynamicSolver::assembleResidual(AssemblyNorms& norms) {
  if (!energyScheme()) {
    const AssemblyOptions opt{1.0, true, betaPrime_, gammaPrime_};
    model_.assembleSystem(opt, residual_, nullptr, &norms);
    return 0.0;
  }
  DiscreteStep stepData;
  stepData.start = &qSaved_;
  stepData.startVelocity = &vSaved_;
  stepData.timeStep = model_.time() - tSaved_;
  stepData.alpha = alpha_;
  return model_.assembleDiscreteStep(stepData, residual_, &norms);
}

void DynamicSolver::save() {
  qSaved_ = model_.state();
  vSaved_ = model_.velocities();
  vdotSaved_ = model_.accelerations();
  aSaved_ = a_;
  lambdaSaved_ = model_.multipliers();
  tSaved_ = model_.time();
}

void DynamicSolver::restore() {
  model_.mutableState() = qSaved_;
  model_.velocities() = vSaved_;
  model_.accelerations() = vdotSaved_;
  a_ = aSaved_;
  model_.multipliers() = lambdaSaved_;
  model_.setTime(tSaved_);
}

bool DynamicSolver::refreshMatrix(double h, std::string& failure) {
  auto t0 = Clock::now();
  for (const int n : freeNodes_) {
    rotationMaps_[static_cast<std::size_t>(n)] = tangentOperator(du_[static_cast<std::size_t>(n)].tail<3>());
  }
  AssemblyOptions opt{1.0, true, betaPrime_, gammaPrime_, &rotationMaps_};
  opt.finiteDifferenceBeamTangent = options_.finiteDifferenceBeamTangent;
  // Into a scratch residual: the energy schemes' residual (residual_) is not assembleSystem's.
  if (energyScheme()) {
    // The energy schemes' forces live at the midpoint configuration: so does their matrix (the
    // stiffness of a stiff member turning through the step points the right way).
    const std::vector<NodeState> end = model_.state();
    auto& q = model_.mutableState();
    for (const int n : freeNodes_) {
      const auto i = static_cast<std::size_t>(n);
      q[i] = stepMidpoint(qSaved_[i], du_[i]);
    }
    model_.assembleSystem(opt, matrixResidual_, &jacobian_);
    q = end;
  } else {
    model_.assembleSystem(opt, matrixResidual_, &jacobian_);
  }
  stats_.jacobianSeconds += secondsSince(t0);
  ++stats_.jacobianEvaluations;
  double maxDiag = 0.0;
  for (const int sl : diagonalSlots_) {
    if (sl >= 0) maxDiag = std::max(maxDiag, std::abs(jacobian_.values[static_cast<std::size_t>(sl)]));
  }
  // Round-off level of a residual entry: eps * |S| * L with margin (stiff members, tiny motion).
  roundOffFloor_ = 1e3 * std::numeric_limits<double>::epsilon() * maxDiag * model_.characteristicLength();
  t0 = Clock::now();
  try {
    solver_.factor(jacobian_);
  } catch (const SparseSolverError& e) {
    stats_.factorSeconds += secondsSince(t0);
    factoredStep_ = -1.0;
    failure = std::string("linear solver: ") + e.what();
    return false;
  }
  stats_.factorSeconds += secondsSince(t0);
  factoredStep_ = h;
  if (options_.corotationNode >= 0) {
    factoredRotation_ = model_.state()[static_cast<std::size_t>(options_.corotationNode)].rotation;
  }
  if (options_.corotateNodes) {
    const auto& q = model_.state();  // factoredNodeRotations_ sized in the constructor
    // Every node, not only the free ones: a joint's node B may be prescribed (solveNodeCorotated).
    for (std::size_t n = 0; n < q.size(); ++n) factoredNodeRotations_[n] = q[n].rotation;
  }
  return true;
}

void DynamicSolver::solveCorotated() {
  // delta = Q S^-1 Q^T r, the same Q for every node (see corotationNode).
  const Mat3 q = model_.state()[static_cast<std::size_t>(options_.corotationNode)].rotation *
                 factoredRotation_.transpose();
  if ((q - Mat3::Identity()).lpNorm<Eigen::Infinity>() == 0.0) {
    solver_.solve(delta_);
    return;
  }
  std::fill(corotations_.begin(), corotations_.end(), q);
  // The joints' multipliers stay here. Turned with the hub, the shipped BO105 case converged in
  // 3.2 instead of 9.5 iterations, to a final tip flap 4.4e-7 m (1.3e-6 m over the run) off full
  // Newton at tolerances 1e-12, against 9e-9 for the node-by-node mode and 1e-10 unturned. Not an
  // inconsistency (session 6, docs/PERFORMANCE.md): every step meets the tolerances (the true
  // remaining error, a fresh Newton increment at each accepted state, stays below 5.5e-9) and the
  // difference vanishes with them (2e-8 at 1e-10, 1e-9 at 1e-12); the hub-turned stale matrix
  // leaves its per-step error in the blades' own flap and pitch always on one side, so it adds up
  // over the run. The node-by-node mode is the one to turn multipliers with.
  solveTurned(false);
}

void DynamicSolver::solveNodeCorotated() {
  // Q_n = R_n R_n,factored^T per node (see corotateNodes).
  const auto& q = model_.state();
  for (std::size_t i = 0; i < q.size(); ++i) corotations_[i] = q[i].rotation * factoredNodeRotations_[i].transpose();
  solveTurned(true);
}

void DynamicSolver::solveTurned(bool multipliers) {
  // delta = Qd S^-1 Qd^T r with the node turns in corotations_. With `multipliers`: a joint's
  // position equations have inertial components, so their rows and multipliers turn too, with the
  // joint's node B (a joint on the ground: its rows then stay consistent with the node's turned
  // blocks); the rotation equations are in A's frame and stay.
  const Eigen::Index first = delta_.size() - model_.multiplierCount();
  const auto turn = [&](bool back) {
    const auto apply = [&](const Mat3& qn, Eigen::Index at) {
      delta_.segment<3>(at) = back ? Vec3(qn * delta_.segment<3>(at)) : Vec3(qn.transpose() * delta_.segment<3>(at));
    };
    for (const int n : freeNodes_) {
      const Mat3& qn = corotations_[static_cast<std::size_t>(n)];
      const int d = model_.dof(n, 0);
      apply(qn, d);
      apply(qn, d + 3);
    }
    if (multipliers)
      for (const auto& [m, node] : positionMultipliers_) apply(corotations_[static_cast<std::size_t>(node)], first + m);
  };
  turn(false);
  solver_.solve(delta_);
  turn(true);
}

double DynamicSolver::applyCorrection(double sign) {
  auto& q = model_.mutableState();
  auto& v = model_.velocities();
  auto& vdot = model_.accelerations();
  const double length = model_.characteristicLength();
  double inc = 0.0;
  for (const int n : freeNodes_) {
    const auto i = static_cast<std::size_t>(n);
    const Vec6 d = sign * delta_.segment<6>(model_.dof(n, 0));
    inc = std::max({inc, d.head<3>().lpNorm<Eigen::Infinity>() / length, d.tail<3>().lpNorm<Eigen::Infinity>()});
    du_[i] += d;
    vdot[i] += accelerationFactor_ * d;
    v[i] += gammaPrime_ * d;
    q[i].position = qSaved_[i].position + du_[i].head<3>();
    q[i].rotation = expMap(du_[i].tail<3>()) * qSaved_[i].rotation;
  }
  if (model_.multiplierCount() > 0) model_.multipliers() += (sign * kappa_) * delta_.tail(model_.multiplierCount());
  return inc;
}

Mat3 DynamicSolver::predictorFrame(const std::vector<NodeState>& q) const {
  return options_.corotationNode >= 0 ? q[static_cast<std::size_t>(options_.corotationNode)].rotation
                                      : Mat3::Identity();
}

namespace {
// Both 3-vectors of a node's 6-vector turned by r.
Vec6 turn(const Mat3& r, const Vec6& x) {
  Vec6 y;
  y << r * x.head<3>(), r * x.tail<3>();
  return y;
}
}  // namespace

DynamicSolver::Attempt DynamicSolver::attempt(double h) {
  Attempt at;
  setCoefficients(h);
  save();
  const double t1 = tSaved_ + h;
  model_.setTime(t1);  // prescribed nodes and joint drivers at t_n+1
  auto& q = model_.mutableState();
  auto& v = model_.velocities();
  auto& vdot = model_.accelerations();
  // Predictor: constant acceleration (vdot_n+1 = vdot_n), which is exact for steady rotation.
  // Energy schemes: v_n+1 = v_n + h vdot_n (vdot: the last step's mean acceleration).
  const double c1 = alphaF_ / (1.0 - alphaM_);
  const double c2 = (1.0 - alphaF_) / (1.0 - alphaM_);
  const double c3 = alphaM_ / (1.0 - alphaM_);
  const bool extrapolate = !energyScheme() && options_.predictor == DynamicPredictor::Extrapolated;
  if (extrapolate && historyStep_ != h) historyCount_ = 0;
  // Frames at t_n and t_n+1. setTime has moved a prescribed corotationNode to t_n+1; a free one (a
  // hub on a driven shaft joint, as in the shipped BO105 cases) is still at t_n here, so its frame at
  // t_n+1 is its own constant-acceleration prediction (exact for a steady spin). Taking it at t_n
  // left the blades' centripetal accelerations unturned: on the shipped BO105 the first residual
  // kept ~600 N along the blades' lag direction and the extrapolated predictor gained nothing.
  const Mat3 frame0 = predictorFrame(qSaved_);
  Mat3 frame1 = predictorFrame(q);
  if (extrapolate && options_.corotationNode >= 0 && !model_.isPrescribed(options_.corotationNode)) {
    const auto i = static_cast<std::size_t>(options_.corotationNode);
    const Vec3 a1 = (c1 * vdotSaved_[i] + c2 * vdotSaved_[i] - c3 * aSaved_[i]).tail<3>();
    const Vec3 dPsi = h * vSaved_[i].tail<3>() + h * h * (0.5 - beta_) * aSaved_[i].tail<3>() + h * h * beta_ * a1;
    frame1 = expMap(dPsi) * qSaved_[i].rotation;
  }
  for (const int n : freeNodes_) {
    const auto i = static_cast<std::size_t>(n);
    if (energyScheme()) {
      v[i] = vSaved_[i] + h * vdotSaved_[i];
      du_[i] = h * ((1.0 - kappa_) * vSaved_[i] + kappa_ * v[i]);
      vdot[i] = vdotSaved_[i];
    } else {
      vdot[i] = vdotSaved_[i];
      if (extrapolate) {
        // In the frame: b_n+1 = 3 b_n - 3 b_n-1 + b_n-2 (or 2 b_n - b_n-1, or b_n).
        Vec6 b = turn(frame0.transpose(), vdotSaved_[i]);
        if (historyCount_ >= 2) {
          b = 3.0 * b - 3.0 * history_[0][i] + history_[1][i];
        } else if (historyCount_ == 1) {
          b = 2.0 * b - history_[0][i];
        }
        vdot[i] = turn(frame1, b);
      }
      const Vec6 a1 = c1 * vdotSaved_[i] + c2 * vdot[i] - c3 * aSaved_[i];
      v[i] = vSaved_[i] + h * (1.0 - gamma_) * aSaved_[i] + h * gamma_ * a1;
      du_[i] = h * vSaved_[i] + h * h * (0.5 - beta_) * aSaved_[i] + h * h * beta_ * a1;
    }
    q[i].position = qSaved_[i].position + du_[i].head<3>();
    q[i].rotation = expMap(du_[i].tail<3>()) * qSaved_[i].rotation;
  }
  const int nFree = model_.freeDofCount();
  double previousResidual = -1.0;
  double firstResidual = -1.0;
  bool lastIncrementFresh = false;  // was the last increment solved with a matrix at its state?
  AssemblyNorms norms;
  for (int it = 1; it <= options_.maxIterations + 1; ++it) {
    auto t0 = Clock::now();
    at.loadWork = assembleResidual(norms);
    stats_.residualSeconds += secondsSince(t0);
    const double rNorm = residual_.head(nFree).lpNorm<Eigen::Infinity>();
    if (!std::isfinite(rNorm) || !std::isfinite(norms.constraint)) {
      at.failure = "non-finite residual";
      restore();
      return at;
    }
    const double scale = std::max({norms.force, roundOffFloor_ / options_.residualTolerance, 1e-300});
    at.residual = rNorm / scale;
    at.constraint = norms.constraint;
    if (it > 1 && at.residual <= options_.residualTolerance && at.increment <= options_.incrementTolerance &&
        at.constraint <= options_.constraintTolerance) {
      at.converged = true;
      break;
    }
    if (it > options_.maxIterations) {
      std::ostringstream msg;
      msg << "no convergence in " << options_.maxIterations << " iterations at t = " << t1
          << " (h = " << h << "): scaled residual " << at.residual << ", scaled increment "
          << at.increment << ", constraint violation " << at.constraint;
      at.failure = msg.str();
      restore();
      return at;
    }
    // The divergence reference is floored at the tolerance: a step whose first force residual is
    // ~0 (driven joints from rest: only the constraints are violated) must not read the round-off
    // of its next iterate as divergence.
    if (firstResidual < 0.0) firstResidual = std::max(at.residual, options_.residualTolerance);
    if (at.residual > options_.divergenceFactor * firstResidual) {
      std::ostringstream msg;
      msg << "diverging at t = " << t1 << " (h = " << h << "): scaled residual " << at.residual
          << " at iteration " << it;
      at.failure = msg.str();
      restore();
      return at;
    }
    // Modified Newton: when the reused matrix stops contracting the residual, the last increment
    // is undone (it came from a stale matrix and can be far off for stiff members turning through
    // large angles) and the matrix is refreshed at the state before it.
    if (!options_.modifiedNewton || factoredStep_ != h) {
      // Full Newton (or a new step size): the matrix at the current state. Assembled only after
      // the convergence test so a converged state costs no matrix.
      if (!refreshMatrix(h, at.failure)) {
        restore();
        return at;
      }
      ++at.jacobians;
      lastIncrementFresh = true;
    } else if (previousResidual > 0.0 && at.residual > options_.reuseContraction * previousResidual) {
      // A fresh Newton increment may raise the residual on its way to convergence: keep it then.
      if (!lastIncrementFresh) {
        applyCorrection(-1.0);
        at.residual = previousResidual;
      }
      if (!refreshMatrix(h, at.failure)) {
        restore();
        return at;
      }
      ++at.jacobians;
      lastIncrementFresh = true;
    } else {
      lastIncrementFresh = false;
    }
    previousResidual = at.residual;
    t0 = Clock::now();
    delta_ = -residual_;
    if (energyScheme()) delta_.head(nFree) /= kappa_;
    if (options_.modifiedNewton && options_.corotateNodes) {
      solveNodeCorotated();
    } else if (options_.modifiedNewton && options_.corotationNode >= 0) {
      solveCorotated();
    } else {
      solver_.solve(delta_);
    }
    stats_.solveSeconds += secondsSince(t0);
    ++at.iterations;
    const double inc = applyCorrection(1.0);
    at.increment = inc;
    if (!std::isfinite(inc)) {
      at.failure = "non-finite Newton increment";
      restore();
      return at;
    }
  }
  if (extrapolate) {
    // Converged: vdot_n joins the history (two allocations over the first two steps, none after:
    // swap and assign).
    std::swap(history_[0], history_[1]);
    history_[0].resize(q.size(), Vec6::Zero());
    for (const int n : freeNodes_) {
      const auto i = static_cast<std::size_t>(n);
      history_[0][i] = turn(frame0.transpose(), vdotSaved_[i]);
    }
    historyCount_ = std::min(historyCount_ + 1, 2);
    historyStep_ = h;
  }
  for (const int n : freeNodes_) {
    const auto i = static_cast<std::size_t>(n);
    a_[i] = energyScheme() ? vdot[i] : Vec6(c1 * vdotSaved_[i] + c2 * vdot[i] - c3 * aSaved_[i]);
  }
  model_.updateJointAngles();
  return at;
}

DynamicStepReport DynamicSolver::step() {
  DynamicStepReport rep;
  const double nominal = options_.timeStep;
  double remaining = nominal;
  double sub = nominal;
  int cuts = 0;
  while (remaining > 1e-9 * nominal) {
    sub = std::min(sub, remaining);
    Attempt at = attempt(sub);
    rep.iterations += at.iterations;
    rep.jacobianEvaluations += at.jacobians;
    rep.scaledResidual = at.residual;
    rep.scaledIncrement = at.increment;
    rep.constraintViolation = at.constraint;
    if (at.converged) {
      if (energyScheme()) rep.loadWork = rep.loadWork.value_or(0.0) + at.loadWork;
      remaining -= sub;
      continue;
    }
    if (++cuts > options_.maxStepCuts) {
      std::ostringstream msg;
      msg << "time step from t = " << model_.time() << " abandoned after " << options_.maxStepCuts
          << " step cuts (last h = " << sub << "): " << at.failure;
      rep.failure = msg.str();
      rep.stepCuts = cuts - 1;
      rep.time = model_.time();
      stats_.stepCuts += rep.stepCuts;
      stats_.iterations += rep.iterations;
      return rep;
    }
    sub *= 0.5;
  }
  rep.converged = true;
  rep.stepCuts = cuts;
  rep.time = model_.time();
  ++stats_.steps;
  stats_.iterations += rep.iterations;
  stats_.stepCuts += cuts;
  return rep;
}

}  // namespace swashplate::structure
