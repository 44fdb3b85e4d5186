#pragma once
// Time integration of the structural model with Newton iterations on the sparse KLU solver, by one
// of three schemes (DynamicScheme, selectable per analysis):
//  * GeneralizedAlpha (default): Lie-group generalized-alpha (Arnold & Bruls 2007; Bruls, Cardona
//    & Arnold 2012), below;
//  * EnergyPreserving and EnergyDecaying: energy-consistent midpoint schemes, at the end of this
//    comment.
//
// Per node the unknowns live on R^3 x SO(3) with SPATIAL velocities w (R' = skew(w) R). One step
// t_n -> t_n+1 = t_n + h solves the equations of motion at t_n+1 (forces are NOT alpha-weighted:
// the Arnold-Bruls form) together with
//   q_n+1 = exp(dU) q_n,  dU = h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_n+1
//   v_n+1 = v_n + h (1 - gamma) a_n + h gamma a_n+1
//   (1 - alpha_m) a_n+1 + alpha_m a_n = (1 - alpha_f) vdot_n+1 + alpha_f vdot_n
// with alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1), gamma = 1/2 + alpha_f - alpha_m,
// beta = (gamma + 1/2)^2 / 4: second order, unconditionally stable on linear problems, and the
// high-frequency spectral radius is rho_inf (1: no numerical damping).
// Newton corrects dU by delta; then vdot += beta' delta, v += gamma' delta, with
// beta' = (1 - alpha_m)/(h^2 beta (1 - alpha_f)), gamma' = gamma/(h beta); the iteration matrix is
// beta' M + gamma' G + K T(dU) (+ the scaled constraint Jacobian, also times T(dU)): T(dU) maps
// delta to the spatial increment. It matters for stiff members turning fast (EA >> EI: a percent
// of error in the axial direction swamps the bending terms). The configuration dependence of the
// inertial forces omits T (second order).
//
// Convergence needs all of: |r|_inf / force scale <= residualTolerance (force scale: the largest
// force entry of any element, load or reaction, floored at round-off), max(|dx|/L, |dtheta|) <=
// incrementTolerance, and |Phi|_inf <= constraintTolerance. A failed step (iteration limit,
// divergence, singular matrix, non-finite numbers) is retried from the saved state with half the
// step, up to maxStepCuts times, and the report says why it failed.
// Modified Newton (optional): the factorized iteration matrix is kept across iterations and steps
// and refreshed only when the residual contracts by less than reuseContraction per iteration, or
// the step size changed; with corotationNode set, the kept matrix is turned with that node, with
// corotateNodes node by node (each node's blocks with its own rotation since the factorization).
// Predictor (DynamicSolverOptions::predictor): constant spatial acceleration, or the accelerations
// of the last steps extrapolated in the frame of corotationNode (DynamicPredictor below).
//
// Energy-consistent schemes (discrete_gradient.hpp, structural_model_energy.cpp). Per node the
// unknown is again the step increment dU (q_n+1 = exp(dU) q_n), with the kinematics
//   dU = h ((1/2 - alpha) v_n + (1/2 + alpha) v_n+1)
// and the equations of motion of the step written as the balance of midpoint forces whose work
// over dU is exact: beams by strain averaging (stresses C((1/2 - alpha) e_n + (1/2 + alpha) e_n+1),
// Simo & Tarnow, ZAMP 43, 1992; Simo, Tarnow & Doblare, IJNME 38, 1995), masses by the midpoint of
// momenta (pi_n+1 - pi_n)/h, springs, stops and weight at the midpoint, each element closed to its
// exact energy change by the discrete-gradient correction of Gonzalez (J. Nonlinear Sci. 6, 1996);
// reactions through the discrete gradient of the constraints (Gonzalez, CMAME 190, 1999) with the
// constraints enforced at t_n+1, so they do no work. Then, with no applied loads,
//   E_n+1 - E_n = -alpha (|V_n+1 - V_n|^2_M0 + |e_n+1 - e_n|^2_C) - (damper work) <= 0,
// (V: material velocities of the mass points, e: strains; a steady rigid rotation dissipates nothing)
// E = kinetic + strain + springs/stops + weight (DynamicSolver::energy), at any step size:
//  * EnergyPreserving: alpha = 0, E conserved to the Newton tolerance; second order.
//  * EnergyDecaying: alpha = (1 - rho_inf)/(2 (1 + rho_inf)), so that the linear spectral radius
//    at infinite frequency is rho_inf (both the velocity and the strain shift map the high modes
//    by -(1 - 2 alpha)/(1 + 2 alpha); force elements get no such shift, so a stiff spring's
//    high mode is not annihilated); energy never increases, step by step. This is a
//    theta-midpoint variant (first order for alpha > 0: damping ratio ~ alpha omega h on the
//    resolved modes), not the third-order time-discontinuous Galerkin EDS of Bauchau & Theron
//    (1996) / Bottasso & Borri; the decay property, which is what makes the scheme unconditionally
//    stable, is the same. Linear and angular momenta are not conserved exactly (the Gonzalez
//    correction is not momentum-neutral); their error is O(h^2).
// Newton for these schemes uses the generalized-alpha machinery with the factors of the midpoint:
// the matrix K + M/(h kappa)^2 + G/(h kappa) (kappa = 1/2 + alpha), assembled at the midpoint
// configuration, approximates the Jacobian divided by kappa (the discrete-gradient corrections
// and the end-of-step constraint rows are not exact in it: convergence is linear, fast on smooth
// motion, slow on very stiff members turning fast), so the force rows of the right-hand side are
// divided by kappa and the multiplier increments multiplied by it. The energy balance holds to the
// work of the residual Newton leaves: tighten residualTolerance for balances below ~1e-8.
#include "solvers/structure/sparse_solver.hpp"
#include "solvers/structure/structural_model.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace swashplate::structure {

