// Tree code against direct summation: random and helical (wake-like) segment sets, the theta -> 0
// limit, the sampled error check, option validation, and the solver driven by the tree. The
// 2e4-element wake at the default theta is the validation test vlm_tree_error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "solvers/aero/vlm/biot_savart.hpp"
#include "solvers/aero/vlm/tests/test_wakes.hpp"
#include "solvers/aero/vlm/tree_evaluator.hpp"

namespace swashplate::vlm {
namespace {

using testing::helicalWake;

// Max |u - v| over all points relative to the largest |v|.
double maxRelError(const PointSoA& u, const PointSoA& v) {
  double e2 = 0.0, s2 = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double dx = u.x[i] - v.x[i], dy = u.y[i] - v.y[i], dz = u.z[i] - v.z[i];
    e2 = std::max(e2, dx * dx + dy * dy + dz * dz);
    s2 = std::max(s2, v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]);
  }
  return std::sqrt(e2 / s2);
}

void randomSegments(std::size_t n, double core, SegmentSoA& s, PointSoA& p) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  s.clear();
  p.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const double a[3] = {u(rng), u(rng), u(rng)};
    const double b[3] = {a[0] + 0.05 * u(rng), a[1] + 0.05 * u(rng), a[2] + 0.05 * u(rng)};
    s.push(a, b, u(rng), core * core);
  }
  for (std::size_t i = 0; i < n / 2; ++i) p.push(u(rng), u(rng), u(rng));
}

TEST(TreeEvaluator, RandomSegmentsMatchDirectSummationAndConvergeWithTheta) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  randomSegments(6000, 0.002, s, p);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  double previous = 0.0;
  for (double theta : {0.6, 0.3, 0.15}) {
    TreeOptions o;
    o.min_targets = 0;  // the tree even for few targets
    o.theta = theta;
    TreeEvaluator t(o);
    t.evaluate(s, p, CoreModel::kVatistas, tree);
    const double e = maxRelError(tree, direct);
    // The octupole expansion's error is of order theta^4 of each accepted cell's contribution, and
    // the cells' contributions are far below the largest speed; 0.1 theta^3 leaves room for the
    // core guard's share (tiny cores here).
    EXPECT_LT(e, 0.1 * theta * theta * theta) << "theta " << theta;
    EXPECT_GT(t.lastFarInteractions(), 0.0) << "theta " << theta;
    // Halving theta cuts the error by about 16 (fourth order); 3 allows for the discrete cell sizes.
    if (previous > 0.0) {
      EXPECT_LT(e, previous / 3.0) << "theta " << theta;
    }
    previous = e;
  }
}

TEST(TreeEvaluator, HelicalWakeMatchesDirectSummationForBothCoreModels) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  helicalWake(3, 10, 120, 5.0 * std::numbers::pi / 180.0, 0.01, s, p);
  for (CoreModel m : {CoreModel::kVatistas, CoreModel::kLambOseen}) {
    inducedVelocitySimd(s, p, m, direct);
    TreeEvaluator t;
    t.evaluate(s, p, m, tree);
    // The default theta's target: 1e-4 of the largest induced speed.
    EXPECT_LT(maxRelError(tree, direct), 1e-4);
    EXPECT_GT(t.lastFarInteractions(), 0.0);
  }
}

