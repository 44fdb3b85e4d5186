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
  std::array<NodeState, N> s;
  for (int i = 0; i < N; ++i) s[i] = state_[static_cast<std::size_t>(nodes[i])];
  return s;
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
  SparsePatternBuilder builder(freeDofs_);
  std::vector<int> ids2;
  std::vector<int> ids3;
  std::vector<int> idsNode;
  for (const auto& e : beams2_) addElementPattern<2>(e.nodes(), builder, ids2);
  for (const auto& e : beams3_) addElementPattern<3>(e.nodes(), builder, ids3);
  // Every free node gets its diagonal block, so follower loads and isolated nodes are covered.
  for (int n = 0; n < static_cast<int>(nn); ++n) addElementPattern<1>({n}, builder, idsNode);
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
  Vec3 lo = reference_.front().position;
  Vec3 hi = lo;
  for (const auto& s : reference_) {
    lo = lo.cwiseMin(s.position);
    hi = hi.cwiseMax(s.position);
  }
  characteristicLength_ = std::max((hi - lo).norm(), 1e-12);
  state_ = reference_;
  finalized_ = true;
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

void StructuralModel::addExternal(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian) const {
  for (const PointLoad& load : loads_) {
    const NodeState& s = state_[static_cast<std::size_t>(load.node)];
    const Vec3 f = loadFactor * (load.follower ? Vec3(s.rotation * load.force) : load.force);
    const Vec3 m = loadFactor * (load.follower ? Vec3(s.rotation * load.moment) : load.moment);
    const int d0 = dof(load.node, 0);
    if (d0 < 0) continue;  // load on a clamped node goes straight into the support
    residual.segment<3>(d0) -= f;
    residual.segment<3>(d0 + 3) -= m;
    if (jacobian != nullptr && load.follower) {
      // d(R F) = dtheta x (R F) = -skew(R F) dtheta, and r = -f: dr/dtheta = +skew(f).
      Mat6 k = Mat6::Zero();
      k.block<3, 3>(0, 3) = skew(f);
      k.block<3, 3>(3, 3) = skew(m);
      scatterMatrix<1>(k, &nodeSlots_[36 * static_cast<std::size_t>(load.node)], *jacobian);
    }
  }
}

void StructuralModel::assemble(double loadFactor, Eigen::VectorXd& residual, CscMatrix& jacobian) const {
  if (!finalized_) throw std::logic_error("StructuralModel::assemble before finalize()");
  if (jacobian.nnz() != pattern_.nnz()) jacobian = pattern_;
  residual.setZero(freeDofs_);
  jacobian.setZero();
  const bool rotating = omega_.squaredNorm() > 0.0;
  const Vec3 omegaScaled = std::sqrt(loadFactor) * omega_;  // centrifugal ~ omega^2 ~ lambda
  {
    Beam2::MatE k;
    Beam2::VecE f;
    Beam2::VecE fc;
    for (std::size_t e = 0; e < beams2_.size(); ++e) {
      const auto s = gather<2>(beams2_[e].nodes());
      beams2_[e].tangentStiffness(s, k, f);
      if (rotating && loadFactor > 0.0) {
        beams2_[e].centrifugalLoad(s, omegaScaled, fc, k);
        f -= fc;
      }
      scatter<2>(beams2_[e].nodes(), f, residual);
      scatterMatrix<2>(k, &slots2_[144 * e], jacobian);
    }
  }
  {
    Beam3::MatE k;
    Beam3::VecE f;
    Beam3::VecE fc;
    for (std::size_t e = 0; e < beams3_.size(); ++e) {
      const auto s = gather<3>(beams3_[e].nodes());
      beams3_[e].tangentStiffness(s, k, f);
      if (rotating && loadFactor > 0.0) {
        beams3_[e].centrifugalLoad(s, omegaScaled, fc, k);
        f -= fc;
      }
      scatter<3>(beams3_[e].nodes(), f, residual);
      scatterMatrix<3>(k, &slots3_[324 * e], jacobian);
    }
  }
  addExternal(loadFactor, residual, &jacobian);
}

void StructuralModel::assembleResidual(double loadFactor, Eigen::VectorXd& residual) const {
  if (!finalized_) throw std::logic_error("StructuralModel::assembleResidual before finalize()");
  residual.setZero(freeDofs_);
  const bool rotating = omega_.squaredNorm() > 0.0 && loadFactor > 0.0;
  const Vec3 omegaScaled = std::sqrt(std::max(loadFactor, 0.0)) * omega_;
  Beam2::MatE k2;
  Beam3::MatE k3;
  for (const auto& b : beams2_) {
    const auto s = gather<2>(b.nodes());
    Beam2::VecE f;
    b.internalForces(s, f);
    if (rotating) {
      Beam2::VecE fc;
      b.centrifugalLoad(s, omegaScaled, fc, k2);
      f -= fc;
    }
    scatter<2>(b.nodes(), f, residual);
  }
  for (const auto& b : beams3_) {
    const auto s = gather<3>(b.nodes());
    Beam3::VecE f;
    b.internalForces(s, f);
    if (rotating) {
      Beam3::VecE fc;
      b.centrifugalLoad(s, omegaScaled, fc, k3);
      f -= fc;
    }
    scatter<3>(b.nodes(), f, residual);
  }
  addExternal(loadFactor, residual, nullptr);
}

Eigen::VectorXd StructuralModel::externalForces(double loadFactor) const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(freeDofs_);
  addExternal(loadFactor, r, nullptr);
  return -r;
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
  return m;
}

double StructuralModel::strainEnergy() const {
  double e = 0.0;
  for (const auto& b : beams2_) e += b.strainEnergy(gather<2>(b.nodes()));
  for (const auto& b : beams3_) e += b.strainEnergy(gather<3>(b.nodes()));
  return e;
}

}  // namespace swashplate::structure
