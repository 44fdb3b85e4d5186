// Unsteady vortex-lattice solver: vortex-ring lifting surfaces, a shed free (or prescribed) wake,
// Kutta-Joukowski loads per station. Several surfaces (blades) and all their wakes interact.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "solvers/aero/vlm/biot_savart.hpp"
#include "solvers/aero/vlm/surface.hpp"

namespace swashplate::vlm {

enum class WakeConvection {
  kAdamsBashforth2,  // free wake, one velocity evaluation per step (Euler on a node's first step)
  kRungeKutta2,      // free wake, Heun: two evaluations per step
  kEuler,            // free wake, forward Euler (what OLAF does)
  kPrescribed,       // wake moves at free stream + prescribed_inflow; no wake-node evaluation
};

// Far wake for hover and axial flight. Once a surface's free wake has lost rows to truncation
// (max_wake_rows / max_wake_age: the free wake has its full length), its oldest node row is
// continued by prescribed helices about the rotor axis, one per trailing filament, for
// `revolutions` more turns: each filament keeps the radius of its oldest free node and turns
// back at the blade rate (an older node was shed at an earlier blade azimuth), and the whole far
// wake drifts along the axis at the speed the tip filaments moved over the oldest free
// revolution (measured from the free wake, not assumed; farWakeDrift()). The helices are one more
// ring row per surface, closed at their far end, so truncation no longer leaves a starting vortex
// below the rotor; they are sources only (never convected themselves) and not written to VTK.
// Their circulation is that of the newest wake ring row (quasi_steady) or of the oldest free one.
// Quasi-steady is what makes a hover converge in a few revolutions: the oldest ring carries what
// was shed a free-wake length ago, so 20 revolutions of far wake attached with it carry the
// start-up loading for as long again; in a periodic steady state the two are the same, in a
// transient the quasi-steady far wake follows the loading at once (like a quasi-steady inflow). Partial: no contraction or acceleration beyond the free
// wake, one drift for all surfaces (one rotor), and no in-plane skew (forward flight: leave it off).
struct HelicalFarWake {
  bool enabled = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // -, positive thrust direction (normalized)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m, a point on the axis (hub centre)
  double rotation_rate = 0.0;                        // rad/s, blade rotation about +axis, != 0
  double revolutions = 20.0;                         // -, far-wake length in rotor revolutions
  // m, the far wake's end lies at least this far from `centre` along the axis: it gets more turns
  // than `revolutions` when the measured drift needs them (a wake of a set length whatever the
  // thrust), but never more than max_revolutions (a rotor at almost no thrust hardly drifts).
  // 0: exactly `revolutions`. See farWakeExtent().
  double min_depth = 0.0;
  double max_revolutions = 200.0;                    // -, cap of the turns min_depth may add
  // Attach only while the wake drifts along -axis (downstream of a rotor lifting along +axis). A
  // free wake started impulsively can carry its oldest rows upward for a while (they roll up with
  // the starting vortex); false: attached whichever way the wake drifts away from the disk (e.g. a
  // windmilling rotor's wake above it).
  bool downstream_only = false;
  int segments_per_revolution = 12;                  // -, per filament
  bool quasi_steady = true;  // circulation of the newest ring row; false: the oldest free ring row
};

struct SolverOptions {
  double density = 1.225;                // kg/m^3
  double speed_of_sound = 340.3;         // m/s
  double kinematic_viscosity = 1.46e-5;  // m^2/s, for the core growth
  CoreModel core_model = CoreModel::kVatistas;
  // Regularization scales with the element: core radius = fraction * min(panel span, panel chord).
  double bound_core_fraction = 0.05;  // -, bound segments
  double wake_core_fraction = 0.25;   // -, wake segments at shedding
  // Squire core growth rc^2 = rc0^2 + 4 alpha delta nu age (alpha = 1.25643), delta = eddy factor.
  double core_growth_delta = 100.0;  // -
  WakeConvection convection = WakeConvection::kAdamsBashforth2;
  Eigen::Vector3d prescribed_inflow = Eigen::Vector3d::Zero();  // m/s, inertial, kPrescribed and the start below
  // Start-up for a free wake: the wake convects as prescribed (free stream + prescribed_inflow,
  // e.g. the momentum inflow) until every surface's wake has its full length (its first
  // truncation), then free. The impulsive start's vortex then leaves without rolling up the young
  // wake, and the start costs no wake-node evaluations. Needs max_wake_rows or max_wake_age.
  bool prescribed_start = false;
  // Far-wake truncation: rows older than max_wake_age (s) or beyond max_wake_rows are dropped.
  double max_wake_age = std::numeric_limits<double>::infinity();  // s
  int max_wake_rows = std::numeric_limits<int>::max();           // -
  // Relative tolerance (of the lattice size) for "the lattice only moved rigidly": then the LU
  // factorization of the influence matrix is reused.
  double rigid_tolerance = 1e-9;  // -
  int threads = 0;                // OpenMP threads for the kernels; <= 0: OpenMP default
  HelicalFarWake far_wake;        // off by default
};

// Load on one station, inertial, at its reference point (docs/FRAMES.md), acting on the structure.
struct StationLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m, about the reference point
  Eigen::Vector3d force_unsteady = Eigen::Vector3d::Zero();  // N, the dGamma/dt part of force
  double alpha = 0.0;  // rad, angle of attack of the relative flow at the bound vortices
  double mach = 0.0;   // -
  double circulation = 0.0;  // m^2/s, bound circulation of the column (the TE ring)
};

