#include "solvers/structure/distributed_load.hpp"

#include "solvers/structure/structural_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace swashplate::structure {

std::string distributedLoadProblem(const DistributedLoad& load) {
  const std::pair<const char*, const Vec3*> fields[] = {{"forceStart", &load.forceStart},
                                                        {"forceEnd", &load.forceEnd},
                                                        {"momentStart", &load.momentStart},
                                                        {"momentEnd", &load.momentEnd}};
  for (const auto& [name, v] : fields) {
    if (!v->allFinite()) {
      std::ostringstream msg;
      msg << name << " = (" << v->x() << ", " << v->y() << ", " << v->z() << "): expected finite components";
      return msg.str();
    }
  }
  return {};
}

template <int N>
void distributedLoadForces(const BeamElement<N>& beam, const typename BeamElement<N>::States& s,
                           const DistributedLoad& load, double factor, typename BeamElement<N>::VecE& f,
                           typename BeamElement<N>::MatE* k) {
  using Beam = BeamElement<N>;
  const bool tangent = k != nullptr && load.follower;
  std::array<typename Beam::LoadPoint, N> points;
  // A dead load needs no rotation: the reference points carry weights and shape functions.
  beam.loadPoints(s, tangent, points);
  f.setZero();
  for (const auto& p : points) {
    // Linear in xi between the end values: (1 - xi)/2 = N_0 (two nodes), (1 + N_0 - N_2)/2 (three
    // nodes, where xi = N_2 - N_0).
    const double a = N == 2 ? p.shape[0] : 0.5 * (1.0 + p.shape[0] - p.shape[N - 1]);
    Vec3 force = factor * (a * load.forceStart + (1.0 - a) * load.forceEnd);
    Vec3 moment = factor * (a * load.momentStart + (1.0 - a) * load.momentEnd);
    if (load.follower) {
      force = p.rotation * force;
      moment = p.rotation * moment;
    }
    for (int i = 0; i < N; ++i) {
      const double w = p.weight * p.shape[static_cast<std::size_t>(i)];
      f.template segment<3>(6 * i) += w * force;
      f.template segment<3>(6 * i + 3) += w * moment;
    }
    if (!tangent) continue;
    // r = f_int - f_ext: dr_i/dtheta_j = +w N_i skew(R f_m) g_j.
    const Mat3 sf = skew(force);
    const Mat3 sm = skew(moment);
    for (int j = 0; j < N; ++j) {
      const Mat3& g = p.variation[static_cast<std::size_t>(j)];
      const Mat3 kf = sf * g;
      const Mat3 km = sm * g;
      for (int i = 0; i < N; ++i) {
        const double w = p.weight * p.shape[static_cast<std::size_t>(i)];
        k->template block<3, 3>(6 * i, 6 * j + 3) += w * kf;
        k->template block<3, 3>(6 * i + 3, 6 * j + 3) += w * km;
      }
    }
  }
}

template void distributedLoadForces<2>(const Beam2&, const Beam2::States&, const DistributedLoad&, double,
                                       Beam2::VecE&, Beam2::MatE*);
template void distributedLoadForces<3>(const Beam3&, const Beam3::States&, const DistributedLoad&, double,
                                       Beam3::VecE&, Beam3::MatE*);

// --- StructuralModel: the distributed-load hook of its load assembly ---

int StructuralModel::addDistributedLoad(const DistributedLoad& load) {
  const int count = load.threeNode ? static_cast<int>(beams3_.size()) : static_cast<int>(beams2_.size());
  if (load.beam < 0 || load.beam >= count) {
    std::ostringstream msg;
    msg << "DistributedLoad: beam " << load.beam << " is not a " << (load.threeNode ? "three" : "two")
        << "-node beam of the model (0.." << count - 1 << ")";
    throw std::out_of_range(msg.str());
  }
  if (const std::string problem = distributedLoadProblem(load); !problem.empty()) {
    throw std::invalid_argument("DistributedLoad on " + std::string(load.threeNode ? "three" : "two") +
                                "-node beam " + std::to_string(load.beam) + ": " + problem);
  }
  distributedLoads_.push_back(load);
  return static_cast<int>(distributedLoads_.size()) - 1;
}

template <int N>
void StructuralModel::distributedLoadTerms(const BeamElement<N>& beam, const DistributedLoad& load, double factor,
                                           Eigen::VectorXd& residual, CscMatrix* jacobian, const int* slots,
                                           double* forceNorm, const std::vector<Mat3>* rotationMaps) const {
  using Beam = BeamElement<N>;
  typename Beam::VecE f;
  typename Beam::MatE k;
  const bool tangent = jacobian != nullptr && load.follower;
  if (tangent) k.setZero();
  distributedLoadForces<N>(beam, gatherNodes<N>(state_, beam.nodes()), load, factor, f, tangent ? &k : nullptr);
  for (int b = 0; b < 6 * N; ++b) {
    const int row = dof(beam.nodes()[static_cast<std::size_t>(b / 6)], b % 6);
    if (row >= 0) residual(row) -= f(b);
  }
  if (forceNorm != nullptr) *forceNorm = std::max(*forceNorm, f.template lpNorm<Eigen::Infinity>());
  if (!tangent) return;
  if (rotationMaps != nullptr) {
    for (int j = 0; j < N; ++j) {
      const Mat3& t = (*rotationMaps)[static_cast<std::size_t>(beam.nodes()[static_cast<std::size_t>(j)])];
      k.template middleCols<3>(6 * j + 3) = k.template middleCols<3>(6 * j + 3) * t;
    }
  }
  for (int c = 0; c < 6 * N; ++c) {
    for (int r = 0; r < 6 * N; ++r) {
      const int slot = slots[6 * N * c + r];
      if (slot >= 0) jacobian->values[static_cast<std::size_t>(slot)] += k(r, c);
    }
  }
}

void StructuralModel::addDistributedLoads(double loadFactor, Eigen::VectorXd& residual, CscMatrix* jacobian,
                                          double* forceNorm, const std::vector<Mat3>* rotationMaps) const {
  for (const DistributedLoad& load : distributedLoads_) {
    const auto e = static_cast<std::size_t>(load.beam);
    if (load.threeNode) {
      distributedLoadTerms<3>(beams3_[e], load, loadFactor, residual, jacobian, &slots3_[324 * e], forceNorm,
                              rotationMaps);
    } else {
      distributedLoadTerms<2>(beams2_[e], load, loadFactor, residual, jacobian, &slots2_[144 * e], forceNorm,
                              rotationMaps);
    }
  }
}

double StructuralModel::distributedLoadWork(const std::vector<NodeState>& at, const std::vector<Vec6>& increment) const {
  double work = 0.0;
  auto one = [&](const auto& beam, const DistributedLoad& load) {
    constexpr int n = std::decay_t<decltype(beam)>::kNodes;
    typename BeamElement<n>::VecE f;
    distributedLoadForces<n>(beam, gatherNodes<n>(at, beam.nodes()), load, 1.0, f, nullptr);
    for (int i = 0; i < n; ++i) {
      const int node = beam.nodes()[static_cast<std::size_t>(i)];
      if (dof(node, 0) < 0) continue;  // a prescribed node's load goes into its support
      work += f.template segment<6>(6 * i).dot(increment[static_cast<std::size_t>(node)]);
    }
  };
  for (const DistributedLoad& load : distributedLoads_) {
    if (load.threeNode) {
      one(beams3_[static_cast<std::size_t>(load.beam)], load);
    } else {
      one(beams2_[static_cast<std::size_t>(load.beam)], load);
    }
  }
  return work;
}

}  // namespace swashplate::structure
