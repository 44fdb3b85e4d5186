#pragma once
// An assembly of beam elements on shared nodes, with clamps and nodal loads, and the machinery to
// assemble its residual and sparse tangent over the free DOFs.
//
// Boundary conditions: a clamped node has its 6 DOFs ELIMINATED (they never enter the unknowns);
// its rotation may follow a prescribed time function (prescribeNodeRotation). General joints
// (joint.hpp) are scaled Lagrange multipliers appended after the node DOFs: the unknown vector is
// [node DOFs (freeDofCount) | multipliers (multiplierCount)].
// Rigid bodies sit on nodes; dynamic state (spatial nodal velocities and accelerations, time,
// multipliers) lives here so elements and the integrator share one source of truth.
//
// Performance design: the sparsity pattern and the element -> CSC slot map are computed once
// (finalize()); assemble() only writes values, with fixed-size element blocks, no allocation.
#include "solvers/structure/beam_element.hpp"
#include "solvers/structure/distributed_load.hpp"
#include "solvers/structure/inertia.hpp"
#include "solvers/structure/joint.hpp"
#include "solvers/structure/joint_library.hpp"
#include "solvers/structure/sparse_solver.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace swashplate::structure {

// The values (states, velocities, ...) of an element's nodes, in the element's node order.
template <int N, class T>
std::array<T, N> gatherNodes(const std::vector<T>& values, const std::array<int, N>& nodes) {
  std::array<T, N> out;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) out[i] = values[static_cast<std::size_t>(nodes[i])];
  return out;
}

// Nodal point load scaled by the load factor. Dead: force and moment are fixed spatial vectors.
// Follower: force and moment are given in the node's material frame and rotate with it.
struct PointLoad {
  int node = 0;
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  bool follower = false;
};

// What assembleSystem() puts in the residual and iteration matrix.
//   static:  r = f_int - lambda f_ext (+ centrifugal of the rotating frame) + constraints
//   dynamic: r = f_int + f_inertial(v, vdot) - f_ext + constraints, and the iteration matrix
//            K + dampingFactor G + massFactor M (generalized-alpha: gamma', beta').
struct AssemblyOptions {
  double loadFactor = 1.0;
  bool inertia = false;
  double massFactor = 0.0;
  double dampingFactor = 0.0;
  // Per node, the map from the Newton unknown to the spatial rotation increment (the tangent
  // operator T(dU) of a Lie-group integrator); multiplies the rotational columns of the
  // configuration-dependent (stiffness and constraint) terms. Null: identity (statics).
  const std::vector<Mat3>* rotationMaps = nullptr;
  // Beam tangents by central differences instead of the analytic consistent tangent (same
  // matrix to ~1e-10, several times the cost): kept for the benchmark's A/B.
  bool finiteDifferenceBeamTangent = false;
};

// One step t_n -> t_n+1 of the energy-consistent schemes (dynamic_solver.hpp,
// discrete_gradient.hpp). The model holds the end of the step (state, velocities, time t_n+1);
// these are the start and the scheme's parameters.
struct DiscreteStep {
  const std::vector<NodeState>* start = nullptr;    // q_n, every node
  const std::vector<Vec6>* startVelocity = nullptr;  // v_n, every node
  double timeStep = 0.0;
  double alpha = 0.0;  // numerical dissipation (0: energy preserving)
};

// Magnitudes used by the convergence tests: the largest force entry of any contribution
// (internal, inertial, external, reactions) and the largest constraint violation.
struct AssemblyNorms {
  double force = 0.0;
  double constraint = 0.0;
};

class StructuralModel {
 public:
  int addNode(const Vec3& position, const Mat3& rotation = Mat3::Identity());
  int addBeam2(const std::array<int, 2>& nodes, const BeamSection& section);
  int addBeam3(const std::array<int, 3>& nodes, const BeamSection& section);
  void clampNode(int node);
  // A clamped node whose rotation follows exp(phi(t) axis) R_0 about a spatial axis through it
  // (e.g. a rotor hub turning at a prescribed speed): still eliminated from the unknowns.
  void prescribeNodeRotation(int node, const Vec3& axis, const TimeFunction& phi);
  int addRigidBody(const RigidBody& body);
  // Returns the joint id; its multipliers are appended after the node DOFs.
  int addJoint(const JointSpec& joint);
  // Uniform gravity acceleration (dynamic analyses; applied to beams and rigid bodies).
  void setGravity(const Vec3& g) { gravity_ = g; }
  void addPointLoad(const PointLoad& load);
  void clearLoads() { loads_.clear(); }
  // Distributed loads on beams (distributed_load.hpp), scaled by the load factor like point loads;
  // allowed before or after finalize(); not removed by clearLoads(). Throws naming the beam or the
  // non-finite field. Returns the load's id.
  int addDistributedLoad(const DistributedLoad& load);
  void clearDistributedLoads() { distributedLoads_.clear(); }
  const std::vector<DistributedLoad>& distributedLoads() const { return distributedLoads_; }
  // Steady rotation of the frame the model is written in (centrifugal loads of the beams'
  // translational mass, scaled by the load factor like every other load). Zero by default.
  void setFrameAngularVelocity(const Vec3& omega) { omega_ = omega; }