// The wake of one surface as plain data. Node rows r = 0..rows-1 (row 0 at the trailing edge,
// newest), ns+1 nodes per row; ring rows r = 0..rows-2 between node rows r and r+1.
struct WakeState {
  int rows = 0;
  std::vector<double> nodes;          // m, rows*(ns+1)*3, inertial
  std::vector<double> gamma;          // m^2/s, (rows-1)*ns
  std::vector<double> age;            // s, per node row
  std::vector<double> core0;          // m, initial core radius per ring column (ns)
  std::vector<double> velocity;       // m/s, rows*(ns+1)*3, at the last committed step
  std::vector<double> velocity_prev;  // m/s, same layout, the step before (NaN where none)
  bool truncated = false;             // rows have been dropped: the free wake has its full length
};

// Everything the solver carries between steps. Copy to save, pass back to restore.
struct SolverState {
  std::vector<WakeState> wakes;                 // one per surface
  std::vector<std::vector<double>> bound_gamma;  // m^2/s, per surface, nc*ns, index i*ns+j
  int steps = 0;                                // committed steps
  double time = 0.0;                            // s
  double last_dt = 0.0;                         // s
  // Kinematics of the lattice the influence matrix was last factored at (empty: none yet). The
  // factorization is reused while the lattice moves rigidly, so the solve's last bits depend on
  // where it was factored: restoreState refactors at these kinematics, which makes a restored
  // solver (also a fresh one) continue bit for bit.
  std::vector<std::vector<StationKinematics>> factored_kinematics;
};

class UvlmSolver {
 public:
  UvlmSolver(std::vector<SurfaceDefinition> surfaces, SolverOptions options);

  // Advances to the new kinematics (one span per surface, one entry per station). dt (s) is the
  // time since the last committed step, ignored on the first. free_stream: inertial air velocity
  // (m/s). Convects and sheds the wake, solves for the bound circulation, computes the loads.
  void step(std::span<const std::vector<StationKinematics>> kinematics, const Eigen::Vector3d& free_stream,
            double dt);

  // Solves the bound circulation and the loads for the current wake, which stays as it is (no
  // convection, no shedding, no time step; the dGamma/dt term is left out): one iteration of a
  // relaxation (periodic) free wake, see hover_relaxation.hpp. Needs a wake (after a step or
  // restoreState).
  void solveFrozenWake(std::span<const std::vector<StationKinematics>> kinematics, const Eigen::Vector3d& free_stream);

  // Classic steady VLM: a flat wake of length wake_length (m) along the free stream, with the
  // Kutta condition implicit. Sets bound circulation and loads; the unsteady wake is untouched.
  void solveSteady(std::span<const std::vector<StationKinematics>> kinematics, const Eigen::Vector3d& free_stream,
                   double wake_length);

  const std::vector<StationLoad>& loads(std::size_t surface) const { return loads_[surface]; }
  const std::vector<double>& boundCirculation(std::size_t surface) const { return state_.bound_gamma[surface]; }
  // Pressure jump across each panel, lower minus upper side (N/m^2, index i*ns+j, positive when it
  // lifts along the panel normal): the normal component of the Kutta-Joukowski force on the panel's
  // leading bound segment (the trailing-edge segment goes to the last panel) over the panel area,
  // plus rho dGamma/dt. Chordwise segments carry almost no normal force and are left out.
  const std::vector<double>& pressureJump(std::size_t surface) const { return pressure_jump_[surface]; }
  const Lattice& lattice(std::size_t surface) const { return lattices_[surface]; }
  const WakeState& wake(std::size_t surface) const { return state_.wakes[surface]; }
  std::size_t surfaceCount() const { return surfaces_.size(); }
  // Induced velocity (m/s, without free stream) of the whole vortex system at the given points.
  std::vector<Eigen::Vector3d> inducedVelocity(std::span<const Eigen::Vector3d> points) const;
  // Axial drift (m/s along far_wake.axis, negative downstream of a lifting rotor) of the helical
  // far wake for the current wake; NaN while no far wake is attached (not enabled, the free wake
  // not yet at full length, or the tip filaments not moving downstream).
  double farWakeDrift() const { return farWakeDrift(state_.wakes); }
  // The helical far wake attached to a surface's wake now: its turns and the axial distance of its
  // far end from far_wake.centre (m, positive downstream); zeros while none is attached.
  struct FarWakeExtent {
    double revolutions = 0.0;  // -
    double depth = 0.0;        // m
  };
  FarWakeExtent farWakeExtent(std::size_t surface) const;
  // Number of LU factorizations so far (the rest were reused).
  int factorizations() const { return factorizations_; }

