#include "solvers/structure/structural_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace swashplate::structure {

namespace {
void requireNotFinalized(bool finalized) {
  if (finalized) throw std::logic_error("StructuralModel: topology is frozen after finalize()");
}
}  // namespace

int StructuralModel::addNode(const Vec3& position, const Mat3& rotation) {
  requireNotFinalized(finalized_);
  reference_.push_back({position, rotation});
  clamped_.push_back(false);
  return static_cast<int>(reference_.size()) - 1;
}

template <int N>
std::array<NodeState, N> StructuralModel::gather(const std::array<int, N>& nodes) const {
  return gatherNodes<N>(state_, nodes);
}

int StructuralModel::addBeam2(const std::array<int, 2>& nodes, const BeamSection& section) {
  requireNotFinalized(finalized_);
  std::array<NodeState, 2> ref;
  for (int i = 0; i < 2; ++i) ref[i] = reference_.at(static_cast<std::size_t>(nodes[i]));
  beams2_.emplace_back(nodes, section, ref);
  return static_cast<int>(beams2_.size()) - 1;
}

int StructuralModel::addBeam3(const std::array<int, 3>& nodes, const BeamSection& section) {
  requireNotFinalized(finalized_);
  std::array<NodeState, 3> ref;
  for (int i = 0; i < 3; ++i) ref[i] = reference_.at(static_cast<std::size_t>(nodes[i]));
  beams3_.emplace_back(nodes, section, ref);
  return static_cast<int>(beams3_.size()) - 1;
}

void StructuralModel::clampNode(int node) {
  requireNotFinalized(finalized_);
  clamped_.at(static_cast<std::size_t>(node)) = true;
}

void StructuralModel::addPointLoad(const PointLoad& load) {
  if (load.node < 0 || load.node >= nodeCount()) throw std::out_of_range("PointLoad: bad node");
  loads_.push_back(load);
}

void StructuralModel::prescribeNodeRotation(int node, const Vec3& axis, const TimeFunction& phi) {
  requireNotFinalized(finalized_);
  clamped_.at(static_cast<std::size_t>(node)) = true;
  prescribed_.push_back({node, axis.normalized(), phi});
}

int StructuralModel::addRigidBody(const RigidBody& body) {
  requireNotFinalized(finalized_);
  if (body.node < 0 || body.node >= nodeCount()) throw std::out_of_range("RigidBody: bad node");
  if (!(body.mass >= 0.0)) throw std::invalid_argument("RigidBody: negative mass");
  bodies_.push_back(body);
  return static_cast<int>(bodies_.size()) - 1;
}