enum class DynamicScheme { GeneralizedAlpha, EnergyPreserving, EnergyDecaying };

// Newton's starting point for a generalized-alpha step (the energy schemes always use their own:
// v_n+1 = v_n + h vdot_n). Only the starting point changes: the step solves the same equations to
// the same tolerances, so results differ by no more than the Newton tolerance allows.
//  * ConstantAcceleration: vdot_n+1 = vdot_n (spatial components).
//  * Extrapolated: vdot_n+1 extrapolated from the accelerations at the starts of the last
//    steps of the same size (quadratic from three, linear from two, constant from one),
//    written in the frame of corotationNode (or the inertial frame when it is -1), so on a
//    spinning rotor the blades' centripetal and oscillating accelerations are carried along
//    with the hub instead of being frozen in space. A free corotationNode (a hub on a driven
//    shaft joint) has its frame at t_n+1 from its own constant-acceleration prediction. The history restarts when the step size
//    changes (step cuts).
enum class DynamicPredictor { ConstantAcceleration, Extrapolated };

struct DynamicSolverOptions {
  // GeneralizedAlpha and EnergyDecaying: the spectral radius at infinite frequency (EnergyDecaying
  // needs it below 1; EnergyPreserving ignores it).
  double rhoInf = 0.6;
  double timeStep = 1e-3;
  int maxIterations = 20;
  double residualTolerance = 1e-8;
  double incrementTolerance = 1e-8;
  double constraintTolerance = 1e-11;  // absolute, in the units of Phi (m or rad)
  int maxStepCuts = 6;
  double divergenceFactor = 1e6;
  bool modifiedNewton = false;
  double reuseContraction = 0.5;  // tuned on the reference blade (0.1: x2.9, 0.5: x3.2 real time)
  bool finiteDifferenceBeamTangent = false;  // A/B only: see AssemblyOptions
  // Modified Newton on a spinning structure: the node (e.g. a rotor hub with a prescribed
  // rotation) whose rotation Q since the last factorization rotates the reused matrix,
  // S_now ~ Q S_old Q^T per node block, i.e. delta = Q S_old^-1 Q^T r. All forces and motions are
  // spatial, so a rigidly turning system's iteration matrix turns the same way and the stale
  // matrix stays good over many steps. Multiplier components are not rotated (see
  // solveCorotated). -1: off.
  int corotationNode = -1;
  // Modified Newton, finer: each free node's blocks turned with that node's OWN rotation since the
  // last factorization, Q_n = R_n R_n,factored^T, i.e. delta = Qd S_old^-1 Qd^T r with Qd the
  // block-diagonal of the Q_n (the kept matrix's blocks become Q_i S_ij Q_j^T). Exact for every
  // element turning rigidly, so the matrix follows the blades' flapping, lagging and torsion as
  // well as the hub's spin. Overrides corotationNode for the node blocks (corotationNode still sets
  // the extrapolated predictor's frame). The built-in joints' position multipliers (inertial
  // components) turn with the joint's node B; the rotation equations' (node A's frame) and the
  // library joints' do not. Generalized-alpha
  // only (the energy schemes are not tested with it).
  bool corotateNodes = false;
  SparseSolverOptions linearSolver{};
  // The integrator (header comment); last so positional initializers written before it still fit.
  DynamicScheme scheme = DynamicScheme::GeneralizedAlpha;
  DynamicPredictor predictor = DynamicPredictor::ConstantAcceleration;
};