  // Replace the direct kernel (e.g. by a tree code). The evaluator must outlive the solver.
  void setEvaluator(const VelocityEvaluator* evaluator) { evaluator_ = evaluator ? evaluator : &direct_; }

  SolverState saveState() const { return state_; }
  // Throws std::invalid_argument on a size mismatch; refactors the influence matrix at
  // state.factored_kinematics (the solver is then as it was when the state was saved).
  void restoreState(const SolverState& state);

 private:
  struct BoundOwner {
    int surface;
    int column_a;  // station owning the segment, or -1
    int column_b;  // second station for a chordwise segment on an interior edge, or -1
    int row;       // lattice row of a spanwise segment, -1 for a chordwise one
  };
  void buildLattices(std::span<const std::vector<StationKinematics>> kinematics);
  // The surface solve for the current lattice and wake: sets state_.bound_gamma.
  void solveCirculation(std::span<const std::vector<StationKinematics>> kinematics, const Eigen::Vector3d& free_stream);
  // One evaluation of the whole system at the bound segments (loads) and, when wake_velocity, at
  // the wake nodes (their velocity for the next convection).
  void evaluateSystem(const Eigen::Vector3d& free_stream, const std::vector<std::vector<double>>* previous_gamma,
                      double dt, bool wake_velocity);
  void advanceWake(const Eigen::Vector3d& free_stream, double dt);
  void shed(double dt);
  // Bound segments of every surface; the trailing-edge line merges the first wake ring row of
  // `wakes` when given (the two coincide). Records who owns each segment when owners is given.
  void appendBoundSegments(SegmentSoA& s, const std::vector<WakeState>* wakes, std::vector<BoundOwner>* owners) const;
  void appendWakeSegments(SegmentSoA& s, const std::vector<WakeState>& wakes, bool skip_first_row) const;
  void appendWakeNodes(PointSoA& targets) const;
  double farWakeDrift(const std::vector<WakeState>& wakes) const;
  bool farWakeAttached(const WakeState& w, double drift) const;
  double farGamma(const WakeState& w, int ns, int j) const;  // ring circulation of the far wake
  void appendFarWake(SegmentSoA& s, const WakeState& w, std::size_t surface, double drift) const;
  // Segments per filament of the far wake continuing w (revolutions, or more for min_depth).
  int farWakeSegments(const WakeState& w, std::size_t surface, double drift) const;
  double farStepAge() const;  // s of wake age per far-wake segment
  // Axial position (m, along far_wake.axis from its centre) of the surface's oldest tip node.
  double oldestTipHeight(const WakeState& w, std::size_t surface) const;
  Eigen::MatrixXd influenceMatrix(const Eigen::Vector3d* steady_direction, double steady_length) const;
  bool latticeMovedRigidly() const;
  // The wake convection of the next step: the option, or prescribed during the start-up.
  WakeConvection convection() const;
  std::vector<Eigen::Vector3d> allNodes() const;
  void computeLoads(const SegmentSoA& all, const PointSoA& velocity, const Eigen::Vector3d& free_stream,
                    const std::vector<std::vector<double>>* previous_gamma, double dt);
  double boundCore2(const Lattice& lat, int edge_or_column, bool chordwise) const;
  double wakeCore2(const WakeState& w, int row_a, int row_b, double core0) const;

  std::vector<SurfaceDefinition> surfaces_;
  SolverOptions options_;
  DirectEvaluator direct_;
  const VelocityEvaluator* evaluator_;
  std::vector<Lattice> lattices_;
  std::vector<std::vector<StationLoad>> loads_;
  std::vector<std::vector<double>> pressure_jump_;  // per surface, per panel (pressureJump)
  SolverState state_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  std::vector<Eigen::Vector3d> lu_nodes_;  // lattice nodes when lu_ was factored
  bool lu_valid_ = false;
  int factorizations_ = 0;
  std::size_t panels_ = 0;
  std::vector<BoundOwner> bound_owner_;  // per bound segment in the last appendBoundSegments
};

}  // namespace swashplate::vlm