int StructuralModel::addJoint(const JointSpec& spec) {
  requireNotFinalized(finalized_);
  if (spec.nodeB < 0 || spec.nodeB >= nodeCount() || spec.nodeA < -1 || spec.nodeA >= nodeCount() ||
      spec.nodeA == spec.nodeB) {
    throw std::out_of_range("Joint: bad node (A may be -1 for the ground, B must be a node, A != B)");
  }
  if ((spec.driver || !spec.drivers.empty()) && joints::coordinateCount(spec.type) == 0) {
    throw std::invalid_argument("Joint: a clamp or spherical joint has no coordinate to drive");
  }
  if (!spec.drivers.empty() && spec.type == JointType::Revolute) {
    throw std::invalid_argument("Joint: a revolute joint is driven through `driver` (drivers must be empty)");
  }
  JointData j;
  j.spec = spec;
  j.equations = joints::isLibraryType(spec.type)   ? joints::equationCount(spec)
                : spec.type == JointType::Spherical ? 3
                : spec.type == JointType::Clamp     ? 6
                : spec.driver                       ? 6
                                                    : 5;
  j.firstMultiplier = multiplierCount_;
  multiplierCount_ += j.equations;
  const NodeState a = spec.nodeA >= 0 ? reference_[static_cast<std::size_t>(spec.nodeA)] : NodeState{};
  const NodeState& b = reference_[static_cast<std::size_t>(spec.nodeB)];
  j.offset = a.rotation.transpose() * (b.position - a.position);
  j.c0 = a.rotation.transpose() * b.rotation;
  if (spec.type == JointType::Revolute) {
    if (!(spec.axis.norm() > 0.0)) throw std::invalid_argument("Joint: zero revolute axis");
    j.n = spec.axis.normalized();
    // Any right-handed pair normal to n: the angle origin is the reference configuration.
    const Vec3 helper = std::abs(j.n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    j.t1 = j.n.cross(helper).normalized();
    j.t2 = j.n.cross(j.t1);
  } else if (joints::isLibraryType(spec.type)) {
    const JointGeometry g = joints::libraryGeometry(spec, a, b);
    j.n = g.n;
    j.t1 = g.t1;
    j.t2 = g.t2;
  }
  joints_.push_back(j);
  return static_cast<int>(joints_.size()) - 1;
}

NodeState StructuralModel::nodeOrGround(int node) const {
  return node >= 0 ? state_[static_cast<std::size_t>(node)] : NodeState{};
}

void StructuralModel::setTime(double t) {
  time_ = t;
  for (const auto& p : prescribed_) {
    const auto n = static_cast<std::size_t>(p.node);
    state_[n].position = reference_[n].position;
    state_[n].rotation = expMap(p.phi.value(t) * p.axis) * reference_[n].rotation;
    velocity_[n] << Vec3::Zero(), p.phi.rate(t) * p.axis;
    acceleration_[n] << Vec3::Zero(), p.phi.acceleration(t) * p.axis;
  }
}

double StructuralModel::rawJointAngle(const JointData& j) const {
  const NodeState a = nodeOrGround(j.spec.nodeA);
  const NodeState& b = state_[static_cast<std::size_t>(j.spec.nodeB)];
  const Mat3 x = a.rotation.transpose() * b.rotation * j.c0.transpose();
  const Vec3 t1 = x * j.t1;
  return std::atan2(j.t2.dot(t1), j.t1.dot(t1));
}

double StructuralModel::jointAngle(int joint) const {
  return joints_.at(static_cast<std::size_t>(joint)).angle;
}

void StructuralModel::updateJointAngles() {
  constexpr double kTwoPi = 6.283185307179586;
  for (auto& j : joints_) {
    if (joints::isLibraryType(j.spec.type)) {
      for (int k = 0; k < joints::coordinateCount(j.spec.type); ++k) {
        j.coordinates[static_cast<std::size_t>(k)] = coordinateOf(j, k, false).value;
      }
      continue;
    }
    if (j.spec.type != JointType::Revolute) continue;
    const double raw = rawJointAngle(j);
    // Unwrap: the step never turns a joint by half a revolution.
    j.angle += std::remainder(raw - j.angle, kTwoPi);
  }
}

std::vector<std::pair<int, int>> StructuralModel::positionMultipliers() const {
  std::vector<std::pair<int, int>> out;
  for (const auto& j : joints_)
    if (!joints::isLibraryType(j.spec.type)) out.emplace_back(j.firstMultiplier, j.spec.nodeB);
  return out;
}

void StructuralModel::jointTerms(const JointData& j, bool tangent, Vec18& r, Mat18& k) const {
  r.setZero();
  if (tangent) k.setZero();
  const double s = constraintScale_;
  const NodeState a = nodeOrGround(j.spec.nodeA);
  const NodeState& b = state_[static_cast<std::size_t>(j.spec.nodeB)];
  if (joints::isLibraryType(j.spec.type)) {
    joints::terms(j.spec, j.geometry(), a, b, lambda_.data() + j.firstMultiplier, s, time_, j.coordinates, tangent,
                  r, k);
    return;
  }
  const Eigen::Ref<const Eigen::VectorXd> lam = lambda_.segment(j.firstMultiplier, j.equations);
  // Position: Phi = x_B - x_A - R_A d; dPhi = dx_B - dx_A + skew(R_A d) dtheta_A.
  const Vec3 rd = a.rotation * j.offset;
  const Vec3 lp = lam.head<3>();
  r.segment<3>(12) = s * (b.position - a.position - rd);
  r.segment<3>(0) = -s * lp;
  r.segment<3>(3) = s * lp.cross(rd);
  r.segment<3>(6) = s * lp;
  if (tangent) {
    const Mat3 srd = skew(rd);
    k.block<3, 3>(12, 0) = -s * Mat3::Identity();
    k.block<3, 3>(12, 3) = s * srd;
    k.block<3, 3>(12, 6) = s * Mat3::Identity();
    k.block<3, 3>(0, 12) = -s * Mat3::Identity();
    k.block<3, 3>(3, 12) = -s * srd;
    k.block<3, 3>(6, 12) = s * Mat3::Identity();
    k.block<3, 3>(3, 3) += -s * skew(lp) * srd;
  }
  const bool fullRotation = j.spec.type == JointType::Clamp ||
                            (j.spec.type == JointType::Revolute && j.spec.driver.has_value());
  if (fullRotation) {
    // P = exp(-phi n) R_A^T R_B C0^T; dP P^T = skew(G^T (dtheta_B - dtheta_A)), G = R_A exp(phi n).
    const double phi = j.spec.driver ? j.spec.driver->value(time_) : 0.0;
    const Mat3 e = expMap(phi * j.n);
    const Mat3 g = a.rotation * e;
    const Vec3 lr = lam.tail<3>();
    const Vec3 glr = g * lr;
    const Vec3 phiR = logMap(e.transpose() * a.rotation.transpose() * b.rotation * j.c0.transpose());
    r.segment<3>(15) = s * phiR;
    // Reactions use B = G^T (exact on the constraint manifold, where they act at convergence);
    // the constraint rows use the exact derivative T(Phi)^-1 G^T so Newton converges
    // quadratically from off the manifold too.
    r.segment<3>(3) += -s * glr;
    r.segment<3>(9) += s * glr;
    if (tangent) {
      const Mat3 bt = tangentOperatorInverse(phiR) * g.transpose();
      k.block<3, 3>(15, 3) = -s * bt;
      k.block<3, 3>(15, 9) = s * bt;
      k.block<3, 3>(3, 15) = -s * g;
      k.block<3, 3>(9, 15) = s * g;
      // G rotates with node A: d(G lambda) = -skew(G lambda) dtheta_A.
      k.block<3, 3>(3, 3) += s * skew(glr);
      k.block<3, 3>(9, 3) += -s * skew(glr);
    }
  } else if (j.spec.type == JointType::Revolute) {
    const Vec3 bn = b.rotation * (j.c0.transpose() * j.n);
    const Vec3 tk[2] = {a.rotation * j.t1, a.rotation * j.t2};
    for (int q = 0; q < 2; ++q) {
      const Vec3 c = tk[q].cross(bn);
      const double l = lam(3 + q);
      r(15 + q) = s * tk[q].dot(bn);
      r.segment<3>(3) += s * l * c;
      r.segment<3>(9) -= s * l * c;
      if (tangent) {
        k.block<1, 3>(15 + q, 3) = s * c.transpose();
        k.block<1, 3>(15 + q, 9) = -s * c.transpose();
        k.block<3, 1>(3, 15 + q) = s * c;
        k.block<3, 1>(9, 15 + q) = -s * c;
        const Mat3 da = skew(bn) * skew(tk[q]);   // d(t x b)/dtheta_A
        const Mat3 db = -skew(tk[q]) * skew(bn);  // d(t x b)/dtheta_B
        k.block<3, 3>(3, 3) += s * l * da;
        k.block<3, 3>(3, 9) += s * l * db;
        k.block<3, 3>(9, 3) -= s * l * da;
        k.block<3, 3>(9, 9) -= s * l * db;
      }
    }
  }
}

double StructuralModel::constraintViolation() const {
  double worst = 0.0;
  Vec18 r;
  Mat18 k;
  for (const auto& j : joints_) {
    jointTerms(j, false, r, k);
    for (int q = 0; q < j.equations; ++q) worst = std::max(worst, std::abs(r(12 + q)) / constraintScale_);
  }
  return worst;
}

template <int N>
void StructuralModel::addElementPattern(const std::array<int, N>& nodes, SparsePatternBuilder& builder,
                                        std::vector<int>& entryIds) {
  for (int bj = 0; bj < 6 * N; ++bj) {
    const int col = dof(nodes[bj / 6], bj % 6);
    for (int bi = 0; bi < 6 * N; ++bi) {
      const int row = dof(nodes[bi / 6], bi % 6);
      entryIds.push_back(row >= 0 && col >= 0 ? builder.add(row, col) : -1);
    }
  }
}

void StructuralModel::finalize() {
  requireNotFinalized(finalized_);
  const std::size_t nn = reference_.size();
  dofMap_.assign(6 * nn, -1);
  freeDofs_ = 0;
  for (std::size_t n = 0; n < nn; ++n) {
    if (clamped_[n]) continue;
    for (std::size_t c = 0; c < 6; ++c) dofMap_[6 * n + c] = freeDofs_++;
  }
  if (freeDofs_ == 0) throw std::logic_error("StructuralModel: no free DOF");
  SparsePatternBuilder builder(freeDofs_ + multiplierCount_);
  std::vector<int> ids2;
  std::vector<int> ids3;
  std::vector<int> idsNode;
  for (const auto& e : beams2_) addElementPattern<2>(e.nodes(), builder, ids2);
  for (const auto& e : beams3_) addElementPattern<3>(e.nodes(), builder, ids3);
  // Every free node gets its diagonal block, so follower loads and isolated nodes are covered.
  for (int n = 0; n < static_cast<int>(nn); ++n) addElementPattern<1>({n}, builder, idsNode);
  // Joints: a dense 18 x 18 block over [A 6, B 6, multipliers (up to 6)].
  std::vector<int> idsJoint;
  for (const auto& j : joints_) {
    std::array<int, 18> local{};
    for (int c = 0; c < 6; ++c) {
      local[static_cast<std::size_t>(c)] = j.spec.nodeA >= 0 ? dof(j.spec.nodeA, c) : -1;
      local[static_cast<std::size_t>(6 + c)] = dof(j.spec.nodeB, c);
      local[static_cast<std::size_t>(12 + c)] = c < j.equations ? freeDofs_ + j.firstMultiplier + c : -1;
    }
    for (int c = 0; c < 18; ++c) {
      for (int r = 0; r < 18; ++r) {
        const int row = local[static_cast<std::size_t>(r)];
        const int col = local[static_cast<std::size_t>(c)];
        idsJoint.push_back(row >= 0 && col >= 0 ? builder.add(row, col) : -1);
      }
    }
  }
  // Force elements: a dense 12 x 12 block over [A 6, B 6].
  std::vector<int> idsForce;
  for (std::size_t e = 0; e < forceElementCount(); ++e) {
    int na = -1;
    int nb = -1;
    forceElementNodes(e, na, nb);
    std::array<int, 12> local{};
    for (int c = 0; c < 6; ++c) {
      local[static_cast<std::size_t>(c)] = na >= 0 ? dof(na, c) : -1;
      local[static_cast<std::size_t>(6 + c)] = nb >= 0 ? dof(nb, c) : -1;
    }
    for (int c = 0; c < 12; ++c) {
      for (int rr = 0; rr < 12; ++rr) {
        const int row = local[static_cast<std::size_t>(rr)];
        const int col = local[static_cast<std::size_t>(c)];
        idsForce.push_back(row >= 0 && col >= 0 ? builder.add(row, col) : -1);
      }
    }
  }
  std::vector<int> slotOfEntry;
  pattern_ = builder.finalize(slotOfEntry);
  auto toSlots = [&](const std::vector<int>& ids) {
    std::vector<int> out(ids.size(), -1);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (ids[k] >= 0) out[k] = slotOfEntry[static_cast<std::size_t>(ids[k])];
    }
    return out;
  };
  slots2_ = toSlots(ids2);
  slots3_ = toSlots(ids3);
  nodeSlots_ = toSlots(idsNode);
  jointSlots_ = toSlots(idsJoint);
  forceSlots_ = toSlots(idsForce);
  Vec3 lo = reference_.front().position;
  Vec3 hi = lo;
  for (const auto& s : reference_) {
    lo = lo.cwiseMin(s.position);
    hi = hi.cwiseMax(s.position);
  }
  // Scales Newton increments (|dx|/L): the extent of the nodes, or for a model whose nodes all
  // sit at one point (a single rigid body) the size of its bodies, else 1 (model units). A
  // vanishing L would make the increment test unreachable above round-off.
  characteristicLength_ = (hi - lo).norm();
  if (!(characteristicLength_ > 0.0)) {
    for (const RigidBody& b : bodies_) {
      characteristicLength_ = std::max(characteristicLength_, b.offset.norm());
      if (b.mass > 0.0) characteristicLength_ = std::max(characteristicLength_, std::sqrt(b.inertia.trace() / b.mass));
    }
  }
  if (!(characteristicLength_ > 0.0)) characteristicLength_ = 1.0;
  state_ = reference_;
  velocity_.assign(nn, Vec6::Zero());
  acceleration_.assign(nn, Vec6::Zero());
  lambda_.setZero(multiplierCount_);
  finalized_ = true;
  setTime(0.0);
}