  // Builds the DOF map and the sparsity pattern. Must be called after the topology is complete and
  // before any assemble*/state access; adding elements afterwards throws.
  void finalize();

  int nodeCount() const { return static_cast<int>(reference_.size()); }
  int freeDofCount() const { return freeDofs_; }
  // Node DOFs followed by the joint multipliers: the size of residual and Jacobian.
  int unknownCount() const { return freeDofs_ + multiplierCount_; }
  int multiplierCount() const { return multiplierCount_; }
  int jointCount() const { return static_cast<int>(joints_.size()); }
  // The built-in joints' position equations x_B - x_A - R_A d = 0 (inertial components): for each,
  // the index of its first multiplier and its node B. A modified-Newton matrix co-rotated with the
  // nodes turns these multipliers with node B (dynamic_solver.cpp, corotateNodes). The library
  // joints' equations are scalars of vectors and points carried by A and B, unchanged by a rigid
  // rotation: their multipliers need no turn.
  std::vector<std::pair<int, int>> positionMultipliers() const;
  // Global equation index of (node, local dof 0..5), -1 when clamped.
  int dof(int node, int local) const { return dofMap_[static_cast<std::size_t>(6 * node + local)]; }
  const std::vector<Beam2>& beams2() const { return beams2_; }
  const std::vector<Beam3>& beams3() const { return beams3_; }

  const std::vector<NodeState>& referenceState() const { return reference_; }
  const std::vector<NodeState>& state() const { return state_; }
  void setState(const std::vector<NodeState>& s);
  void resetToReference() { state_ = reference_; }

  // Applies a Newton increment over the unknowns: x += dx, R <- exp(dtheta) R, lambda += dl.
  void applyIncrement(const Eigen::VectorXd& delta);

  // --- dynamic state (spatial nodal velocities [v; w] and accelerations), time, multipliers ---
  // setTime moves prescribed nodes and joint drivers to time t.
  void setTime(double t);
  double time() const { return time_; }
  std::vector<Vec6>& velocities() { return velocity_; }
  const std::vector<Vec6>& velocities() const { return velocity_; }
  std::vector<Vec6>& accelerations() { return acceleration_; }
  const std::vector<Vec6>& accelerations() const { return acceleration_; }
  std::vector<NodeState>& mutableState() { return state_; }
  Eigen::VectorXd& multipliers() { return lambda_; }
  const Eigen::VectorXd& multipliers() const { return lambda_; }
  void setConstraintScale(double s) { constraintScale_ = s; }
  double constraintScale() const { return constraintScale_; }
  // Clamped (eliminated) node, fixed or with a prescribed rotation.
  bool isPrescribed(int node) const { return dof(node, 0) < 0; }

  // Everything a time step carries besides the topology and the applied loads, for checkpoints
  // (checkpoint_state.cpp): nodal states, velocities, accelerations, multipliers, time, constraint
  // scale, the unwrapped joint angles and coordinates, the joint-spring forces. Restoring checks
  // the sizes (std::invalid_argument naming the field) and sets the time first, then the states.
  struct CarriedState {
    std::vector<NodeState> state;
    std::vector<Vec6> velocity;
    std::vector<Vec6> acceleration;
    Eigen::VectorXd multipliers;
    double time = 0.0;
    double constraintScale = 1.0;
    std::vector<double> jointUnwrapped;      // per joint: angle, then its 3 library coordinates
    std::vector<double> jointSpringForces;   // per joint spring (JointSpringDamper::force)
  };
  CarriedState carriedState() const;
  void restoreCarriedState(const CarriedState& carried);

