// StructuralModel::assembleDiscreteStep: the residual of the energy-consistent schemes
// (discrete_gradient.hpp for the construction and the references, dynamic_solver.hpp for the
// schemes). Energy balance of a step, from the residual's rows being zero at the free DOFs:
//   (T + V)_n+1 - (T + V)_n = W_loads - D,   D = alpha (sum |dV|^2_M0 + sum |de|^2_C) + damper work >= 0
// (V: strain, springs and stops, weight), as long as the constraints hold at both ends of the step
// and no node is prescribed (a prescribed node's row is not an equation: its support does work).
#include "solvers/structure/discrete_gradient.hpp"
#include "solvers/structure/structural_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace swashplate::structure {

namespace {
// Swaps a scratch configuration into the model for the lifetime of the object.
template <class T>
class Swapped {
 public:
  Swapped(std::vector<T>& live, std::vector<T>& other) : live_(live), other_(other) { live_.swap(other_); }
  ~Swapped() { live_.swap(other_); }
  Swapped(const Swapped&) = delete;
  Swapped& operator=(const Swapped&) = delete;

 private:
  std::vector<T>& live_;
  std::vector<T>& other_;
};

// Length that weights rotations against translations in a rigid body's correction.
double bodyLength(const RigidBody& b, double fallback) {
  if (b.mass > 0.0 && b.inertia.trace() > 0.0) return std::sqrt(b.inertia.trace() / b.mass);
  return b.offset.norm() > 0.0 ? b.offset.norm() : fallback;
}
}  // namespace