TEST(TreeEvaluator, ThetaToZeroGivesTheDirectSumToRoundOff) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  helicalWake(2, 6, 60, 0.1, 0.02, s, p);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  TreeOptions o;
  o.min_targets = 0;  // the tree even for few targets
  o.theta = 1e-9;
  o.leaf_segments = 4;
  o.single_precision = false;  // the near field in double
  TreeEvaluator t(o);
  t.evaluate(s, p, CoreModel::kVatistas, tree);
  EXPECT_EQ(t.lastFarInteractions(), 0.0);
  EXPECT_DOUBLE_EQ(t.lastNearInteractions(), static_cast<double>(s.size() * p.size()));
  // Only the order of the sum differs: round-off of ~1e-16 per term, times a few thousand terms.
  EXPECT_LT(maxRelError(tree, direct), 1e-12);
  // The single-precision near field (the default): float round-off, ~6e-8 per term relative to
  // the term, a few thousand terms summed in float in runs of 16 then in double. The targets are
  // the wake's nodes, so every one sits on the end points of its own segments (zero distance).
  o.single_precision = true;
  TreeEvaluator f(o);
  f.evaluate(s, p, CoreModel::kVatistas, tree);
  EXPECT_EQ(f.lastFarInteractions(), 0.0);
  const double e = maxRelError(tree, direct);
  std::printf("near field only, single precision: max rel error %.3g\n", e);
  EXPECT_GT(e, 0.0);  // it did run in single precision
  EXPECT_LT(e, 2e-6);
  for (std::size_t i = 0; i < tree.size(); ++i) {
    ASSERT_TRUE(std::isfinite(tree.x[i]) && std::isfinite(tree.y[i]) && std::isfinite(tree.z[i])) << i;
  }
}

TEST(TreeEvaluator, SampledCheckReportsTheErrorAgainstDirectSummation) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  randomSegments(3000, 0.002, s, p);
  TreeOptions o;
  o.min_targets = 0;  // the tree even for few targets
  o.theta = 0.6;
  o.check_samples = static_cast<int>(p.size());  // every target: the check must equal the truth
  TreeEvaluator t(o);
  t.evaluate(s, p, CoreModel::kVatistas, tree);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  const TreeErrorCheck& c = t.lastCheck();
  EXPECT_EQ(c.samples, p.size());
  EXPECT_GT(c.max_rel_error, 0.0);
  EXPECT_NEAR(c.max_rel_error, maxRelError(tree, direct), 1e-3 * c.max_rel_error);
  // A sample of 50 sees at most the full error.
  const TreeErrorCheck few = checkAgainstDirect(s, p, CoreModel::kVatistas, tree, 50);
  EXPECT_EQ(few.samples, 50U);
  EXPECT_LE(few.max_abs_error, c.max_abs_error * (1.0 + 1e-12));
}

TEST(TreeEvaluator, FarFieldOfOneSegmentIsItsMultipoleExpansion) {
  // A single segment seen from far away: the far field is the exact expansion up to (L/r)^4.
  SegmentSoA s;
  const double a[3] = {0.0, 0.0, 0.0}, b[3] = {0.3, 0.1, -0.2};
  for (int k = 0; k < 40; ++k) s.push(a, b, 1.0 + 0.01 * k, 1e-6);  // 40 copies: forces a far cell
  PointSoA p, direct, tree;
  p.push(4.0, -3.0, 2.5);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  TreeOptions o;
  o.min_targets = 0;  // the tree even for few targets
  o.leaf_segments = 8;
  TreeEvaluator t(o);
  t.evaluate(s, p, CoreModel::kVatistas, tree);
  EXPECT_GT(t.lastFarInteractions(), 0.0);
  // (L/2 / r)^3 with L = 0.37, r = 5.6 bounds even a quadrupole expansion: 4e-5; the Vatistas core
  // (rc = 1e-3) adds about rc/r = 2e-4 of it at most, near the segment's line only.
  EXPECT_LT(maxRelError(tree, direct), 4e-5);
}

