// StructuralModel: joint read-outs (coordinates, rates, reactions, drive loads) and the force
// elements of joint_library.hpp (joint springs and dampers, backlash stops, point-to-point and
// rotational springs and dampers). Kept apart from structural_model.cpp so the joint library
// grows without touching the beam and assembly code.
#include "solvers/structure/structural_model.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace swashplate::structure {

namespace {
void requireOpen(bool finalized) {
  if (finalized) throw std::logic_error("StructuralModel: topology is frozen after finalize()");
}

void requireNonNegative(const char* what, const char* field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + ": " + field + " = " + std::to_string(v) +
                                ", expected a finite value >= 0");
  }
}

void requireSymmetricPsd(const char* what, const char* field, const Mat3& m) {
  if (!m.allFinite() || (m - m.transpose()).norm() > 1e-12 * (1.0 + m.norm())) {
    throw std::invalid_argument(std::string(what) + ": " + field + " must be a finite symmetric 3x3 matrix");
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(m);
  if (eig.eigenvalues().minCoeff() < -1e-12 * (1.0 + m.norm())) {
    throw std::invalid_argument(std::string(what) + ": " + field + " must be positive semi-definite (eigenvalue " +
                                std::to_string(eig.eigenvalues().minCoeff()) + ")");
  }
}
}  // namespace

JointScalar StructuralModel::coordinateOf(const JointData& j, int k, bool tangent) const {
  const double reference = j.spec.type == JointType::Revolute ? j.angle : j.coordinates[static_cast<std::size_t>(k)];
  JointScalar q;
  joints::coordinate(j.spec, j.geometry(), nodeOrGround(j.spec.nodeA), state_[static_cast<std::size_t>(j.spec.nodeB)],
                     k, reference, tangent, q);
  return q;
}

int StructuralModel::jointCoordinateCount(int joint) const {
  return joints::coordinateCount(joints_.at(static_cast<std::size_t>(joint)).spec.type);
}

double StructuralModel::jointCoordinate(int joint, int k) const {
  return coordinateOf(joints_.at(static_cast<std::size_t>(joint)), k, false).value;
}

Vec12 StructuralModel::pairVelocity(int nodeA, int nodeB) const {
  Vec12 v = Vec12::Zero();
  if (nodeA >= 0) v.head<6>() = velocity_[static_cast<std::size_t>(nodeA)];
  if (nodeB >= 0) v.tail<6>() = velocity_[static_cast<std::size_t>(nodeB)];
  return v;
}

double StructuralModel::jointCoordinateRate(int joint, int k) const {
  const JointData& j = joints_.at(static_cast<std::size_t>(joint));
  return coordinateOf(j, k, false).gradient.dot(pairVelocity(j.spec.nodeA, j.spec.nodeB));
}

Eigen::VectorXd StructuralModel::jointReactions(int joint) const {
  const JointData& j = joints_.at(static_cast<std::size_t>(joint));
  return constraintScale_ * lambda_.segment(j.firstMultiplier, j.equations);
}

Vec6 StructuralModel::jointForceOnB(int joint) const {
  Vec18 r;
  Mat18 k;
  jointTerms(joints_.at(static_cast<std::size_t>(joint)), false, r, k);
  return -r.segment<6>(6);  // the constraint terms enter the residual as internal forces
}