void StructuralModel::setState(const std::vector<NodeState>& s) {
  if (s.size() != reference_.size()) throw std::invalid_argument("StructuralModel::setState: size");
  state_ = s;
}

void StructuralModel::applyIncrement(const Eigen::VectorXd& delta) {
  for (std::size_t n = 0; n < state_.size(); ++n) {
    const int d0 = dofMap_[6 * n];
    if (d0 < 0) continue;
    state_[n].position += delta.segment<3>(d0);
    state_[n].rotation = applySpatialIncrement(state_[n].rotation, delta.segment<3>(d0 + 3));
  }
  if (multiplierCount_ > 0) lambda_ += delta.segment(freeDofs_, multiplierCount_);
}

template <int N>
void StructuralModel::scatter(const std::array<int, N>& nodes, const Eigen::Matrix<double, 6 * N, 1>& f,
                              Eigen::VectorXd& residual) const {
  for (int b = 0; b < 6 * N; ++b) {
    const int row = dof(nodes[b / 6], b % 6);
    if (row >= 0) residual(row) += f(b);
  }
}

namespace {
template <int N>
void scatterMatrix(const Eigen::Matrix<double, 6 * N, 6 * N>& k, const int* slots, CscMatrix& jac) {
  for (int c = 0; c < 6 * N; ++c) {
    for (int r = 0; r < 6 * N; ++r) {
      const int s = slots[6 * N * c + r];
      if (s >= 0) jac.values[static_cast<std::size_t>(s)] += k(r, c);
    }
  }
}
}  // namespace