TEST(TreeEvaluator, RejectsBadOptionsNamingTheField) {
  auto message = [](TreeOptions o) {
    try {
      TreeEvaluator t(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TreeOptions o;
  o.theta = 1.2;
  EXPECT_NE(message(o).find("theta"), std::string::npos);
  o = {};
  o.theta = std::nan("");
  EXPECT_NE(message(o).find("theta"), std::string::npos);
  o = {};
  o.core_guard = 0.5;
  EXPECT_NE(message(o).find("core_guard"), std::string::npos);
  o = {};
  o.leaf_segments = 0;
  EXPECT_NE(message(o).find("leaf_segments"), std::string::npos);
  o = {};
  o.check_samples = -1;
  EXPECT_NE(message(o).find("check_samples"), std::string::npos);
  o = {};
  o.min_targets = -1;
  EXPECT_NE(message(o).find("min_targets"), std::string::npos);
}

TEST(TreeEvaluator, EmptyInputsGiveZeroVelocities) {
  SegmentSoA s;
  PointSoA p, out;
  p.push(1.0, 2.0, 3.0);
  TreeEvaluator t;
  t.evaluate(s, p, CoreModel::kVatistas, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out.x[0], 0.0);
  EXPECT_EQ(out.z[0], 0.0);
}

// The far field (singular multipoles) against the regularized direct sum as a function of the
// core guard, for targets on the filament (its nodes, next to the line extensions of the
// neighbouring segments) and off it (10 core radii out). A tip-vortex-like helix, 5 degree
// segments, core 0.05 m, leaves of 8: the guard does not set the error, the opening criterion does
// (theta^4). Then the rotor wake, where it did: with the core on the distance to the segment's
// line (before 2026-12-13) its nodes saw 3.3e-4 at a guard of 4 and theta 0.3 (5.6e-5 at 40);
// with the core on the distance to the segment 8.3e-5 (measured with /tmp sweeps of both kernels,
// docs/PERFORMANCE.md).
TEST(TreeEvaluator, FarFieldMatchesTheRegularizedSumWhateverTheGuard) {
  SegmentSoA s;
  PointSoA on, off;
  const double radius = 4.9, pitch = 0.8, rc = 0.05, dpsi = 5.0 * std::numbers::pi / 180.0;
  auto helix = [&](int k, double dr, double* q) {
    const double psi = k * dpsi;
    q[0] = (radius + dr) * std::cos(psi);
    q[1] = (radius + dr) * std::sin(psi);
    q[2] = -pitch * psi;
  };
  for (int k = 0; k < 72 * 6; ++k) {
    double a[3], b[3], q[3];
    helix(k, 0.0, a);
    helix(k + 1, 0.0, b);
    s.push(a, b, 10.0, rc * rc);
    on.push(a[0], a[1], a[2]);
    helix(k, 10.0 * rc, q);
    off.push(q[0], q[1], q[2]);
  }
  for (const PointSoA* p : {&on, &off}) {
    PointSoA direct, tree;
    inducedVelocitySimd(s, *p, CoreModel::kVatistas, direct);
    for (double guard : {2.0, 4.0, 10.0, 40.0}) {
      TreeOptions o;
      o.min_targets = 0;  // the tree even for few targets
      o.core_guard = guard;
      o.theta = 0.2;  // a lone strong filament: theta 0.3 leaves 2.8e-4 (truncation, any guard)
      o.leaf_segments = 8;
      o.leaf_targets = 8;
      TreeEvaluator t(o);
      t.evaluate(s, *p, CoreModel::kVatistas, tree);
      const double e = maxRelError(tree, direct);
      std::printf("helix, %s, guard %.0f: max rel error %.3g\n", p == &on ? "nodes" : "off", guard, e);
      EXPECT_GT(t.lastFarInteractions(), 0.0);
      // 1e-4 of the largest speed, the bound, at every guard.
      EXPECT_LT(e, 1e-4) << (p == &on ? "nodes" : "off the filament") << ", guard " << guard;
    }
  }
  // The rotor wake of vlm_bench's reference rotor size (1.3e4 segments): guard 4 meets the bound.
  SegmentSoA w;
  PointSoA nodes, direct, tree;
  helicalWake(3, 14, 145, dpsi, 0.005, w, nodes);
  inducedVelocitySimd(w, nodes, CoreModel::kVatistas, direct);
  TreeOptions o;
  o.core_guard = 4.0;
  TreeEvaluator t(o);
  t.evaluate(w, nodes, CoreModel::kVatistas, tree);
  EXPECT_LT(maxRelError(tree, direct), 1e-4);
}

// The single-precision near field on a helix filament (core 0.05 m), targets on its nodes, every
// segment near (theta ~ 0), groups of 1, 8 and 64 targets, against the double near field. Each
// node is an end point of two segments: unless the float end points are rounded like the targets,
// the node sits ~1e-7 m off them, inside their cores, which gave 2.6e-5 (groups of 8) and 1.5e-4
// (groups of 64) of the largest speed. With both end points stored: 1.4e-7, 3.4e-7, 1.8e-6.
TEST(TreeEvaluator, SinglePrecisionNearFieldKeepsNodesOnTheirSegments) {
  SegmentSoA s;
  PointSoA on;
  const double radius = 4.9, pitch = 0.8, rc = 0.05, dpsi = 5.0 * std::numbers::pi / 180.0;
  for (int k = 0; k < 72 * 6; ++k) {
    const double a[3] = {radius * std::cos(k * dpsi), radius * std::sin(k * dpsi), -pitch * k * dpsi};
    const double b[3] = {radius * std::cos((k + 1) * dpsi), radius * std::sin((k + 1) * dpsi), -pitch * (k + 1) * dpsi};
    s.push(a, b, 10.0, rc * rc);
    on.push(a[0], a[1], a[2]);
  }
  for (int group : {1, 8, 64}) {
    TreeOptions o;
    o.min_targets = 0;
    o.theta = 1e-9;
    o.leaf_segments = 8;
    o.leaf_targets = group;
    o.single_precision = false;
    PointSoA exact, single;
    TreeEvaluator(o).evaluate(s, on, CoreModel::kVatistas, exact);
    o.single_precision = true;
    TreeEvaluator(o).evaluate(s, on, CoreModel::kVatistas, single);
    const double e = maxRelError(single, exact);
    std::printf("helix nodes, groups of %d: single against double near field %.3g\n", group, e);
    EXPECT_GT(e, 0.0);
    EXPECT_LT(e, 5e-6) << "groups of " << group;
  }
}

// Inputs outside the single-precision range (here a wake 2e4 m from the origin; floatRangeSafe in
// tree_evaluator.cpp) run both kernels in double, the far field in its scalar form: the result is
// finite and within the error bound, as at the origin.
TEST(TreeEvaluator, FarFromTheOriginStaysFiniteAndWithinTheBound) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  helicalWake(3, 6, 60, 0.1, 0.005, s, p);
  for (auto* v : {&s.x1, &s.x2}) {
    for (double& x : *v) x += 2e4;
  }
  for (double& x : p.x) x += 2e4;
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  TreeOptions o;
  o.min_targets = 0;
  TreeEvaluator t(o);
  t.evaluate(s, p, CoreModel::kVatistas, tree);
  EXPECT_GT(t.lastFarInteractions(), 0.0);
  for (std::size_t i = 0; i < tree.size(); ++i) {
    ASSERT_TRUE(std::isfinite(tree.x[i]) && std::isfinite(tree.y[i]) && std::isfinite(tree.z[i])) << i;
  }
  EXPECT_LT(maxRelError(tree, direct), 1e-4);
}

// Validation (ctest vlm_tree_error): a 2e4-element rotor wake at the default theta, every wake node
// against direct summation: max error below 1e-4 of the largest induced speed (issue 5's target).
TEST(ValidationTreeError, TwentyThousandElementWakeAtTheDefaultTheta) {
  SegmentSoA s;
  PointSoA p, direct, tree;
  helicalWake(3, 14, 230, 5.0 * std::numbers::pi / 180.0, 0.005, s, p);
  ASSERT_GE(s.size(), 19900U);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct);
  TreeOptions o;
  o.check_samples = 500;
  TreeEvaluator t(o);
  t.evaluate(s, p, CoreModel::kVatistas, tree);
  const double e = maxRelError(tree, direct);
  std::printf("tree: %zu segments, %zu targets, theta %.2f: max rel error %.3g, sampled check %.3g, "
              "near %.3g far %.3g of %.3g direct interactions\n",
              s.size(), p.size(), o.theta, e, t.lastCheck().max_rel_error, t.lastNearInteractions(),
              t.lastFarInteractions(), static_cast<double>(s.size() * p.size()));
  EXPECT_LT(e, 1e-4);
  EXPECT_LE(t.lastCheck().max_rel_error, e * (1.0 + 1e-9));
}

}  // namespace
}  // namespace swashplate::vlm
