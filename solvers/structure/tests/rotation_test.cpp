#include "solvers/structure/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace swashplate::structure {
namespace {

Vec3 randomAxis(std::mt19937& gen) {
  std::normal_distribution<double> d;
  return Vec3(d(gen), d(gen), d(gen)).normalized();
}

TEST(Rotation, SkewAndAxial) {
  const Vec3 a(0.3, -1.2, 2.0);
  const Vec3 b(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((axial(skew(a)) - a).norm(), 1e-15);
}

TEST(Rotation, ExpIsOrthogonalAndMatchesAngleAxis) {
  std::mt19937 gen(1);
  for (double phi : {0.0, 1e-12, 1e-6, 0.3, 0.49999, 0.5, 1.0, 2.5, 3.1}) {
    const Vec3 n = randomAxis(gen);
    const Mat3 r = expMap(phi * n);
    EXPECT_LT((r.transpose() * r - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    const Mat3 ref = Eigen::AngleAxisd(phi, n).toRotationMatrix();
    EXPECT_LT((r - ref).norm(), 1e-14) << "phi = " << phi;
  }
}

TEST(Rotation, LogInvertsExpIncludingNearZeroAndNearPi) {
  std::mt19937 gen(2);
  const double pi = std::numbers::pi;
  for (double phi : {0.0, 1e-14, 1e-9, 1e-7, 1e-5, 0.2, 0.5, 1.5, 3.0, pi - 1e-4, pi - 1e-8, pi - 1e-12}) {
    for (int k = 0; k < 5; ++k) {
      const Vec3 psi = phi * randomAxis(gen);
      const Vec3 back = logMap(expMap(psi));
      // Near pi the absolute error of the axis scales like eps/sin(phi/2) ~ eps: stay tight.
      EXPECT_LT((back - psi).norm(), 1e-13 * std::max(1.0, phi)) << "phi = " << phi;
    }
  }
  // Exactly pi: the sign of the axis is arbitrary, the rotation must be reproduced.
  const Vec3 n = Vec3(1.0, 2.0, -0.5).normalized();
  const Mat3 r = expMap(pi * n);
  const Vec3 psi = logMap(r);
  EXPECT_NEAR(psi.norm(), pi, 1e-12);
  EXPECT_LT((expMap(psi) - r).norm(), 1e-13);
}

TEST(Rotation, ExpOfLogReproducesRandomRotations) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(0.0, std::numbers::pi);
  for (int k = 0; k < 200; ++k) {
    const Mat3 r = expMap(u(gen) * randomAxis(gen)) * expMap(u(gen) * randomAxis(gen));
    EXPECT_LT((expMap(logMap(r)) - r).norm(), 1e-13);
    EXPECT_LE(logMap(r).norm(), std::numbers::pi + 1e-14);
  }
}

TEST(Rotation, TangentOperatorFromFiniteDifferencesOfExp) {
  // d(exp(psi)) exp(psi)^T = skew(T(psi) dpsi): check column by column with central differences.
  std::mt19937 gen(4);
  for (double phi : {0.0, 1e-7, 0.3, 0.5 - 1e-9, 0.5 + 1e-9, 1.7, 3.0}) {
    const Vec3 psi = phi * randomAxis(gen);
    const Mat3 t = tangentOperator(psi);
    const Mat3 r = expMap(psi);
    const double h = 1e-6;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e(c) = h;
      const Mat3 dr = (expMap(psi + e) - expMap(psi - e)) / (2.0 * h);
      const Vec3 col = axial(dr * r.transpose());
      EXPECT_LT((col - t.col(c)).norm(), 1e-9) << "phi = " << phi;
    }
    EXPECT_LT((tangentOperatorInverse(psi) * t - Mat3::Identity()).norm(), 1e-13) << "phi = " << phi;
    // Material form: T(psi)^T = T(-psi).
    EXPECT_LT((t.transpose() - tangentOperator(-psi)).norm(), 1e-15);
  }
}

TEST(Rotation, ScalarCoefficientsRebuildTheOperators) {
  // rotationCoefficients feeds the fused two-node beam residual: exp, T and T^-1 rebuilt from them
  // (formed and applied) equal the matrix functions, and the closed forms agree with the series
  // at the switch.
  std::mt19937 gen(9);
  for (double phi : {0.0, 1e-7, 0.02, 0.3, 0.5 - 1e-9, 0.5 + 1e-9, 1.7, 3.0}) {
    const Vec3 psi = phi * randomAxis(gen);
    const RotationCoefficients c = rotationCoefficients(phi);
    EXPECT_LT((rotationOperator(psi, c.sinc, c.a) - expMap(psi)).norm(), 4e-15) << "phi = " << phi;
    EXPECT_LT((rotationOperator(psi, c.a, c.b) - tangentOperator(psi)).norm(), 4e-15) << "phi = " << phi;
    EXPECT_LT((rotationOperator(psi, -0.5, c.g) - tangentOperatorInverse(psi)).norm(), 1e-14) << "phi = " << phi;
    const Vec3 v = randomAxis(gen);
    EXPECT_LT((applyRotationOperator(psi, c.a, c.b, v) - tangentOperator(psi) * v).norm(), 4e-15);
  }
  const RotationCoefficients below = rotationCoefficients(0.5 - 1e-12);
  const RotationCoefficients above = rotationCoefficients(0.5 + 1e-12);
  EXPECT_NEAR(below.sinc, above.sinc, 1e-12);
  EXPECT_NEAR(below.a, above.a, 1e-12);
  EXPECT_NEAR(below.b, above.b, 1e-12);
  EXPECT_NEAR(below.g, above.g, 1e-12);
}

TEST(Rotation, TangentOperatorDerivativeFromFiniteDifferences) {
  std::mt19937 gen(5);
  for (double phi : {0.0, 1e-6, 0.2, 0.4999, 0.5001, 2.0, 3.0}) {
    const Vec3 psi = phi * randomAxis(gen);
    const Vec3 a = randomAxis(gen);
    const double h = 1e-6;
    const Mat3 fd = (tangentOperator(psi + h * a) - tangentOperator(psi - h * a)) / (2.0 * h);
    EXPECT_LT((fd - tangentOperatorDerivative(psi, a)).norm(), 1e-9) << "phi = " << phi;
  }
}

TEST(Rotation, TangentOperatorJacobianAndSecondDerivativeFromFiniteDifferences) {
  // Either side of the series switch (0.5) and up to near pi, where the local rotations of a
  // strongly bent element can go.
  std::mt19937 gen(7);
  for (double phi : {0.0, 1e-6, 0.2, 0.4999, 0.5001, 2.0, 3.0}) {
    const Vec3 psi = phi * randomAxis(gen);
    const Vec3 a = randomAxis(gen);
    const Vec3 b = 0.7 * randomAxis(gen);
    const Vec3 q = randomAxis(gen);
    EXPECT_LT((tangentOperatorJacobian(psi, b) * a - tangentOperatorDerivative(psi, a) * b).norm(), 1e-14)
        << "phi = " << phi;
    const Vec3 m = randomAxis(gen);
    EXPECT_LT((tangentOperatorDerivative(psi, a).transpose() * m + tangentOperatorJacobian(-psi, m) * a).norm(),
              1e-14);
    const double h = 1e-5;
    const Vec3 fd = (tangentOperatorDerivative(psi + h * q, a) * b - tangentOperatorDerivative(psi - h * q, a) * b) /
                    (2.0 * h);
    EXPECT_LT((fd - tangentOperatorSecondDerivative(psi, a, b) * q).norm(), 1e-9) << "phi = " << phi;
  }
}

TEST(Rotation, CompositionAndQuaternions) {
  const Vec3 a(0.3, -0.2, 0.9);
  const Vec3 b(-1.1, 0.5, 0.2);
  EXPECT_LT((expMap(composeRotationVectors(a, b)) - expMap(a) * expMap(b)).norm(), 1e-14);
  std::mt19937 gen(6);
  for (double phi : {0.0, 0.1, 1.0, 3.0, std::numbers::pi}) {
    const Mat3 r = expMap(phi * randomAxis(gen));
    const Vec4 q = quaternionFromMatrix(r);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_GE(q(0), 0.0);
    EXPECT_LT((matrixFromQuaternion(q) - r).norm(), 1e-14);
    const Eigen::Quaterniond ref(r);
    EXPECT_NEAR(std::abs(q(0) * ref.w() + q.tail<3>().dot(ref.vec())), 1.0, 1e-14);
  }
}

TEST(Rotation, SpatialIncrementComposesOnTheLeft) {
  const Mat3 r = expMap(Vec3(0.4, 0.1, -0.3));
  const Vec3 d(1e-3, -2e-3, 5e-4);
  EXPECT_LT((applySpatialIncrement(r, d) - expMap(d) * r).norm(), 1e-15);
}

}  // namespace
}  // namespace swashplate::structure