void StructuralModel::addExternal(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian,
                                  double* forceNorm, const std::vector<Mat3>* rotationMaps) const {
  for (const PointLoad& load : loads_) {
    const NodeState& s = state_[static_cast<std::size_t>(load.node)];
    const Vec3 f = loadFactor * (load.follower ? Vec3(s.rotation * load.force) : load.force);
    const Vec3 m = loadFactor * (load.follower ? Vec3(s.rotation * load.moment) : load.moment);
    const int d0 = dof(load.node, 0);
    if (d0 < 0) continue;  // load on a clamped node goes straight into the support
    residual.segment<3>(d0) -= f;
    residual.segment<3>(d0 + 3) -= m;
    if (forceNorm != nullptr) *forceNorm = std::max({*forceNorm, f.lpNorm<Eigen::Infinity>(), m.lpNorm<Eigen::Infinity>()});
    if (jacobian != nullptr && load.follower) {
      // d(R F) = dtheta x (R F) = -skew(R F) dtheta, and r = -f: dr/dtheta = +skew(f).
      Mat6 k = Mat6::Zero();
      k.block<3, 3>(0, 3) = skew(f);
      k.block<3, 3>(3, 3) = skew(m);
      if (rotationMaps != nullptr) k.middleCols<3>(3) = k.middleCols<3>(3) * (*rotationMaps)[static_cast<std::size_t>(load.node)];
      scatterMatrix<1>(k, &nodeSlots_[36 * static_cast<std::size_t>(load.node)], *jacobian);
    }
  }
  addDistributedLoads(loadFactor, residual, jacobian, forceNorm, rotationMaps);
}

