// Physics acceptance tests (registered as structure_* ctest tests with LABELS validation).
#include "solvers/structure/modal_analysis.hpp"
#include "solvers/structure/static_solver.hpp"

#include "solvers/structure/tests/beam_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace swashplate::structure {
namespace {

using testing::makeCantilever;
constexpr double kPi = std::numbers::pi;

// Roll-up: cantilever (EI = L = 1) under a tip moment about z ramped to M = 2 pi EI / L.
// Continuum solution: circle of curvature t = M L / EI, tip at u = L(sin t / t - 1),
// v = L(1 - cos t)/t. Shear and axial stiffness are finite but the resultant force is zero, so
// only bending participates.
void rollUp(int nodesPerElement, double intermediateTolerance) {
  const double length = 1.0;
  const double ei = 1.0;
  auto c = makeCantilever(10, nodesPerElement, length, diagonalSection(1e4, 1e4, 1e4, 1.0, ei, ei));
  const double m = 2.0 * kPi * ei / length;
  c.model.addPointLoad({c.tip, Vec3::Zero(), Vec3(0.0, 0.0, m), false});
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 8;
  StaticSolver solver(c.model, opt);
  double worst = 0.0;
  int checked = 0;
  const StaticResult r = solver.solve(1.0, [&](double lambda, const StructuralModel& model) {
    const double t = lambda * m * length / ei;
    const Vec3 tip = model.state()[static_cast<std::size_t>(c.tip)].position;
    const double u = tip.x() - length;
    const double v = tip.y();
    const double ue = length * (std::sin(t) / t - 1.0);
    const double ve = length * (1.0 - std::cos(t)) / t;
    const double err = std::hypot(u - ue, v - ve) / length;
    worst = std::max(worst, err);
    ++checked;
    std::printf("  [%d-node] t = %6.4f  u = %+.6f (exact %+.6f)  v = %+.6f (exact %+.6f)  |err|/L = %.2e\n",
                nodesPerElement, t, u, ue, v, ve, err);
    EXPECT_LT(err, intermediateTolerance) << "t = " << t;
    EXPECT_NEAR(tip.z(), 0.0, 1e-12);
  });
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(checked, 8);
  const Vec3 tip = c.model.state()[static_cast<std::size_t>(c.tip)].position;
  const double closure = tip.norm() / length;
  std::printf("  [%d-node] closure |x_tip - x_root|/L = %.3e, worst intermediate error %.3e, Newton "
              "iterations %d over %zu steps\n",
              nodesPerElement, closure, worst, r.totalIterations, r.steps.size());
  EXPECT_LT(closure, 1e-4);
  // The tip cross-section has turned by exactly 2 pi: its rotation is the identity again.
  EXPECT_LT((c.model.state()[static_cast<std::size_t>(c.tip)].rotation - Mat3::Identity()).norm(), 1e-8);
}

// Two-node elements with one-point integration reproduce the exact rotations but put the nodes on
// a polygon of exact chord length (measured worst tip error 3.0e-3 L at t ~ 5 pi/4): the full circle
// closes exactly. Three-node elements follow the arc (measured worst 3.5e-6 L).
TEST(ValidationRollup, TwoNodeElements) { rollUp(2, 5e-3); }
TEST(ValidationRollup, ThreeNodeElements) { rollUp(3, 1e-5); }

// Small-deflection cantilever, 10 three-node elements, tip force P along y. Shear is FINITE
// (GA = 100 EI / L^2) and the reference includes it: delta = P L^3 / (3 EI) + P L / GA.
TEST(ValidationCantilever, TipDeflectionWithShear) {
  const double length = 2.0;
  const double ei = 3.0;
  const double ga = 100.0 * ei / (length * length);
  const double p = 1e-5;
  auto c = makeCantilever(10, 3, length, diagonalSection(1e4 * ei / (length * length), ga, ga, ei, ei, ei));
  c.model.addPointLoad({c.tip, Vec3(0.0, p, 0.0), Vec3::Zero(), false});
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 1;
  StaticSolver solver(c.model, opt);
  const StaticResult r = solver.solve();
  ASSERT_TRUE(r.converged) << r.failure;
  const double delta = c.model.state()[static_cast<std::size_t>(c.tip)].position.y();
  const double exact = p * length * length * length / (3.0 * ei) + p * length / ga;
  const double rel = std::abs(delta - exact) / exact;
  std::printf("  tip deflection %.8e, reference %.8e (bending %.4e + shear %.4e), rel. error %.2e, "
              "%d iterations\n",
              delta, exact, p * length * length * length / (3.0 * ei), p * length / ga, rel,
              r.totalIterations);
  EXPECT_LT(rel, 1e-3);
}

// Uniform cantilever, m = EI = L = 1, shear and axial nearly rigid, tiny rotary inertia:
// Euler-Bernoulli frequencies (beta L)^2 sqrt(EI / (m L^4)). Flap (z) bending uses EI2 = 1; the
// in-plane EI3 = 4 keeps the y and z families apart (equal EI would make every pair degenerate and
// the eigenvectors arbitrary mixtures of y and z).
BeamSection modalSection() { return diagonalSection(1e6, 1e6, 1e6, 1.0, 1.0, 4.0, 1.0, 1e-6, 1e-6); }

// Flap (z) modes: those whose translational motion is dominantly along z.
std::vector<double> flapFrequencies(const StructuralModel& model, const ModalResult& modal) {
  std::vector<double> out;
  for (int k = 0; k < modal.frequencies.size(); ++k) {
    double z = 0.0;
    double all = 0.0;
    for (int n = 0; n < model.nodeCount(); ++n) {
      const int d = model.dof(n, 0);
      if (d < 0) continue;
      const Vec3 t = modal.modes.col(k).segment<3>(d);
      z += t.z() * t.z();
      all += t.squaredNorm();
    }
    if (all > 0.0 && z > 0.9 * all) out.push_back(modal.frequencies(k));
  }
  return out;
}

TEST(ValidationModal, CantileverBendingFrequencies) {
  auto c = makeCantilever(10, 3, 1.0, modalSection());
  c.model.finalize();
  const ModalResult modal = modalAnalysis(c.model);
  const auto flap = flapFrequencies(c.model, modal);
  ASSERT_GE(flap.size(), 3u);
  const double betaL[3] = {1.8751040687, 4.6940911330, 7.8547574382};
  for (int k = 0; k < 3; ++k) {
    const double ref = betaL[k] * betaL[k];
    const double rel = std::abs(flap[static_cast<std::size_t>(k)] - ref) / ref;
    std::printf("  bending mode %d: %.5f vs %.5f, rel. error %.2e\n", k + 1, flap[static_cast<std::size_t>(k)], ref, rel);
    EXPECT_LT(rel, 5e-3);
  }
}

// Rotating cantilever (hub radius 0), rotation about z, flap along z: centrifugal stiffening from
// the static equilibrium under steady rotation, then modes in the rotating frame (Coriolis does
// not couple flap of a straight untwisted beam). lambda = Omega sqrt(m L^4 / EI).
TEST(ValidationRotating, CentrifugalStiffeningOfFirstFlapMode) {
  const double lambdas[4] = {0.0, 4.0, 8.0, 12.0};
  const double reference[4] = {3.5160, 5.5850, 9.2568, 13.1702};
  for (int k = 0; k < 4; ++k) {
    auto c = makeCantilever(10, 3, 1.0, modalSection());
    c.model.setFrameAngularVelocity(Vec3(0.0, 0.0, lambdas[k]));
    c.model.finalize();
    StaticSolverOptions opt;
    opt.loadSteps = 2;
    StaticSolver solver(c.model, opt);
    const StaticResult r = solver.solve();
    ASSERT_TRUE(r.converged) << r.failure;
    const ModalResult modal = modalAnalysis(c.model, 1.0);
    const auto flap = flapFrequencies(c.model, modal);
    ASSERT_FALSE(flap.empty());
    const double rel = std::abs(flap[0] - reference[k]) / reference[k];
    std::printf("  lambda = %4.1f: first flap %.5f vs %.4f, rel. error %.2e (%d Newton iterations)\n",
                lambdas[k], flap[0], reference[k], rel, r.totalIterations);
    EXPECT_LT(rel, 5e-3);
  }
}

// Euler buckling of a cantilever under a dead (non-follower) compressive tip load:
// P_cr = pi^2 EI / (4 L^2) = 2.4674 EI / L^2 about the weak axis (EI2: deflection along z).
// Shear and axial stiffness are finite but 1e6 EI / L^2: the Timoshenko (Engesser) correction
// P_e / (1 + P_e / GA) is 2.5e-6 relative. The load is P0 = EI / L^2, so the critical load factor
// is 2.4674; the solver brackets it in [0.5, 5] and must land within 1%.
void eulerBuckling(int elements, int nodesPerElement) {
  const double length = 2.0;
  const double ei = 3.0;
  const double stiff = 1e6 * ei / (length * length);
  auto c = makeCantilever(elements, nodesPerElement, length, diagonalSection(stiff, stiff, stiff, ei, ei, 4.0 * ei));
  const double p0 = ei / (length * length);
  c.model.addPointLoad({c.tip, Vec3(-p0, 0.0, 0.0), Vec3::Zero(), false});
  c.model.finalize();
  BucklingOptions opt;
  opt.lowerLoadFactor = 0.5;
  opt.upperLoadFactor = 5.0;
  opt.staticSolver.loadSteps = 1;
  const BucklingResult r = bucklingLoadFactor(c.model, opt);
  ASSERT_TRUE(r.converged) << r.failure;
  const double exact = kPi * kPi / 4.0;
  const double rel = std::abs(r.loadFactor - exact) / exact;
  // The mode: bending about the weak axis, i.e. translation along z.
  double z = 0.0;
  double all = 0.0;
  for (int n = 0; n < c.model.nodeCount(); ++n) {
    const int d = c.model.dof(n, 0);
    if (d < 0) continue;
    const Vec3 t = r.mode.segment<3>(d);
    z += t.z() * t.z();
    all += t.squaredNorm();
  }
  std::printf("  %d x %d-node: critical load %.6f EI/L^2 (Euler %.6f), rel. error %.2e, %d evaluations, "
              "mode %.4f along z\n",
              elements, nodesPerElement, r.loadFactor, exact, rel, r.evaluations, z / all);
  EXPECT_LT(rel, 1e-2);
  EXPECT_GT(z, 0.99 * all);
}

TEST(ValidationBuckling, EulerCantileverThreeNode) { eulerBuckling(10, 3); }
TEST(ValidationBuckling, EulerCantileverTwoNode) { eulerBuckling(20, 2); }

// The root held by a clamp joint (Lagrange multipliers) instead of by elimination: the same critical
// load (the tangent projected on the null space of the constraint Jacobian), the mode over the free DOFs.
TEST(Buckling, ClampJointGivesTheEliminatedClampsLoad) {
  const BeamSection section = diagonalSection(1e6, 1e6, 1e6, 1.0, 1.0, 4.0);
  BucklingOptions opt;
  opt.upperLoadFactor = 4.0;
  double factor[2] = {0.0, 0.0};
  for (const bool joint : {false, true}) {
    auto c = makeCantilever(10, 3, 1.0, section, joint);
    c.model.addPointLoad({c.tip, Vec3(-1.0, 0.0, 0.0), Vec3::Zero(), false});
    c.model.finalize();
    EXPECT_EQ(c.model.multiplierCount(), joint ? 6 : 0);
    const BucklingResult r = bucklingLoadFactor(c.model, opt);
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_EQ(r.mode.size(), c.model.freeDofCount());
    factor[joint] = r.loadFactor;
  }
  EXPECT_NEAR(factor[1] / factor[0] - 1.0, 0.0, 1e-6) << factor[0] << " " << factor[1];
  EXPECT_NEAR(factor[1] / (kPi * kPi / 4) - 1.0, 0.0, 1e-2);
}

// Below the bracket's lower end nothing buckles: the solver says so instead of returning a number.
TEST(Buckling, ReportsWhenNoStabilityLossIsBracketed) {
  auto c = makeCantilever(5, 2, 1.0, diagonalSection(1e6, 1e6, 1e6, 1.0, 1.0, 1.0));
  c.model.addPointLoad({c.tip, Vec3(-1.0, 0.0, 0.0), Vec3::Zero(), false});
  c.model.finalize();
  BucklingOptions opt;
  opt.lowerLoadFactor = 0.1;
  opt.upperLoadFactor = 1.0;
  const BucklingResult r = bucklingLoadFactor(c.model, opt);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.failure.find("no stability loss bracketed"), std::string::npos) << r.failure;
}

}  // namespace
}  // namespace swashplate::structure
