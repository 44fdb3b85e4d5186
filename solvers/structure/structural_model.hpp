#pragma once
// An assembly of beam elements on shared nodes, with clamps and nodal loads, and the machinery to
// assemble its residual and sparse tangent over the free DOFs.
//
// Boundary conditions: a clamped node has its 6 DOFs ELIMINATED (they never enter the unknowns).
// That keeps the Jacobian free of multiplier zero-blocks and of any scaling issue for the simple
// ground clamp; general joints (revolute, spherical, ...) will be scaled Lagrange multipliers and
// will extend the DOF map, not replace this.
//
// Performance design: the sparsity pattern and the element -> CSC slot map are computed once
// (finalize()); assemble() only writes values, with fixed-size element blocks, no allocation.
#include "solvers/structure/beam_element.hpp"
#include "solvers/structure/sparse_solver.hpp"

#include <Eigen/Core>

#include <vector>

namespace swashplate::structure {

// Nodal point load scaled by the load factor. Dead: force and moment are fixed spatial vectors.
// Follower: force and moment are given in the node's material frame and rotate with it.
struct PointLoad {
  int node = 0;
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  bool follower = false;
};

class StructuralModel {
 public:
  int addNode(const Vec3& position, const Mat3& rotation = Mat3::Identity());
  int addBeam2(const std::array<int, 2>& nodes, const BeamSection& section);
  int addBeam3(const std::array<int, 3>& nodes, const BeamSection& section);
  void clampNode(int node);
  void addPointLoad(const PointLoad& load);
  void clearLoads() { loads_.clear(); }
  // Steady rotation of the frame the model is written in (centrifugal loads of the beams'
  // translational mass, scaled by the load factor like every other load). Zero by default.
  void setFrameAngularVelocity(const Vec3& omega) { omega_ = omega; }

  // Builds the DOF map and the sparsity pattern. Must be called after the topology is complete and
  // before any assemble*/state access; adding elements afterwards throws.
  void finalize();

  int nodeCount() const { return static_cast<int>(reference_.size()); }
  int freeDofCount() const { return freeDofs_; }
  // Global equation index of (node, local dof 0..5), -1 when clamped.
  int dof(int node, int local) const { return dofMap_[static_cast<std::size_t>(6 * node + local)]; }
  const std::vector<Beam2>& beams2() const { return beams2_; }
  const std::vector<Beam3>& beams3() const { return beams3_; }

  const std::vector<NodeState>& referenceState() const { return reference_; }
  const std::vector<NodeState>& state() const { return state_; }
  void setState(const std::vector<NodeState>& s);
  void resetToReference() { state_ = reference_; }

  // Applies a Newton increment over the free DOFs: x += dx, R <- exp(dtheta) R.
  void applyIncrement(const Eigen::VectorXd& delta);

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
  void addExternal(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian) const;

  std::vector<NodeState> reference_;
  std::vector<NodeState> state_;
  std::vector<Beam2> beams2_;
  std::vector<Beam3> beams3_;
  std::vector<bool> clamped_;
  std::vector<PointLoad> loads_;
  Vec3 omega_ = Vec3::Zero();

  bool finalized_ = false;
  int freeDofs_ = 0;
  std::vector<int> dofMap_;
  CscMatrix pattern_;
  // Per element, (6N)^2 slots into pattern_.values in column-major local order, -1 if clamped.
  std::vector<int> slots2_;
  std::vector<int> slots3_;
  std::vector<int> nodeSlots_;  // per node, 36 slots of its diagonal block (follower loads)
  double characteristicLength_ = 1.0;
};

}  // namespace swashplate::structure