void StructuralModel::assembleSystem(const AssemblyOptions& opt, Eigen::VectorXd& residual,
                                     CscMatrix* jacobian, AssemblyNorms* norms) const {
  if (!finalized_) throw std::logic_error("StructuralModel::assembleSystem before finalize()");
  const bool rotating = omega_.squaredNorm() > 0.0 && opt.loadFactor > 0.0;
  if (rotating && opt.inertia) {
    throw std::logic_error("StructuralModel: dynamics are written in the inertial frame; prescribe "
                           "the rotation instead of a rotating frame");
  }
  const bool tangent = jacobian != nullptr;
  if (tangent) {
    if (jacobian->nnz() != pattern_.nnz()) *jacobian = pattern_;
    jacobian->setZero();
  }
  residual.setZero(unknownCount());
  double forceNorm = 0.0;
  const Vec3 omegaScaled = std::sqrt(std::max(opt.loadFactor, 0.0)) * omega_;  // centrifugal ~ lambda
  auto beams = [&](const auto& list, const std::vector<int>& slots, auto tag) {
    constexpr int n = decltype(tag)::value;
    using Beam = BeamElement<n>;
    typename Beam::MatE k;
    typename Beam::MatE ki;
    typename Beam::VecE f;
    typename Beam::VecE fi;
    typename Beam::NodeVectors vel;
    typename Beam::NodeVectors acc;
    for (std::size_t e = 0; e < list.size(); ++e) {
      const Beam& beam = list[e];
      const auto st = gather<n>(beam.nodes());
      if (opt.inertia) {
        for (int i = 0; i < n; ++i) {
          const auto node = static_cast<std::size_t>(beam.nodes()[static_cast<std::size_t>(i)]);
          vel[static_cast<std::size_t>(i)] = velocity_[node];
          acc[static_cast<std::size_t>(i)] = acceleration_[node];
        }
      }
      if (opt.inertia && !tangent && !rotating) {
        // Residual-only dynamic pass (the modified-Newton hot path): one kinematics evaluation.
        beam.internalAndInertialForces(st, vel, acc, gravity_, f, fi);
        forceNorm = std::max({forceNorm, fi.template lpNorm<Eigen::Infinity>(),
                              (f - fi).template lpNorm<Eigen::Infinity>()});
        scatter<n>(beam.nodes(), f, residual);
        continue;
      }
      if (tangent && opt.finiteDifferenceBeamTangent) {
        beam.tangentStiffnessFiniteDifference(st, k, f);
      } else if (tangent) {
        beam.tangentStiffness(st, k, f);
      } else {
        beam.internalForces(st, f);
      }
      forceNorm = std::max(forceNorm, f.template lpNorm<Eigen::Infinity>());
      if (tangent && opt.rotationMaps != nullptr) {
        for (int i = 0; i < n; ++i) {
          const Mat3& t = (*opt.rotationMaps)[static_cast<std::size_t>(beam.nodes()[static_cast<std::size_t>(i)])];
          k.template middleCols<3>(6 * i + 3) = k.template middleCols<3>(6 * i + 3) * t;
        }
      }
      if (rotating) {
        // centrifugalLoad ADDS its load stiffness to the matrix it is given.
        beam.centrifugalLoad(st, omegaScaled, fi, tangent ? k : ki);
        f -= fi;
      }
      if (opt.inertia) {
        beam.inertialForces(st, vel, acc, gravity_, opt.massFactor, opt.dampingFactor, fi,
                            tangent ? &ki : nullptr);
        forceNorm = std::max(forceNorm, fi.template lpNorm<Eigen::Infinity>());
        f += fi;
        if (tangent) k += ki;
      }
      scatter<n>(beam.nodes(), f, residual);
      if (tangent) scatterMatrix<n>(k, &slots[static_cast<std::size_t>(36 * n * n) * e], *jacobian);
    }
  };
  beams(beams2_, slots2_, std::integral_constant<int, 2>{});
  beams(beams3_, slots3_, std::integral_constant<int, 3>{});
  if (opt.inertia) {
    PointInertia pi;
    for (const RigidBody& body : bodies_) {
      const auto node = static_cast<std::size_t>(body.node);
      pointInertia(body.materialMass(), state_[node].rotation, velocity_[node], acceleration_[node],
                   gravity_, tangent, pi);
      const int d0 = dof(body.node, 0);
      if (d0 < 0) continue;  // prescribed motion: its inertia loads the support only
      residual.segment<6>(d0) += pi.force;
      forceNorm = std::max(forceNorm, pi.force.lpNorm<Eigen::Infinity>());
      if (tangent) {
        const Mat6 k = opt.massFactor * pi.mass + opt.dampingFactor * pi.gyroscopic + pi.stiffness;
        scatterMatrix<1>(k, &nodeSlots_[36 * node], *jacobian);
      }
    }
  }
  addExternal(opt.loadFactor, residual, jacobian, &forceNorm, opt.rotationMaps);
  addForceElements(opt, residual, jacobian, forceNorm);
  double constraint = 0.0;
  if (!joints_.empty()) {
    Vec18 r;
    Mat18 k;
    for (std::size_t jj = 0; jj < joints_.size(); ++jj) {
      const JointData& j = joints_[jj];
      jointTerms(j, tangent, r, k);
      if (tangent && opt.rotationMaps != nullptr) {
        for (int side = 0; side < 2; ++side) {
          const int node = side == 0 ? j.spec.nodeA : j.spec.nodeB;
          if (node < 0) continue;
          const Mat3& t = (*opt.rotationMaps)[static_cast<std::size_t>(node)];
          k.middleCols<3>(6 * side + 3) = k.middleCols<3>(6 * side + 3) * t;
        }
      }
      const int ids[2] = {j.spec.nodeA, j.spec.nodeB};
      for (int side = 0; side < 2; ++side) {
        if (ids[side] < 0) continue;
        for (int c = 0; c < 6; ++c) {
          const int row = dof(ids[side], c);
          if (row >= 0) residual(row) += r(6 * side + c);
        }
      }
      forceNorm = std::max(forceNorm, r.head<12>().lpNorm<Eigen::Infinity>());
      for (int q = 0; q < j.equations; ++q) {
        residual(freeDofs_ + j.firstMultiplier + q) = r(12 + q);
        constraint = std::max(constraint, std::abs(r(12 + q)) / constraintScale_);
      }
      if (tangent) {
        const int* sl = &jointSlots_[324 * jj];
        for (int c = 0; c < 18; ++c) {
          for (int rr = 0; rr < 18; ++rr) {
            const int slot = sl[18 * c + rr];
            if (slot >= 0) jacobian->values[static_cast<std::size_t>(slot)] += k(rr, c);
          }
        }
      }
    }
  }
  if (norms != nullptr) {
    norms->force = forceNorm;
    norms->constraint = constraint;
  }
}

