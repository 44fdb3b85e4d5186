// CONTROL: autopilot trim controller. Unit tests (AutopilotTest) and the convergence validation on
// static plants (AutopilotValidation, ctest control_autopilot_convergence).
#include "solvers/control/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace swashplate::control {
namespace {

// A rotor-like sensitivity: thrust mostly from collective, hub moments from cyclic with cross-coupling.
// Rows: thrust (N), roll moment (N m), pitch moment (N m); columns: theta_0, theta_1c, theta_1s (rad).
const Mat3 kA{{{1.2e5, 0.0, -8.0e3}, {4.0e3, 2.5e4, -6.0e3}, {-9.0e3, 5.0e3, 3.0e4}}};
const Vec3 kY0{1.0e4, 2.0e3, -1.5e3};  // outputs at theta = 0
const Vec3 kTarget{2.0e4, 0.0, 0.0};   // thrust, zero hub moments (Elliott's trim target)

Vec3 linearPlant(const Vec3& th) {
  Vec3 y = kY0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) y[i] += kA[i][j] * th[j];
  }
  return y;
}

// Mildly nonlinear: thrust stiffens with collective, moments couple with collective (cyclic
// effectiveness grows with thrust). Non-linear terms are ~10 % of the linear ones at the solution.
Vec3 nonlinearPlant(const Vec3& th) {
  Vec3 y = linearPlant(th);
  y[0] += 2.0e5 * th[0] * th[0];
  y[1] += 3.0e4 * th[0] * th[1];
  y[2] += 3.0e4 * th[0] * th[2] + 2.0e4 * th[2] * th[2];
  return y;
}

Vec3 solveLinear(const Mat3& a, const Vec3& b) {
  const Mat3 inv = invert(a);
  Vec3 x{};
  for (std::size_t i = 0; i < 3; ++i) x[i] = inv[i][0] * b[0] + inv[i][1] * b[1] + inv[i][2] * b[2];
  return x;
}

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// ---------------------------------------------------------------------------------------------------
// Unit tests

TEST(AutopilotTest, CentralDifferenceJacobianExactForQuadraticPlant) {
  const Vec3 theta{0.05, -0.01, 0.02};
  const Mat3 j = estimateJacobian(nonlinearPlant, theta, {1e-3, 1e-3, 1e-3});
  Mat3 expected = kA;
  expected[0][0] += 2.0 * 2.0e5 * theta[0];
  expected[1][0] += 3.0e4 * theta[1];
  expected[1][1] += 3.0e4 * theta[0];
  expected[2][0] += 3.0e4 * theta[2];
  expected[2][2] += 3.0e4 * theta[0] + 2.0 * 2.0e4 * theta[2];
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(j[i][k], expected[i][k], 1e-6 * 1.2e5) << i << "," << k;
  }
}

TEST(AutopilotTest, InvertAndSingular) {
  const Mat3 inv = invert(kA);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      double s = 0.0;
      for (std::size_t m = 0; m < 3; ++m) s += kA[i][m] * inv[m][k];
      EXPECT_NEAR(s, i == k ? 1.0 : 0.0, 1e-12);
    }
  }
  const Mat3 singular{{{1.0, 2.0, 3.0}, {2.0, 4.0, 6.0}, {0.0, 1.0, 1.0}}};
  EXPECT_THROW((void)invert(singular), std::invalid_argument);
}

TEST(AutopilotTest, LimitsClampTheControls) {
  AutopilotConfig c;
  c.jacobian = kA;
  c.gains = {100.0, 100.0, 100.0};
  c.theta_min_rad = {0.0, -0.01, -0.01};
  c.theta_max_rad = {0.1, 0.01, 0.01};
  Autopilot ap(c, {0.0, 0.0, 0.0});
  for (int k = 0; k < 100; ++k) ap.step(0.01, {-1e9, 1e9, -1e9}, kTarget);
  EXPECT_EQ(ap.theta()[0], 0.1);
  EXPECT_EQ(std::abs(ap.theta()[1]), 0.01);
}