  // General assembly (see AssemblyOptions); jacobian may be null for a residual-only pass.
  void assembleSystem(const AssemblyOptions& options, Eigen::VectorXd& residual, CscMatrix* jacobian,
                      AssemblyNorms* norms = nullptr) const;
  // Residual of the energy-consistent discrete equations of a step (structural_model_energy.cpp):
  // forces of beams, masses, force elements and loads at the midpoint with the discrete-gradient
  // correction, reactions through the discrete gradient of the constraints, constraint rows
  // s Phi(q_n+1, t_n+1). Returns the work of the applied loads over the step. Evaluates elements
  // at the start and the midpoint by swapping them into the state, hence not const.
  double assembleDiscreteStep(const DiscreteStep& step, Eigen::VectorXd& residual, AssemblyNorms* norms = nullptr);
  double kineticEnergy() const;
  // Potential of the weight of beams and rigid bodies (the energy schemes conserve it too).
  double gravityPotentialEnergy() const;
  // Gravity potential of the rigid bodies (beams: not included).
  double rigidBodyPotentialEnergy() const;
  // Largest constraint violation |Phi|_inf over all joints at the current state.
  double constraintViolation() const;
  // Unwrapped relative rotation of a revolute joint about its axis (rad); updateJointAngles()
  // must be called after each accepted step so the unwrapping follows many revolutions.
  double jointAngle(int joint) const;
  void updateJointAngles();
  // Joint coordinates (joint.hpp) of the revolute and the library joints: how many, the value
  // (angles unwrapped to the branch nearest the last accepted state) and the rate.
  int jointCoordinateCount(int joint) const;
  double jointCoordinate(int joint, int k) const;
  double jointCoordinateRate(int joint, int k) const;
  // Scaled multipliers s * lambda of a joint, in the order of its equations (joint.hpp).
  Eigen::VectorXd jointReactions(int joint) const;
  // Spatial force and moment (about node B) that the joint's constraints apply to node B.
  Vec6 jointForceOnB(int joint) const;
  // Generalized force (N or N m) that the driver of coordinate k applies to B relative to A
  // (the actuator load: e.g. the torque that holds a rotor at its prescribed speed).
  double jointDriveForce(int joint, int k) const;
  // Force elements (joint_library.hpp), before finalize(); each returns its id in its list.
  int addJointSpringDamper(const JointSpringDamper& element);
  // The applied generalized force of joint spring `element` (JointSpringDamper::force); allowed after
  // finalize() (an actuator load held over the next step).
  void setJointSpringForce(int element, double force);
  // Its stiffness (N m/rad or N/m, >= 0), also after finalize(): e.g. a spring that holds a free
  // shaft during a steady-rotation equilibrium and is released (0) for the dynamics.
  void setJointSpringStiffness(int element, double stiffness);
  int addJointStop(const JointStop& element);
  int addSpringDamper(const SpringDamper& element);
  int addRotationalSpringDamper(const RotationalSpringDamper& element);
  // Potential energy of the springs and stops at the current state.
  double springPotentialEnergy() const;
  const std::vector<RigidBody>& rigidBodies() const { return bodies_; }

  // r = f_int(q) - lambda f_ext(q) over the free DOFs, and its Jacobian in `jacobian` (pattern from
  // finalize(): take it with jacobianPattern()).
  void assemble(double loadFactor, Eigen::VectorXd& residual, CscMatrix& jacobian) const;
  void assembleResidual(double loadFactor, Eigen::VectorXd& residual) const;
  const CscMatrix& jacobianPattern() const { return pattern_; }
  // Dense consistent mass over the free DOFs at the current state (for modal analysis).
  Eigen::MatrixXd assembleDenseMass() const;
  // lambda-scaled external loads alone (for residual scaling), current state.
  Eigen::VectorXd externalForces(double loadFactor) const;
  double strainEnergy() const;
  // Characteristic length (bounding box diagonal of the reference) used to scale increments.
  double characteristicLength() const { return characteristicLength_; }