void StructuralModel::assemble(double loadFactor, Eigen::VectorXd& residual, CscMatrix& jacobian) const {
  AssemblyOptions opt;
  opt.loadFactor = loadFactor;
  assembleSystem(opt, residual, &jacobian);
}

void StructuralModel::assembleResidual(double loadFactor, Eigen::VectorXd& residual) const {
  AssemblyOptions opt;
  opt.loadFactor = loadFactor;
  assembleSystem(opt, residual, nullptr);
}

Eigen::VectorXd StructuralModel::externalForces(double loadFactor) const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(unknownCount());
  addExternal(loadFactor, r, nullptr);
  return -r;
}

double StructuralModel::kineticEnergy() const {
  double t = 0.0;
  auto beams = [&](const auto& list, auto tag) {
    constexpr int n = decltype(tag)::value;
    using Beam = BeamElement<n>;
    typename Beam::VecE f;
    typename Beam::NodeVectors vel;
    typename Beam::NodeVectors acc;
    for (const Beam& beam : list) {
      for (int i = 0; i < n; ++i) {
        const auto node = static_cast<std::size_t>(beam.nodes()[static_cast<std::size_t>(i)]);
        vel[static_cast<std::size_t>(i)] = velocity_[node];
        acc[static_cast<std::size_t>(i)] = Vec6::Zero();
      }
      t += beam.inertialForces(gather<n>(beam.nodes()), vel, acc, Vec3::Zero(), 0.0, 0.0, f, nullptr);
    }
  };
  beams(beams2_, std::integral_constant<int, 2>{});
  beams(beams3_, std::integral_constant<int, 3>{});
  PointInertia pi;
  for (const RigidBody& body : bodies_) {
    const auto node = static_cast<std::size_t>(body.node);
    pointInertia(body.materialMass(), state_[node].rotation, velocity_[node], Vec6::Zero(), Vec3::Zero(),
                 false, pi);
    t += pi.kineticEnergy;
  }
  return t;
}

