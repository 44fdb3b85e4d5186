// Kernel unit tests: edge cases of the SoA kernels (the analytic checks are in ValidationKernel).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "solvers/aero/vlm/biot_savart.hpp"

namespace swashplate::vlm {
namespace {

SegmentSoA randomSegments(std::size_t n, std::mt19937& rng, double core2) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SegmentSoA s;
  for (std::size_t k = 0; k < n; ++k) {
    const double a[3] = {u(rng), u(rng), u(rng)};
    const double b[3] = {u(rng), u(rng), u(rng)};
    s.push(a, b, u(rng), core2);
  }
  return s;
}

PointSoA randomPoints(std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  PointSoA p;
  for (std::size_t k = 0; k < n; ++k) p.push(u(rng), u(rng), u(rng));
  return p;
}

TEST(BiotSavart, SimdHandlesEveryTailLengthAndThreadCount) {
  std::mt19937 rng(7);
  const SegmentSoA s = randomSegments(37, rng, 1e-3);
  for (std::size_t nt : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{4}, std::size_t{5},
                         std::size_t{11}}) {
    const PointSoA p = randomPoints(nt, rng);
    PointSoA ref, one, two;
    inducedVelocityScalar(s, p, CoreModel::kVatistas, ref);
    inducedVelocitySimd(s, p, CoreModel::kVatistas, one, 1);
    inducedVelocitySimd(s, p, CoreModel::kVatistas, two, 2);
    ASSERT_EQ(one.size(), nt);
    for (std::size_t i = 0; i < nt; ++i) {
      const double scale = std::hypot(ref.x[i], ref.y[i], ref.z[i]);
      // Tolerance 1e-12 relative: only the rounding of fma and operation order differ.
      EXPECT_NEAR(one.x[i], ref.x[i], 1e-12 * scale);
      EXPECT_NEAR(one.z[i], ref.z[i], 1e-12 * scale);
      EXPECT_EQ(one.x[i], two.x[i]);  // threads split targets, never a sum
      EXPECT_EQ(one.y[i], two.y[i]);
    }
  }
}

TEST(BiotSavart, DegenerateGeometryGivesZeroNotNaN) {
  // Zero-length segment, target on an end point, target on the segment line, singular core.
  SegmentSoA s;
  const double a[3] = {0.0, 0.0, 0.0};
  const double b[3] = {1.0, 0.0, 0.0};
  s.push(a, a, 1.0, 0.0);
  s.push(a, b, 1.0, 0.0);
  PointSoA p;
  p.push(0.0, 0.0, 0.0);
  p.push(1.0, 0.0, 0.0);
  p.push(0.5, 0.0, 0.0);
  p.push(3.0, 0.0, 0.0);
  p.push(-2.0, 0.0, 0.0);
  for (CoreModel m : {CoreModel::kVatistas}) {
    PointSoA u1, u2;
    inducedVelocityScalar(s, p, m, u1);
    inducedVelocitySimd(s, p, m, u2);
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(u1.x[i], 0.0);
      EXPECT_EQ(u2.y[i], 0.0);
      EXPECT_EQ(u2.z[i], 0.0);
    }
  }
}

TEST(BiotSavart, LambOseenMatchesSingularFarFromTheCore) {
  const double a[3] = {0.0, 0.0, 0.0};
  const double b[3] = {0.0, 0.0, 1.0};
  const double p[3] = {0.7, 0.2, 0.4};
  double v0[3], v1[3], v2[3];
  segmentVelocity(p, a, b, 2.0, 0.0, CoreModel::kVatistas, v0);
  segmentVelocity(p, a, b, 2.0, 1e-4, CoreModel::kLambOseen, v1);  // h^2/rc^2 = 5300: exp negligible
  segmentVelocity(p, a, b, 2.0, 1e-4, CoreModel::kVatistas, v2);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(v1[c], v0[c], 1e-14);
    EXPECT_NEAR(v2[c], v0[c], 1e-7);  // Vatistas: relative 0.5 (rc/h)^4 = 2e-8
  }
}