struct DynamicStepReport {
  double time = 0.0;        // time reached
  int iterations = 0;       // Newton iterations (all sub-steps)
  int jacobianEvaluations = 0;
  int stepCuts = 0;
  double scaledResidual = 0.0;
  double scaledIncrement = 0.0;
  double constraintViolation = 0.0;
  bool converged = false;
  std::string failure;      // empty when converged
  // Energy schemes: work of the applied loads over the step (the energy balance's input). The
  // generalized-alpha step has no exact counterpart and leaves it empty.
  std::optional<double> loadWork;
};

// Mechanical energy of the model at its current state.
struct EnergyReport {
  double kinetic = 0.0;
  double strain = 0.0;
  double springs = 0.0;  // force elements: springs and stops
  double gravity = 0.0;  // weight of beams and rigid bodies
  double total() const { return kinetic + strain + springs + gravity; }
};

struct DynamicStats {
  long steps = 0;
  long iterations = 0;
  long jacobianEvaluations = 0;
  long stepCuts = 0;
  double residualSeconds = 0.0;  // residual-only assemblies
  double jacobianSeconds = 0.0;  // residual + iteration matrix assemblies
  double factorSeconds = 0.0;
  double solveSeconds = 0.0;
};

class DynamicSolver {
 public:
  // Takes the model's current state, velocities and accelerations (vdot_0) as initial conditions;
  // the generalized-alpha pseudo-acceleration starts at a_0 = vdot_0.
  DynamicSolver(StructuralModel& model, DynamicSolverOptions options);

  // Advances one nominal time step (cutting it internally if Newton fails).
  DynamicStepReport step();
  double time() const { return model_.time(); }
  const DynamicStats& stats() const { return stats_; }
  const SparseLuSolver& linearSolver() const { return solver_; }
  double constraintScale() const { return model_.constraintScale(); }
  EnergyReport energy() const;
  DynamicScheme scheme() const { return options_.scheme; }

  // Checkpoint/restore (checkpoint_state.cpp): what the integrator carries from one step to the
  // next besides the model's CarriedState: the generalized-alpha pseudo-accelerations a_n and the
  // residual round-off floor of the last iteration matrix. The kept factorization is NOT saved
  // (KLU's numeric object): the rule is that checkpointing and restoring both call
  // discardFactorization(), so the saved and the restored run refactor from scratch at their next
  // iteration and continue bit for bit (a checkpoint costs the running solver one fresh factorization).
  struct CarriedState {
    std::vector<Vec6> pseudoAcceleration;
    double roundOffFloor = 0.0;
  };
  CarriedState carriedState() const;
  // Throws std::invalid_argument when the node count differs; discards the factorization.
  void restoreCarriedState(const CarriedState& carried);
  void discardFactorization();