 private:
  template <int N>
  std::array<NodeState, N> gather(const std::array<int, N>& nodes) const;
  template <int N>
  void addElementPattern(const std::array<int, N>& nodes, SparsePatternBuilder& builder,
                         std::vector<int>& entryIds);
  template <int N>
  void scatter(const std::array<int, N>& nodes, const Eigen::Matrix<double, 6 * N, 1>& f,
               Eigen::VectorXd& residual) const;
  // rotationMaps (AssemblyOptions::rotationMaps, null: identity): the follower load stiffness's
  // rotational columns times T(dU), as for the other configuration terms of a dynamic step.
  void addExternal(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian,
                   double* forceNorm = nullptr, const std::vector<Mat3>* rotationMaps = nullptr) const;
  // Distributed loads (distributed_load.cpp): residual -= f_ext, jacobian += follower load stiffness.
  void addDistributedLoads(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian, double* forceNorm,
                           const std::vector<Mat3>* rotationMaps) const;
  template <int N>
  void distributedLoadTerms(const BeamElement<N>& beam, const DistributedLoad& load, double factor,
                            Eigen::VectorXd& residual, CscMatrix* jacobian, const int* slots, double* forceNorm,
                            const std::vector<Mat3>* rotationMaps) const;
  // Work of the distributed loads (load factor 1) at configuration `at` over the nodal increments.
  double distributedLoadWork(const std::vector<NodeState>& at, const std::vector<Vec6>& increment) const;
  struct JointData {
    JointSpec spec;
    int equations = 0;
    int firstMultiplier = 0;  // index into lambda_
    Vec3 offset = Vec3::Zero();  // d
    Mat3 c0 = Mat3::Identity();
    Vec3 n = Vec3::UnitZ();
    Vec3 t1 = Vec3::UnitX();
    Vec3 t2 = Vec3::UnitY();
    double angle = 0.0;  // unwrapped
    std::array<double, 3> coordinates{};  // library joints: unwrapped, last accepted state
    JointGeometry geometry() const { return {offset, c0, n, t1, t2}; }
  };
  using Vec18 = Eigen::Matrix<double, 18, 1>;
  using Mat18 = Eigen::Matrix<double, 18, 18>;
  // Residual (s B^T lambda; s Phi) and Jacobian of one joint over [A 6, B 6, multipliers 6].
  void jointTerms(const JointData& j, bool tangent, Vec18& r, Mat18& k) const;
  double rawJointAngle(const JointData& j) const;
  NodeState nodeOrGround(int node) const;
  // Force elements: per element, nodes A and B and the 12-entry residual / 12 x 12 iteration
  // matrix blocks (configuration part times T(dU), velocity part times gamma').
  // (Defined in structural_model_joints.cpp, with the joint read-outs.)
  void forceElementNodes(std::size_t element, int& nodeA, int& nodeB) const;
  double forceElementTerms(std::size_t element, bool inertia, bool tangent, Vec12& r, Mat12& kq,
                           Mat12& kv) const;
  void addForceElements(const AssemblyOptions& options, Eigen::VectorXd& residual, CscMatrix* jacobian,
                        double& forceNorm) const;
  Vec12 pairVelocity(int nodeA, int nodeB) const;
  // Throws naming `what` unless the topology is open and (joint, coordinate) exists.
  void requireJointCoordinate(const char* what, int joint, int coordinate) const;
  // Joint coordinate k (revolute or library joint) at the current state, with its tangents.
  JointScalar coordinateOf(const JointData& j, int k, bool tangent) const;
  std::size_t forceElementCount() const {
    return jointSprings_.size() + jointStops_.size() + springs_.size() + rotationalSprings_.size();
  }

  std::vector<NodeState> reference_;
  std::vector<NodeState> state_;
  std::vector<Beam2> beams2_;
  std::vector<Beam3> beams3_;
  std::vector<bool> clamped_;
  std::vector<PointLoad> loads_;
  std::vector<DistributedLoad> distributedLoads_;
  Vec3 omega_ = Vec3::Zero();
  std::vector<RigidBody> bodies_;
  std::vector<JointData> joints_;
  struct PrescribedRotation {
    int node = 0;
    Vec3 axis = Vec3::UnitZ();
    TimeFunction phi;
  };
  std::vector<PrescribedRotation> prescribed_;
  Vec3 gravity_ = Vec3::Zero();
  double time_ = 0.0;
  std::vector<Vec6> velocity_;
  std::vector<Vec6> acceleration_;
  Eigen::VectorXd lambda_;
  double constraintScale_ = 1.0;
  int multiplierCount_ = 0;
  std::vector<int> jointSlots_;  // per joint, 18 x 18 slots (column-major), -1 outside
  std::vector<JointSpringDamper> jointSprings_;
  std::vector<JointStop> jointStops_;
  std::vector<SpringDamper> springs_;      // restLength resolved at addSpringDamper
  struct RotationalElement {
    RotationalSpringDamper spec;
    Mat3 c0 = Mat3::Identity();
  };
  std::vector<RotationalElement> rotationalSprings_;
  std::vector<int> forceSlots_;  // per force element (joint springs, stops, springs, rotational), 12 x 12

  bool finalized_ = false;
  int freeDofs_ = 0;
  std::vector<int> dofMap_;
  CscMatrix pattern_;
  // Per element, (6N)^2 slots into pattern_.values in column-major local order, -1 if clamped.
  std::vector<int> slots2_;
  std::vector<int> slots3_;
  std::vector<int> nodeSlots_;  // per node, 36 slots of its diagonal block (follower loads)
  double characteristicLength_ = 1.0;
  // Scratch of assembleDiscreteStep (no allocation per residual).
  std::vector<NodeState> stepStart_;
  std::vector<NodeState> stepMid_;
  std::vector<Vec6> stepIncrement_;
  std::vector<Vec6> stepVelocity_;
};

}  // namespace swashplate::structure
