#include "solvers/structure/beam_element.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cstdio>
#include <random>
#include <utility>

namespace swashplate::structure {
namespace {

// Fully coupled, symmetric positive definite sectional stiffness of order one.
BeamSection coupledSection() {
  Eigen::Matrix<double, 6, 6> a;
  a << 1.0, 0.1, -0.2, 0.05, 0.0, 0.1,  //
      0.0, 0.8, 0.1, 0.0, 0.02, 0.0,    //
      0.0, 0.0, 0.9, 0.1, 0.0, -0.05,   //
      0.0, 0.0, 0.0, 0.5, 0.1, 0.0,     //
      0.0, 0.0, 0.0, 0.0, 0.7, 0.05,    //
      0.0, 0.0, 0.0, 0.0, 0.0, 0.6;
  BeamSection s;
  s.stiffness = a.transpose() * a + 0.1 * Mat6::Identity();
  s.mass = Mat6::Identity();
  s.mass(0, 0) = s.mass(1, 1) = s.mass(2, 2) = 2.0;
  return s;
}

// A curved, pretwisted reference: points on an arc, rotations from the arc tangent plus twist.
template <int N>
std::array<NodeState, N> curvedReference() {
  std::array<NodeState, N> ref;
  for (int i = 0; i < N; ++i) {
    const double t = static_cast<double>(i) / (N - 1);
    const double a = 0.6 * t;
    ref[i].position = Vec3(std::sin(a) / 0.6, (1.0 - std::cos(a)) / 0.6, 0.1 * t);
    ref[i].rotation = expMap(Vec3(0.0, 0.0, a)) * expMap(Vec3(0.3 * t, 0.0, 0.0));
  }
  return ref;
}

template <int N>
std::array<NodeState, N> perturb(const std::array<NodeState, N>& s, double amp, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-amp, amp);
  auto out = s;
  for (auto& n : out) {
    n.position += Vec3(u(gen), u(gen), u(gen));
    n.rotation = expMap(Vec3(u(gen), u(gen), u(gen))) * n.rotation;
  }
  return out;
}

// State moved along generalized direction v by step h (the solver's own update rule).
template <int N>
std::array<NodeState, N> moved(const std::array<NodeState, N>& s,
                               const Eigen::Matrix<double, 6 * N, 1>& v, double h) {
  auto out = s;
  for (int i = 0; i < N; ++i) {
    out[i].position += h * v.template segment<3>(6 * i);
    out[i].rotation = expMap(h * v.template segment<3>(6 * i + 3)) * s[i].rotation;
  }
  return out;
}

template <typename T>
class BeamElementTyped : public ::testing::Test {};
using ElementTypes = ::testing::Types<Beam2, Beam3>;
TYPED_TEST_SUITE(BeamElementTyped, ElementTypes);

TYPED_TEST(BeamElementTyped, CurvedTwistedReferenceIsStrainFree) {
  constexpr int N = TypeParam::kNodes;
  const auto ref = curvedReference<N>();
  const TypeParam e(std::array<int, N>{}, coupledSection(), ref);
  typename TypeParam::VecE f;
  e.internalForces(ref, f);
  EXPECT_LT(f.norm(), 1e-13);
  EXPECT_LT(e.strainEnergy(ref), 1e-28);
}

TYPED_TEST(BeamElementTyped, ResidualIsGradientOfStrainEnergy) {
  constexpr int N = TypeParam::kNodes;
  const auto ref = curvedReference<N>();
  const TypeParam e(std::array<int, N>{}, coupledSection(), ref);
  const auto s = perturb<N>(ref, 0.2, 11);
  typename TypeParam::VecE f;
  e.internalForces(s, f);
  const double h = 1e-5;
  for (int k = 0; k < 6 * N; ++k) {
    typename TypeParam::VecE v = TypeParam::VecE::Zero();
    v(k) = 1.0;
    const double g = (e.strainEnergy(moved<N>(s, v, h)) - e.strainEnergy(moved<N>(s, v, -h))) / (2.0 * h);
    EXPECT_NEAR(f(k), g, 1e-8 * std::max(1.0, f.norm())) << "dof " << k;
  }
}

TYPED_TEST(BeamElementTyped, AnalyticTangentMatchesFiniteDifferencesOfResidual) {
  // The consistent tangent against central differences of the analytic residual along the
  // solver's own update, column by column, at random strongly deformed states of a curved,
  // pretwisted element with a fully coupled section. Truncation O(h^2) with h = 1e-5 and the
  // round-off eps |f| / h bound the difference near 1e-11 |K| (measured 5e-12..5e-11); 1e-9 allowed.
  constexpr int N = TypeParam::kNodes;
  const auto ref = curvedReference<N>();
  const TypeParam e(std::array<int, N>{}, coupledSection(), ref);
  for (const auto& [amp, seed] : {std::pair{0.05, 21u}, std::pair{0.3, 12u}, std::pair{0.8, 22u}, std::pair{1.2, 23u}}) {
    const auto s = perturb<N>(ref, amp, seed);
    typename TypeParam::MatE k;
    typename TypeParam::VecE f;
    e.tangentStiffness(s, k, f);
    typename TypeParam::VecE f0;
    e.internalForces(s, f0);
    EXPECT_LT((f - f0).norm(), 1e-13 * std::max(1.0, f0.norm())) << "amp " << amp;
    const double h = 1e-5;
    typename TypeParam::MatE fd;
    for (int c = 0; c < 6 * N; ++c) {
      typename TypeParam::VecE v = TypeParam::VecE::Zero();
      v(c) = 1.0;
      typename TypeParam::VecE fp;
      typename TypeParam::VecE fm;
      e.internalForces(moved<N>(s, v, h), fp);
      e.internalForces(moved<N>(s, v, -h), fm);
      fd.col(c) = (fp - fm) / (2.0 * h);
    }
    std::printf("  %d-node, perturbation %.2f: |K - K_fd| / |K_fd| = %.2e, asymmetry |K - K^T| / |K| = %.2e\n", N, amp,
                (k - fd).norm() / fd.norm(), (k - k.transpose()).norm() / k.norm());
    EXPECT_LT((k - fd).norm(), 1e-9 * fd.norm()) << "amp " << amp << "\n" << (k - fd);
    // Far from equilibrium the spatial-update tangent is not symmetric: the test would not see a
    // symmetrized (wrong) geometric part.
    if (amp > 0.5) {
      EXPECT_GT((k - k.transpose()).norm(), 1e-4 * k.norm());
    }
    // The finite-difference oracle kept for the benchmark agrees too.
    typename TypeParam::MatE kfd;
    e.tangentStiffnessFiniteDifference(s, kfd, f);
    EXPECT_LT((k - kfd).norm(), 1e-7 * k.norm());
  }
  // At the reference (an equilibrium) the tangent is the symmetric Hessian of the energy.
  typename TypeParam::MatE k;
  typename TypeParam::VecE f;
  e.tangentStiffness(ref, k, f);
  EXPECT_LT((k - k.transpose()).norm(), 1e-12 * k.norm());
  EXPECT_GT(k.norm(), 0.1);
}

TYPED_TEST(BeamElementTyped, ObjectiveUnderSuperposedRigidMotion) {
  constexpr int N = TypeParam::kNodes;
  const auto ref = curvedReference<N>();
  const TypeParam e(std::array<int, N>{}, coupledSection(), ref);
  const auto s = perturb<N>(ref, 0.2, 14);
  const Mat3 q = expMap(Vec3(2.0, -1.0, 0.7));  // large rigid rotation
  const Vec3 c(3.0, -4.0, 1.0);
  auto sr = s;
  for (auto& n : sr) {
    n.position = q * n.position + c;
    n.rotation = q * n.rotation;
  }
  EXPECT_NEAR(e.strainEnergy(sr), e.strainEnergy(s), 1e-13);
  const auto a = e.strains(s);
  const auto b = e.strains(sr);
  for (std::size_t p = 0; p < a.size(); ++p) EXPECT_LT((a[p] - b[p]).norm(), 1e-13);
  // Spatial forces and moments rotate with the body.
  typename TypeParam::VecE f;
  typename TypeParam::VecE fr;
  e.internalForces(s, f);
  e.internalForces(sr, fr);
  for (int i = 0; i < 2 * N; ++i) {
    EXPECT_LT((fr.template segment<3>(3 * i) - q * f.template segment<3>(3 * i)).norm(), 1e-12);
  }
  // A rigid motion of the reference itself produces no strain at all.
  auto rr = ref;
  for (auto& n : rr) {
    n.position = q * n.position + c;
    n.rotation = q * n.rotation;
  }
  EXPECT_LT(e.strainEnergy(rr), 1e-26);
}

TYPED_TEST(BeamElementTyped, MassMatrixGivesRigidBodyKineticEnergy) {
  constexpr int N = TypeParam::kNodes;
  std::array<NodeState, N> ref;
  for (int i = 0; i < N; ++i) ref[i].position = Vec3(2.0 * i / (N - 1), 0.0, 0.0);
  BeamSection sec = coupledSection();
  sec.mass = diagonalSection(1, 1, 1, 1, 1, 1, 3.0, 0.2, 0.1).mass;
  const TypeParam e(std::array<int, N>{}, sec, ref);
  typename TypeParam::MatE m;
  e.massMatrix(ref, m);
  EXPECT_LT((m - m.transpose()).norm(), 1e-14);
  typename TypeParam::VecE v = TypeParam::VecE::Zero();
  for (int i = 0; i < N; ++i) v.template segment<3>(6 * i) = Vec3(1.0, 2.0, -1.0);
  EXPECT_NEAR(v.dot(m * v), 3.0 * 2.0 * 6.0, 1e-12);  // m L |v|^2
  // Spin about the beam axis: polar inertia (0.3) times L.
  v.setZero();
  for (int i = 0; i < N; ++i) v(6 * i + 3) = 1.0;
  EXPECT_NEAR(v.dot(m * v), 0.3 * 2.0, 1e-12);
}

// The dynamic residual's fused two-node path (internalAndInertialForces: operators of the local
// rotation applied from scalar coefficients) against the separate internal and inertial forces of
// the general path, at deformed states on both sides of the series switch (element rotations
// from ~1e-3 to ~2 rad), with a coupled stiffness, a centre-of-mass offset, full inertia, gravity
// and random velocities and accelerations.
TEST(BeamElement2, FusedResidualMatchesInternalPlusInertialForces) {
  BeamSection section = coupledSection();
  const double m = 2.0;
  const Vec3 xi(0.0, 0.03, -0.02);
  Mat3 j0;
  j0 << 0.3, 0.01, -0.02, 0.01, 0.1, 0.005, -0.02, 0.005, 0.2;
  section.mass.setZero();
  section.mass.topLeftCorner<3, 3>() = m * Mat3::Identity();
  section.mass.topRightCorner<3, 3>() = -m * skew(xi);
  section.mass.bottomLeftCorner<3, 3>() = m * skew(xi);
  section.mass.bottomRightCorner<3, 3>() = j0;
  const auto ref = curvedReference<2>();
  const Beam2 e(std::array<int, 2>{}, section, ref);
  const Vec3 gravity(0.3, -9.81, 1.2);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  double worstInternal = 0.0;
  for (const double amp : {1e-3, 0.05, 0.3, 0.8, 1.0}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const auto st = perturb<2>(ref, amp, seed);
      Beam2::NodeVectors vel;
      Beam2::NodeVectors acc;
      for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < 6; ++k) {
          vel[static_cast<std::size_t>(i)](k) = 3.0 * u(gen);
          acc[static_cast<std::size_t>(i)](k) = 20.0 * u(gen);
        }
      }
      Beam2::VecE fInt;
      Beam2::VecE fIne;
      e.internalForces(st, fInt);
      const double kinetic = e.inertialForces(st, vel, acc, gravity, 0.0, 0.0, fIne, nullptr);
      Beam2::VecE f;
      Beam2::VecE fInternal;
      const double fusedKinetic = e.internalAndInertialForces(st, vel, acc, gravity, f, fInternal);
      const Beam2::VecE expected = fInt + fIne;
      worst = std::max(worst, (f - expected).norm() / expected.norm());
      worstInternal = std::max(worstInternal, (fInternal - fInt).norm() / std::max(fInt.norm(), 1e-300));
      EXPECT_NEAR(fusedKinetic, kinetic, 1e-13 * kinetic);
    }
  }
  std::printf("  fused two-node residual: largest relative difference %.2e (internal part %.2e)\n", worst,
              worstInternal);
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worstInternal, 1e-12);
}

}  // namespace
}  // namespace swashplate::structure