TEST(AutopilotTest, GainScheduleOverridesGains) {
  AutopilotConfig c;
  c.jacobian = {{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
  c.gains = {1.0, 1.0, 1.0};
  // Gains reduced as the shaft tilts aft (scheduling variable: tilt in rad), as in Elliott's autopilot.
  c.gain_schedule = [](double tilt) {
    const double g = 1.0 / (1.0 + 4.0 * tilt);
    return Vec3{g, g, g};
  };
  Autopilot ap(c, {0.0, 0.0, 0.0});
  ap.step(0.1, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0}, /*tilt=*/0.25);
  EXPECT_DOUBLE_EQ(ap.theta()[0], -0.05);
}

TEST(AutopilotTest, DiscreteUpdatesOncePerRevolutionAtBoundaries) {
  AutopilotConfig c;
  c.jacobian = kA;
  c.gains = {1.0, 1.0, 1.0};
  DiscreteAutopilot ap(c, {0.0, 0.0, 0.0});
  const int per_rev = 36;
  int changes = 0;
  Vec3 last = ap.theta();
  for (int k = 0; k <= 5 * per_rev; ++k) {
    const double psi = 2.0 * std::numbers::pi * k / per_rev;
    ap.step(psi, linearPlant(ap.theta()), kTarget);
    if (ap.theta() != last) {
      ++changes;
      EXPECT_EQ(k % per_rev, 0) << "update off a revolution boundary at sample " << k;
      last = ap.theta();
    }
  }
  // Samples 0 (partial first window) then windows 0..4 closing at k = 36, 72, ..., 180.
  EXPECT_EQ(ap.updates(), 5u);
  EXPECT_GE(changes, 1);
}

TEST(AutopilotTest, SaveRestoreBitForBit) {
  AutopilotConfig c;
  c.jacobian = kA;
  c.gains = {0.6, 0.6, 0.6};
  DiscreteAutopilot ap(c, {0.0, 0.0, 0.0});
  const auto run = [&](int from, int to) {
    std::vector<Vec3> out;
    for (int k = from; k < to; ++k) {
      out.push_back(ap.step(2.0 * std::numbers::pi * k / 50.0, nonlinearPlant(ap.theta()), kTarget));
    }
    return out;
  };
  run(0, 133);
  const auto saved = ap.save();
  const auto first = run(133, 400);
  ap.restore(saved);
  EXPECT_EQ(run(133, 400), first);
}

// ---------------------------------------------------------------------------------------------------
// Validation

// Continuous law, J exact: the control error delta = theta - theta* obeys delta(k+1) = (1 - g dt) delta(k)
// per channel, i.e. exp(-g t) as dt -> 0. Checked exactly against the discrete rate and, within the
// forward-Euler rate error, against the continuous one.
TEST(AutopilotValidation, LinearPlantConvergesAtTheDesignedRates) {
  AutopilotConfig c;
  c.jacobian = kA;
  c.gains = {2.0, 3.0, 4.0};  // 1/s
  const Vec3 theta_star = solveLinear(kA, {kTarget[0] - kY0[0], kTarget[1] - kY0[1], kTarget[2] - kY0[2]});
  Autopilot ap(c, {0.0, 0.0, 0.0});
  const double dt = 1e-3;
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) ap.step(dt, linearPlant(ap.theta()), kTarget);
  const double t = steps * dt;
  for (std::size_t i = 0; i < 3; ++i) {
    const double ratio = (ap.theta()[i] - theta_star[i]) / (0.0 - theta_star[i]);
    EXPECT_NEAR(ratio, std::pow(1.0 - c.gains[i] * dt, steps), 1e-9) << "channel " << i;
    // Forward Euler's rate error: ln((1 - g dt)^n / e^{-g t}) ~ -g^2 t dt / 2 (1.6 % for g = 4, t = 2 s).
    const double euler = c.gains[i] * c.gains[i] * t * dt;
    EXPECT_NEAR(ratio / std::exp(-c.gains[i] * t), 1.0, euler) << "channel " << i;
  }
  // After 10 s (slowest rate 2/s: e^-20) the outputs are on target to 1e-3 N and N m.
  for (int k = 0; k < 8000; ++k) ap.step(dt, linearPlant(ap.theta()), kTarget);
  const Vec3 y = linearPlant(ap.theta());
  EXPECT_NEAR(y[0], kTarget[0], 1e-3);
  EXPECT_NEAR(y[1], kTarget[1], 1e-3);
  EXPECT_NEAR(y[2], kTarget[2], 1e-3);
}