double StructuralModel::jointDriveForce(int joint, int k) const {
  const JointData& j = joints_.at(static_cast<std::size_t>(joint));
  const double s = constraintScale_;
  if (j.spec.type == JointType::Revolute && j.spec.driver && k == 0) {
    // Moment on B: -s G lambda_r with G = R_A exp(phi n); about the spatial axis G n: -s n . lambda_r.
    return -s * j.n.dot(lambda_.segment<3>(j.firstMultiplier + 3));
  }
  if (joints::isLibraryType(j.spec.type)) {
    const int kinematic = j.equations - (j.spec.driver ? 1 : 0) - static_cast<int>(j.spec.drivers.size());
    int eq = -1;
    if (j.spec.driver && k == 0) eq = kinematic;
    for (std::size_t d = 0; d < j.spec.drivers.size(); ++d) {
      if (j.spec.drivers[d].coordinate == k) eq = kinematic + (j.spec.driver ? 1 : 0) + static_cast<int>(d);
    }
    // The equation q_k - f = 0 adds s lambda dq_k to the residual: the applied load is -s lambda.
    if (eq >= 0) return -s * lambda_(j.firstMultiplier + eq);
  }
  throw std::invalid_argument("jointDriveForce: joint " + std::to_string(joint) + " coordinate " + std::to_string(k) +
                              " is not driven");
}

void StructuralModel::requireJointCoordinate(const char* what, int joint, int coordinate) const {
  requireOpen(finalized_);
  if (joint < 0 || joint >= jointCount()) {
    throw std::out_of_range(std::string(what) + ": joint = " + std::to_string(joint) + " does not exist");
  }
  const int nc = joints::coordinateCount(joints_[static_cast<std::size_t>(joint)].spec.type);
  if (coordinate < 0 || coordinate >= nc) {
    throw std::out_of_range(std::string(what) + ": coordinate = " + std::to_string(coordinate) + ", joint " +
                            std::to_string(joint) + " has " + std::to_string(nc));
  }
}

int StructuralModel::addJointSpringDamper(const JointSpringDamper& e) {
  requireJointCoordinate("JointSpringDamper", e.joint, e.coordinate);
  requireNonNegative("JointSpringDamper", "stiffness", e.stiffness);
  requireNonNegative("JointSpringDamper", "damping", e.damping);
  if (!std::isfinite(e.rest)) throw std::invalid_argument("JointSpringDamper: rest is not finite");
  if (!std::isfinite(e.force)) throw std::invalid_argument("JointSpringDamper: force is not finite");
  jointSprings_.push_back(e);
  return static_cast<int>(jointSprings_.size()) - 1;
}

void StructuralModel::setJointSpringForce(int element, double force) {
  if (element < 0 || element >= static_cast<int>(jointSprings_.size())) {
    throw std::out_of_range("setJointSpringForce: element = " + std::to_string(element) + " does not exist");
  }
  if (!std::isfinite(force)) throw std::invalid_argument("setJointSpringForce: force is not finite");
  jointSprings_[static_cast<std::size_t>(element)].force = force;
}

void StructuralModel::setJointSpringStiffness(int element, double stiffness) {
  if (element < 0 || element >= static_cast<int>(jointSprings_.size())) {
    throw std::out_of_range("setJointSpringStiffness: element = " + std::to_string(element) + " does not exist");
  }
  if (!(stiffness >= 0.0 && std::isfinite(stiffness))) {
    throw std::invalid_argument("setJointSpringStiffness: stiffness = " + std::to_string(stiffness) +
                                " must be finite and >= 0");
  }
  jointSprings_[static_cast<std::size_t>(element)].stiffness = stiffness;
}

int StructuralModel::addJointStop(const JointStop& e) {
  requireJointCoordinate("JointStop", e.joint, e.coordinate);
  if (!(e.lower < e.upper)) {
    throw std::invalid_argument("JointStop: lower = " + std::to_string(e.lower) + " must be below upper = " +
                                std::to_string(e.upper));
  }
  if (!(e.stiffness > 0.0) || !std::isfinite(e.stiffness)) {
    throw std::invalid_argument("JointStop: stiffness = " + std::to_string(e.stiffness) + ", expected > 0");
  }
  requireNonNegative("JointStop", "dissipation", e.dissipation);
  jointStops_.push_back(e);
  return static_cast<int>(jointStops_.size()) - 1;
}