// The core acts on the distance to the segment, not to its infinite line. Targets past the end,
// 0.01 off the line (a fifth of the core radius 0.05): the regularized velocity is the singular one
// to the Vatistas factor 1/sqrt(1 + (rc/d)^4) of the distance d to the end point (a line-distance
// core would scale it by 1/sqrt(1 + (rc/0.01)^4) = 0.04). Inside the span: the closed form
// Gamma/(4 pi h) (cos t1 - cos t2) h^2/sqrt(h^4 + rc^4). AVX2 and scalar agree everywhere.
TEST(BiotSavart, CoreActsOnTheDistanceToTheSegmentNotItsLine) {
  const double a[3] = {0.0, 0.0, 0.0};
  const double b[3] = {1.0, 0.0, 0.0};
  const double gamma = 2.0, rc = 0.05, h = 0.01;
  SegmentSoA s;
  s.push(a, b, gamma, rc * rc);
  PointSoA p;
  for (double x : {1.2, 1.5, 2.0, 3.0, -0.3, -1.0}) p.push(x, h, 0.0);
  for (double x : {0.1, 0.5, 0.9}) p.push(x, h, 0.0);
  PointSoA scalar, simd;
  inducedVelocityScalar(s, p, CoreModel::kVatistas, scalar);
  inducedVelocitySimd(s, p, CoreModel::kVatistas, simd, 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double q[3] = {p.x[i], p.y[i], p.z[i]};
    double singular[3], lamb[3];
    segmentVelocity(q, a, b, gamma, 0.0, CoreModel::kVatistas, singular);
    segmentVelocity(q, a, b, gamma, rc * rc, CoreModel::kLambOseen, lamb);
    const double x = q[0];
    double expect = 0.0;
    if (x > 1.0 || x < 0.0) {
      const double d = x > 1.0 ? std::hypot(x - 1.0, h) : std::hypot(x, h);
      expect = singular[2] / std::sqrt(1.0 + std::pow(rc / d, 4));
      // Lamb-Oseen: (1 - exp(-d^2/rc^2)) of the singular value.
      EXPECT_NEAR(lamb[2], singular[2] * -std::expm1(-d * d / (rc * rc)), 1e-12 * std::abs(singular[2])) << x;
    } else {
      const double c1 = x / std::hypot(x, h), c2 = (x - 1.0) / std::hypot(x - 1.0, h);
      expect = gamma / (4.0 * std::numbers::pi * h) * (c1 - c2) * h * h / std::sqrt(std::pow(h, 4) + std::pow(rc, 4));
      EXPECT_NEAR(lamb[2], singular[2] * -std::expm1(-h * h / (rc * rc)), 1e-12 * std::abs(singular[2])) << x;
    }
    // Tolerance 1e-12 relative: round-off of the closed forms.
    EXPECT_NEAR(scalar.z[i], expect, 1e-12 * std::abs(expect)) << x;
    EXPECT_NEAR(simd.z[i], expect, 1e-12 * std::abs(expect)) << x;
    EXPECT_EQ(scalar.x[i], 0.0);
  }
}

// Exactly on the line's extension (collinear segments of a straight filament) the velocity is 0,
// not the 0/0 of r0.(r1/|r1| - r2/|r2|) / |r1 x r2|^2, whatever the core.
TEST(BiotSavart, TargetsOnTheLineExtensionGetZero) {
  SegmentSoA s;
  const double a[3] = {0.1, 0.2, 0.3};
  const double b[3] = {0.4, 0.6, 0.9};
  s.push(a, b, 1.0, 1e-3);
  PointSoA p;
  for (double t : {-3.0, -1.0, 1.5, 2.0, 7.0}) p.push(a[0] + t * 0.3, a[1] + t * 0.4, a[2] + t * 0.6);
  for (CoreModel m : {CoreModel::kVatistas, CoreModel::kLambOseen}) {
    PointSoA u1, u2;
    inducedVelocityScalar(s, p, m, u1);
    inducedVelocitySimd(s, p, m, u2, 1);
    for (std::size_t i = 0; i < p.size(); ++i) {
      // |r1 x r2| is round-off (1e-16 of |r1| |r2|) there: the velocity is that small, not 0/0.
      EXPECT_LT(std::hypot(u1.x[i], u1.y[i], u1.z[i]), 1e-12);
      EXPECT_LT(std::hypot(u2.x[i], u2.y[i], u2.z[i]), 1e-12);
    }
  }
}

TEST(BiotSavart, DirectEvaluatorIsTheSimdKernel) {
  std::mt19937 rng(3);
  const SegmentSoA s = randomSegments(9, rng, 0.01);
  const PointSoA p = randomPoints(6, rng);
  PointSoA u1, u2;
  DirectEvaluator(1).evaluate(s, p, CoreModel::kLambOseen, u1);
  inducedVelocitySimd(s, p, CoreModel::kLambOseen, u2, 1);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(u1.x[i], u2.x[i]);
}

}  // namespace
}  // namespace swashplate::vlm