 private:
  struct Attempt {
    bool converged = false;
    int iterations = 0;
    int jacobians = 0;
    double residual = 0.0;
    double increment = 0.0;
    double constraint = 0.0;
    double loadWork = 0.0;
    std::string failure;
  };
  bool energyScheme() const { return options_.scheme != DynamicScheme::GeneralizedAlpha; }
  // Residual of the current iterate (generalized-alpha or energy scheme); returns the load work.
  double assembleResidual(AssemblyNorms& norms);
  Attempt attempt(double h);
  void setCoefficients(double h);
  void save();
  void restore();
  bool refreshMatrix(double h, std::string& failure);
  // Adds sign * delta_ to dU, vdot, v, the configuration and the multipliers; returns the scaled
  // increment.
  double applyCorrection(double sign);

  StructuralModel& model_;
  DynamicSolverOptions options_;
  SparseLuSolver solver_;
  CscMatrix jacobian_;
  Eigen::VectorXd residual_;
  Eigen::VectorXd matrixResidual_;
  Eigen::VectorXd delta_;
  std::vector<int> freeNodes_;
  std::vector<int> diagonalSlots_;
  // generalized-alpha state and the saved step start
  std::vector<Vec6> a_;
  std::vector<Vec6> du_;
  std::vector<Mat3> rotationMaps_;  // T(dU) per node (identity for prescribed nodes)
  std::vector<NodeState> qSaved_;
  std::vector<Vec6> vSaved_;
  std::vector<Vec6> vdotSaved_;
  std::vector<Vec6> aSaved_;
  Eigen::VectorXd lambdaSaved_;
  double tSaved_ = 0.0;
  double alphaM_ = 0.0;
  double alphaF_ = 0.0;
  double gamma_ = 0.5;
  double beta_ = 0.25;
  double betaPrime_ = 0.0;
  double gammaPrime_ = 0.0;
  // Energy schemes (1, 1 and betaPrime_ for generalized-alpha): kappa = 1/2 + alpha, the
  // dissipation alpha, and d(vdot)/d(dU) with vdot the mean acceleration (v_n+1 - v_n)/h.
  double kappa_ = 1.0;
  double alpha_ = 0.0;
  double accelerationFactor_ = 0.0;
  double factoredStep_ = -1.0;  // step size of the factorized matrix (<0: none)
  Mat3 factoredRotation_ = Mat3::Identity();  // corotationNode's rotation when factorized
  std::vector<Mat3> factoredNodeRotations_;  // corotateNodes: every node's rotation when factorized
  std::vector<Mat3> corotations_;  // co-rotated modified Newton: each node's turn Q_n of this solve
  std::vector<std::pair<int, int>> positionMultipliers_;  // corotateNodes: (multiplier, node B) per joint
  void solveCorotated();
  // delta = Qd S^-1 Qd^T r with the turns in corotations_ (and the joints' position multipliers).
  void solveTurned(bool multipliers);
  void solveNodeCorotated();
  double roundOffFloor_ = 0.0;
  // DynamicPredictor::Extrapolated: step-start accelerations of the last steps in the frame of
  // corotationNode, newest first (history_[0] = vdot_n-1, history_[1] = vdot_n-2), valid for
  // historyCount_ of them at step size historyStep_.
  Mat3 predictorFrame(const std::vector<NodeState>& q) const;
  std::array<std::vector<Vec6>, 2> history_;
  int historyCount_ = 0;
  double historyStep_ = -1.0;
  DynamicStats stats_;
};

}  // namespace swashplate::structure