double StructuralModel::assembleDiscreteStep(const DiscreteStep& step, Eigen::VectorXd& residual,
                                             AssemblyNorms* norms) {
  if (!finalized_) throw std::logic_error("StructuralModel::assembleDiscreteStep before finalize()");
  const std::size_t nn = reference_.size();
  if (step.start == nullptr || step.startVelocity == nullptr || step.start->size() != nn ||
      step.startVelocity->size() != nn) {
    throw std::invalid_argument("StructuralModel::assembleDiscreteStep: start state and velocities must cover every node");
  }
  if (!(step.timeStep > 0.0) || !(step.alpha >= 0.0)) {
    throw std::invalid_argument("StructuralModel::assembleDiscreteStep: time step must be > 0 and alpha >= 0");
  }
  if (omega_.squaredNorm() > 0.0) {
    throw std::logic_error("StructuralModel: dynamics are written in the inertial frame; prescribe "
                           "the rotation instead of a rotating frame");
  }
  const double h = step.timeStep;
  const std::vector<Vec6>& v0 = *step.startVelocity;
  stepStart_ = *step.start;
  stepMid_.resize(nn);
  stepIncrement_.resize(nn);
  stepVelocity_.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) {
    stepIncrement_[n] = stepIncrement(stepStart_[n], state_[n]);
    stepMid_[n] = stepMidpoint(stepStart_[n], stepIncrement_[n]);
    stepVelocity_[n] = stepIncrement_[n] / h;  // the mean velocity of the step: dampers see it
  }
  residual.setZero(unknownCount());
  double forceNorm = 0.0;
  auto scatterRows = [&](int node, const auto& f, int offset) {
    if (node < 0) return;
    for (int c = 0; c < 6; ++c) {
      const int row = dof(node, c);
      if (row >= 0) residual(row) += f(offset + c);
    }
  };

  // Beams: strain averaging plus midpoint momenta, one correction per element.
  auto beams = [&](const auto& list, auto tag) {
    constexpr int n = decltype(tag)::value;
    using Beam = BeamElement<n>;
    typename Beam::VecE fs;
    typename Beam::VecE fi;
    typename Beam::VecE dq;
    double inertiaScale = 0.0;
    for (const Beam& beam : list) {
      const auto& nodes = beam.nodes();
      const auto s0 = gatherNodes<n>(stepStart_, nodes);
      const auto sm = gatherNodes<n>(stepMid_, nodes);
      const auto s1 = gatherNodes<n>(state_, nodes);
      double work = beam.discreteInternalForces(s0, sm, s1, step.alpha, fs);
      work += beam.discreteInertialForces(s0, sm, s1, gatherNodes<n>(v0, nodes), gatherNodes<n>(velocity_, nodes),
                                          gravity_, h, step.alpha, fi, inertiaScale);
      forceNorm = std::max({forceNorm, fs.template lpNorm<Eigen::Infinity>(), fi.template lpNorm<Eigen::Infinity>(),
                            inertiaScale});
      for (int i = 0; i < n; ++i) dq.template segment<6>(6 * i) = stepIncrement_[static_cast<std::size_t>(nodes[static_cast<std::size_t>(i)])];
      fs += fi;
      correctToWork(fs, dq, work, beam.referenceLength());
      for (int i = 0; i < n; ++i) scatterRows(nodes[static_cast<std::size_t>(i)], fs, 6 * i);
    }
  };
  beams(beams2_, std::integral_constant<int, 2>{});
  beams(beams3_, std::integral_constant<int, 3>{});

  DiscretePointInertia pi;
  for (const RigidBody& body : bodies_) {
    const auto node = static_cast<std::size_t>(body.node);
    discretePointInertia(body.materialMass(), stepStart_[node].rotation, stepMid_[node].rotation, state_[node].rotation,
                         stepIncrement_[node].head<3>(), v0[node], velocity_[node], gravity_, h, step.alpha, pi);
    forceNorm = std::max({forceNorm, pi.force.lpNorm<Eigen::Infinity>(), pi.scale});
    correctToWork(pi.force, stepIncrement_[node], pi.work, bodyLength(body, characteristicLength_));
    scatterRows(body.node, pi.force, 0);
  }

  // Force elements: the conservative part at the midpoint, corrected to the potential change; the
  // damper part at the mean velocity (its work h vbar . C vbar is the dissipation).
  Vec12 rc;
  Vec12 rd;
  Vec12 dq12;
  Mat12 kq;
  Mat12 kv;
  auto pairIncrement = [&](int na, int nb) {
    dq12.setZero();
    if (na >= 0) dq12.head<6>() = stepIncrement_[static_cast<std::size_t>(na)];
    if (nb >= 0) dq12.tail<6>() = stepIncrement_[static_cast<std::size_t>(nb)];
  };
  for (std::size_t e = 0; e < forceElementCount(); ++e) {
    int na = -1;
    int nb = -1;
    forceElementNodes(e, na, nb);
    pairIncrement(na, nb);
    double potential0 = 0.0;
    {
      const Swapped<NodeState> at(state_, stepStart_);
      potential0 = forceElementTerms(e, false, false, rc, kq, kv);
    }
    const double potential1 = forceElementTerms(e, false, false, rc, kq, kv);
    {
      const Swapped<NodeState> at(state_, stepMid_);
      const Swapped<Vec6> with(velocity_, stepVelocity_);
      forceElementTerms(e, false, false, rc, kq, kv);
      forceElementTerms(e, true, false, rd, kq, kv);
    }
    rd -= rc;
    correctToWork(rc, dq12, potential1 - potential0, characteristicLength_);
    rc += rd;
    forceNorm = std::max(forceNorm, rc.lpNorm<Eigen::Infinity>());
    scatterRows(na, rc, 0);
    scatterRows(nb, rc, 6);
  }

  // Applied loads at the midpoint (follower loads turn with the midpoint rotation).
  double loadWork = 0.0;
  {
    const Swapped<NodeState> at(state_, stepMid_);
    addExternal(1.0, residual, nullptr, &forceNorm);
  }
  for (const PointLoad& load : loads_) {
    const auto node = static_cast<std::size_t>(load.node);
    if (dof(load.node, 0) < 0) continue;  // loads on a prescribed node go into its support
    const Mat3& r = stepMid_[node].rotation;
    const Vec3 f = load.follower ? Vec3(r * load.force) : load.force;
    const Vec3 m = load.follower ? Vec3(r * load.moment) : load.moment;
    loadWork += f.dot(stepIncrement_[node].head<3>()) + m.dot(stepIncrement_[node].tail<3>());
  }
  loadWork += distributedLoadWork(stepMid_, stepIncrement_);

  // Joints: reactions through the discrete gradient of every equation at t_n+1, so that
  // lambda . G_d dq = lambda . (Phi(q_n+1) - Phi(q_n)) (zero on the manifold); rows s Phi(q_n+1).
  double constraint = 0.0;
  Vec18 r;
  Mat18 k;
  Vec12 g;
  Vec12 reaction;
  for (const JointData& j : joints_) {
    pairIncrement(j.spec.nodeA, j.spec.nodeB);
    Eigen::Matrix<double, 6, 1> phi0 = Eigen::Matrix<double, 6, 1>::Zero();
    {
      const Swapped<NodeState> at(state_, stepStart_);
      jointTerms(j, false, r, k);
      phi0.head(j.equations) = r.segment(12, j.equations);
    }
    jointTerms(j, false, r, k);
    const Eigen::Matrix<double, 6, 1> phi1 = r.segment<6>(12);
    {
      const Swapped<NodeState> at(state_, stepMid_);
      jointTerms(j, true, r, k);
    }
    reaction.setZero();
    for (int q = 0; q < j.equations; ++q) {
      g = k.block<1, 12>(12 + q, 0).transpose();  // s dPhi_q/dq at the midpoint
      correctToWork(g, dq12, phi1(q) - phi0(q), characteristicLength_);
      reaction += lambda_(j.firstMultiplier + q) * g;
      residual(freeDofs_ + j.firstMultiplier + q) = phi1(q);
      constraint = std::max(constraint, std::abs(phi1(q)) / constraintScale_);
    }
    forceNorm = std::max(forceNorm, reaction.lpNorm<Eigen::Infinity>());
    scatterRows(j.spec.nodeA, reaction, 0);
    scatterRows(j.spec.nodeB, reaction, 6);
  }
  if (norms != nullptr) {
    norms->force = forceNorm;
    norms->constraint = constraint;
  }
  return loadWork;
}

double StructuralModel::gravityPotentialEnergy() const {
  double v = rigidBodyPotentialEnergy();
  for (const auto& b : beams2_) v += b.gravityPotential(gatherNodes<2>(state_, b.nodes()), gravity_);
  for (const auto& b : beams3_) v += b.gravityPotential(gatherNodes<3>(state_, b.nodes()), gravity_);
  return v;
}

}  // namespace swashplate::structure