double StructuralModel::rigidBodyPotentialEnergy() const {
  double v = 0.0;
  for (const RigidBody& body : bodies_) {
    const NodeState& s = state_[static_cast<std::size_t>(body.node)];
    v -= body.mass * gravity_.dot(s.position + s.rotation * body.offset);
  }
  return v;
}

Eigen::MatrixXd StructuralModel::assembleDenseMass() const {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(freeDofs_, freeDofs_);
  auto add = [&](const auto& beam, const auto& me) {
    const auto& nodes = beam.nodes();
    const int nd = static_cast<int>(me.rows());
    for (int c = 0; c < nd; ++c) {
      const int col = dof(nodes[static_cast<std::size_t>(c / 6)], c % 6);
      if (col < 0) continue;
      for (int r = 0; r < nd; ++r) {
        const int row = dof(nodes[static_cast<std::size_t>(r / 6)], r % 6);
        if (row >= 0) m(row, col) += me(r, c);
      }
    }
  };
  for (const auto& b : beams2_) {
    Beam2::MatE me;
    b.massMatrix(gather<2>(b.nodes()), me);
    add(b, me);
  }
  for (const auto& b : beams3_) {
    Beam3::MatE me;
    b.massMatrix(gather<3>(b.nodes()), me);
    add(b, me);
  }
  PointInertia pi;
  for (const RigidBody& body : bodies_) {
    const int d0 = dof(body.node, 0);
    if (d0 < 0) continue;
    pointInertia(body.materialMass(), state_[static_cast<std::size_t>(body.node)].rotation, Vec6::Zero(),
                 Vec6::Zero(), Vec3::Zero(), true, pi);
    m.block<6, 6>(d0, d0) += pi.mass;
  }
  return m;
}

double StructuralModel::strainEnergy() const {
  double e = 0.0;
  for (const auto& b : beams2_) e += b.strainEnergy(gather<2>(b.nodes()));
  for (const auto& b : beams3_) e += b.strainEnergy(gather<3>(b.nodes()));
  return e;
}

}  // namespace swashplate::structure