int StructuralModel::addSpringDamper(const SpringDamper& e) {
  requireOpen(finalized_);
  if (e.nodeB < 0 || e.nodeB >= nodeCount() || e.nodeA < -1 || e.nodeA >= nodeCount() || e.nodeA == e.nodeB) {
    throw std::out_of_range("SpringDamper: nodes " + std::to_string(e.nodeA) + " -> " + std::to_string(e.nodeB) +
                            " (A may be -1 for the ground, B must be a node, A != B)");
  }
  requireNonNegative("SpringDamper", "stiffness", e.stiffness);
  requireNonNegative("SpringDamper", "damping", e.damping);
  SpringDamper s = e;
  if (s.restLength < 0.0) {
    const NodeState a = e.nodeA >= 0 ? reference_[static_cast<std::size_t>(e.nodeA)] : NodeState{};
    const NodeState& b = reference_[static_cast<std::size_t>(e.nodeB)];
    s.restLength = (b.position + b.rotation * e.offsetB - a.position - a.rotation * e.offsetA).norm();
  }
  springs_.push_back(s);
  return static_cast<int>(springs_.size()) - 1;
}

int StructuralModel::addRotationalSpringDamper(const RotationalSpringDamper& e) {
  requireOpen(finalized_);
  if (e.nodeB < 0 || e.nodeB >= nodeCount() || e.nodeA < -1 || e.nodeA >= nodeCount() || e.nodeA == e.nodeB) {
    throw std::out_of_range("RotationalSpringDamper: nodes " + std::to_string(e.nodeA) + " -> " +
                            std::to_string(e.nodeB) + " (A may be -1 for the ground, B must be a node, A != B)");
  }
  requireSymmetricPsd("RotationalSpringDamper", "stiffness", e.stiffness);
  requireSymmetricPsd("RotationalSpringDamper", "damping", e.damping);
  const NodeState a = e.nodeA >= 0 ? reference_[static_cast<std::size_t>(e.nodeA)] : NodeState{};
  rotationalSprings_.push_back({e, a.rotation.transpose() * reference_[static_cast<std::size_t>(e.nodeB)].rotation});
  return static_cast<int>(rotationalSprings_.size()) - 1;
}

void StructuralModel::forceElementNodes(std::size_t e, int& nodeA, int& nodeB) const {
  auto jointNodes = [&](int joint) {
    const JointSpec& s = joints_[static_cast<std::size_t>(joint)].spec;
    nodeA = s.nodeA;
    nodeB = s.nodeB;
  };
  if (e < jointSprings_.size()) return jointNodes(jointSprings_[e].joint);
  e -= jointSprings_.size();
  if (e < jointStops_.size()) return jointNodes(jointStops_[e].joint);
  e -= jointStops_.size();
  if (e < springs_.size()) {
    nodeA = springs_[e].nodeA;
    nodeB = springs_[e].nodeB;
    return;
  }
  e -= springs_.size();
  nodeA = rotationalSprings_[e].spec.nodeA;
  nodeB = rotationalSprings_[e].spec.nodeB;
}