// Mildly nonlinear plant, J estimated once by central differences at the start (the usual practice):
// converges to the exact trim, and for small errors at the rate set by J(theta*)^-1 J(0) -- checked
// to be within 25 % of the design rate.
TEST(AutopilotValidation, NonlinearPlantConvergesWithEstimatedJacobian) {
  AutopilotConfig c;
  c.jacobian = estimateJacobian(nonlinearPlant, {0.0, 0.0, 0.0}, {1e-3, 1e-3, 1e-3});
  c.gains = {2.0, 2.0, 2.0};
  Autopilot ap(c, {0.0, 0.0, 0.0});
  const double dt = 1e-3;
  double err_4s = 0.0;
  double err_6s = 0.0;
  for (int k = 1; k <= 12000; ++k) {
    ap.step(dt, nonlinearPlant(ap.theta()), kTarget);
    const Vec3 y = nonlinearPlant(ap.theta());
    const double err = norm({y[0] - kTarget[0], y[1] - kTarget[1], y[2] - kTarget[2]});
    if (k == 4000) err_4s = err;
    if (k == 6000) err_6s = err;
  }
  const Vec3 y = nonlinearPlant(ap.theta());
  EXPECT_NEAR(y[0], kTarget[0], 1e-2);  // N
  EXPECT_NEAR(y[1], kTarget[1], 1e-2);  // N m
  EXPECT_NEAR(y[2], kTarget[2], 1e-2);  // N m
  const double rate = std::log(err_4s / err_6s) / 2.0;
  EXPECT_NEAR(rate, 2.0, 0.5) << "measured asymptotic rate " << rate << " 1/s";
  RecordProperty("nonlinear_rate_per_s", std::to_string(rate));
}

// Once per revolution on revolution-averaged outputs, with a 5/rev ripple on the outputs that the
// average must reject: the control error is multiplied by exactly (1 - g) per revolution.
TEST(AutopilotValidation, DiscreteOncePerRevolutionRejectsRippleAndConvergesAsDesigned) {
  const Vec3 theta_star = solveLinear(kA, {kTarget[0] - kY0[0], kTarget[1] - kY0[1], kTarget[2] - kY0[2]});
  for (const double g : {1.0, 0.5}) {
    AutopilotConfig c;
    c.jacobian = kA;
    c.gains = {g, g, g};
    DiscreteAutopilot ap(c, {0.0, 0.0, 0.0});
    const int per_rev = 64;
    const int revs = 12;
    for (int k = 0; k <= revs * per_rev; ++k) {
      const double psi = 2.0 * std::numbers::pi * k / per_rev;
      Vec3 y = linearPlant(ap.theta());
      for (auto& v : y) v += 5.0e3 * std::cos(5.0 * psi + 0.3);  // N/rev vibration on every output
      ap.step(psi, y, kTarget);
      if (k == per_rev) {
        // After the first complete revolution.
        for (std::size_t i = 0; i < 3; ++i) {
          EXPECT_NEAR((ap.theta()[i] - theta_star[i]) / -theta_star[i], 1.0 - g, 1e-9) << "g " << g;
        }
      }
    }
    EXPECT_EQ(ap.updates(), static_cast<std::uint64_t>(revs));
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR((ap.theta()[i] - theta_star[i]) / -theta_star[i], std::pow(1.0 - g, revs), 1e-9) << "g " << g;
    }
  }
}

// Discrete variant on the nonlinear plant, estimated J, unit gain: quasi-Newton convergence.
TEST(AutopilotValidation, DiscreteNonlinearConverges) {
  AutopilotConfig c;
  c.jacobian = estimateJacobian(nonlinearPlant, {0.0, 0.0, 0.0}, {1e-3, 1e-3, 1e-3});
  c.gains = {1.0, 1.0, 1.0};
  DiscreteAutopilot ap(c, {0.0, 0.0, 0.0});
  const int per_rev = 32;
  for (int k = 0; k <= 30 * per_rev; ++k) {
    ap.step(2.0 * std::numbers::pi * k / per_rev, nonlinearPlant(ap.theta()), kTarget);
  }
  const Vec3 y = nonlinearPlant(ap.theta());
  EXPECT_NEAR(y[0], kTarget[0], 1e-2);
  EXPECT_NEAR(y[1], kTarget[1], 1e-2);
  EXPECT_NEAR(y[2], kTarget[2], 1e-2);
}

}  // namespace
}  // namespace swashplate::control