double StructuralModel::forceElementTerms(std::size_t e, bool inertia, bool tangent, Vec12& r, Mat12& kq,
                                          Mat12& kv) const {
  r.setZero();
  if (tangent) {
    kq.setZero();
    kv.setZero();
  }
  int na = -1;
  int nb = -1;
  forceElementNodes(e, na, nb);
  // Dampers act in dynamic analyses only: a static solution is an equilibrium at rest.
  const Vec12 v = inertia ? pairVelocity(na, nb) : Vec12::Zero();
  const double velocityGain = inertia ? 1.0 : 0.0;
  if (e < jointSprings_.size()) {
    const JointSpringDamper& s = jointSprings_[e];
    const JointScalar q = coordinateOf(joints_[static_cast<std::size_t>(s.joint)], s.coordinate, tangent);
    const double stretch = q.value - s.rest;
    const double force = s.stiffness * stretch + s.damping * q.gradient.dot(v) - s.force;
    joints::coordinateForce(q, v, force, s.stiffness, velocityGain * s.damping, tangent, r, kq, kv);
    return 0.5 * s.stiffness * stretch * stretch;
  }
  e -= jointSprings_.size();
  if (e < jointStops_.size()) {
    const JointStop& s = jointStops_[e];
    const JointScalar q = coordinateOf(joints_[static_cast<std::size_t>(s.joint)], s.coordinate, tangent);
    // Penetration beyond the stop (signed so that the contact force opposes it).
    const double over = q.value > s.upper ? q.value - s.upper : q.value < s.lower ? q.value - s.lower : 0.0;
    if (over == 0.0) return 0.0;
    // Penetration delta = |over|, d(delta)/dt = sigma qdot: F = k over (1 + a sigma qdot).
    const double sigma = over > 0.0 ? 1.0 : -1.0;
    const double a = velocityGain * s.dissipation * sigma;
    const double qdot = q.gradient.dot(v);
    const double force = s.stiffness * over * (1.0 + a * qdot);
    joints::coordinateForce(q, v, force, s.stiffness * (1.0 + a * qdot), s.stiffness * a * over, tangent, r, kq, kv);
    return 0.5 * s.stiffness * over * over;
  }
  e -= jointStops_.size();
  const NodeState a = nodeOrGround(na);
  const NodeState& b = state_[static_cast<std::size_t>(nb)];
  if (e < springs_.size()) {
    SpringDamper s = springs_[e];
    s.damping *= velocityGain;
    return joints::springDamperTerms(s, s.restLength, a, b, v, tangent, r, kq, kv);
  }
  e -= springs_.size();
  return joints::rotationalTerms(rotationalSprings_[e].spec, rotationalSprings_[e].c0, a, b, v, tangent, r, kq, kv);
}

void StructuralModel::addForceElements(const AssemblyOptions& opt, Eigen::VectorXd& residual, CscMatrix* jacobian,
                                       double& forceNorm) const {
  const bool tangent = jacobian != nullptr;
  Vec12 r;
  Mat12 kq;
  Mat12 kv;
  for (std::size_t e = 0; e < forceElementCount(); ++e) {
    forceElementTerms(e, opt.inertia, tangent, r, kq, kv);
    int na = -1;
    int nb = -1;
    forceElementNodes(e, na, nb);
    const int ids[2] = {na, nb};
    for (int side = 0; side < 2; ++side) {
      if (ids[side] < 0) continue;
      for (int c = 0; c < 6; ++c) {
        const int row = dof(ids[side], c);
        if (row >= 0) residual(row) += r(6 * side + c);
      }
    }
    forceNorm = std::max(forceNorm, r.lpNorm<Eigen::Infinity>());
    if (!tangent) continue;
    if (opt.rotationMaps != nullptr) {
      for (int side = 0; side < 2; ++side) {
        if (ids[side] < 0) continue;
        const Mat3& t = (*opt.rotationMaps)[static_cast<std::size_t>(ids[side])];
        kq.middleCols<3>(6 * side + 3) = kq.middleCols<3>(6 * side + 3) * t;
      }
    }
    if (opt.inertia) kq += opt.dampingFactor * kv;
    const int* sl = &forceSlots_[144 * e];
    for (int c = 0; c < 12; ++c) {
      for (int rr = 0; rr < 12; ++rr) {
        const int slot = sl[12 * c + rr];
        if (slot >= 0) jacobian->values[static_cast<std::size_t>(slot)] += kq(rr, c);
      }
    }
  }
}

double StructuralModel::springPotentialEnergy() const {
  double v = 0.0;
  Vec12 r;
  Mat12 kq;
  Mat12 kv;
  for (std::size_t e = 0; e < forceElementCount(); ++e) v += forceElementTerms(e, false, false, r, kq, kv);
  return v;
}

}  // namespace swashplate::structure
