// CONTROL: rotor-speed governor. Unit tests (GovernorTest) and the closed-loop validation against the
// analytic response of the linearized shaft (GovernorValidation, ctest control_governor_step).
#include "solvers/control/governor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace swashplate::control {
namespace {

using Complex = std::complex<double>;

// A rotor about a third of the paper's (5 x 164 lb blades, 15 ft radius: ~3000 kg m^2): I = 1000 kg m^2
// at 40 rad/s absorbing 20 kN m, fixed pitch (Q ~ Omega^2) so D = 2 Q0 / Omega0 = 1000 N m s/rad.
constexpr double kInertia = 1000.0;   // kg m^2
constexpr double kOmega0 = 40.0;      // rad/s
constexpr double kTorque0 = 20000.0;  // N m
constexpr double kDamping = 2.0 * kTorque0 / kOmega0;

// Linear shaft I Omega' = Q - Q0 - D (Omega - Omega0), integrated exactly for Q held over the step.
struct LinearShaft {
  double omega = kOmega0;
  void advance(double dt, double torque) {
    const double equilibrium = kOmega0 + (torque - kTorque0) / kDamping;
    omega = equilibrium + (omega - equilibrium) * std::exp(-kDamping * dt / kInertia);
  }
};

// Closed-loop speed response to a unit set-point step, from the designed poles by residues:
//   G(s) = (b Kp s + Ki)(s + a) / (I (s - p1)(s - p2)(s - p3)),  y(t) = G(0) + sum Res[G(s)/s, p_i] e^{p_i t}.
struct AnalyticStep {
  std::vector<Complex> poles;
  std::vector<Complex> residues;
  double dc = 0.0;

  AnalyticStep(const GovernorDesign& d, const GovernorGains& g, double b) {
    const double wn = d.bandwidth_rad_s;
    const double zeta = d.damping_ratio;
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    poles = {Complex(-zeta * wn, wd), Complex(-zeta * wn, -wd)};
    const bool filtered = d.filter_bandwidth_rad_s > 0.0;
    if (filtered) poles.emplace_back(-g.third_pole_rad_s, 0.0);
    const auto numerator = [&](Complex s) {
      const Complex pi_part = b * g.kp_nm_per_rad_s * s + g.ki_nm_per_rad;
      return filtered ? pi_part * (s + d.filter_bandwidth_rad_s) : pi_part;
    };
    Complex denominator0 = d.shaft_inertia_kg_m2;
    for (const auto& p : poles) denominator0 *= -p;
    dc = (numerator(0.0) / denominator0).real();
    for (std::size_t i = 0; i < poles.size(); ++i) {
      Complex dprime = d.shaft_inertia_kg_m2;
      for (std::size_t j = 0; j < poles.size(); ++j) {
        if (j != i) dprime *= poles[i] - poles[j];
      }
      residues.push_back(numerator(poles[i]) / (dprime * poles[i]));
    }
  }

  [[nodiscard]] double at(double t) const {
    Complex y = dc;
    for (std::size_t i = 0; i < poles.size(); ++i) y += residues[i] * std::exp(poles[i] * t);
    return y.real();
  }
};

struct StepRun {
  std::vector<double> t;
  std::vector<double> omega;
  std::vector<double> torque;
};

StepRun simulateStep(const GovernorConfig& config, double step_rad_s, double dt, double duration) {
  Governor governor(config);
  governor.initialize(kOmega0, kOmega0, kTorque0);
  LinearShaft shaft;
  StepRun run;
  const auto steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= steps; ++k) {
    run.t.push_back(k * dt);
    run.omega.push_back(shaft.omega);
    const double torque = governor.step(dt, shaft.omega, kOmega0 + step_rad_s);
    run.torque.push_back(torque);
    shaft.advance(dt, torque);
  }
  return run;
}

GovernorDesign ourDesign(double filter) { return {kInertia, kDamping, /*wn=*/2.0, /*zeta=*/0.7, filter}; }

GovernorConfig configFrom(const GovernorDesign& d, const GovernorGains& g, double b) {
  GovernorConfig c;
  c.filter_bandwidth_rad_s = d.filter_bandwidth_rad_s;
  c.kp_nm_per_rad_s = g.kp_nm_per_rad_s;
  c.ki_nm_per_rad = g.ki_nm_per_rad;
  c.setpoint_weight = b;
  return c;
}

// ---------------------------------------------------------------------------------------------------
// Unit tests

TEST(GovernorTest, PaperGainsInSi) {
  const GovernorConfig c = adamsPaperGovernor();
  EXPECT_NEAR(c.kp_nm_per_rad_s, 33895.45, 0.01);
  EXPECT_NEAR(c.ki_nm_per_rad, 375.0 * 100.0 / std::numbers::pi * 1.3558179483314004, 1e-9);
  EXPECT_EQ(c.filter_bandwidth_rad_s, 10.0);
}

TEST(GovernorTest, DesignPlacesTheRequestedPoles) {
  const GovernorDesign d = ourDesign(10.0);
  const GovernorGains g = designGovernorGains(d);
  EXPECT_NEAR(g.third_pole_rad_s, 10.0 + 1.0 - 2.8, 1e-12);
  // Characteristic polynomial I s^3 + (D + I a) s^2 + a (D + Kp) s + a Ki vanishes at the designed poles.
  const double a = d.filter_bandwidth_rad_s;
  const auto chi = [&](Complex s) {
    return kInertia * s * s * s + (kDamping + kInertia * a) * s * s + a * (kDamping + g.kp_nm_per_rad_s) * s +
           a * g.ki_nm_per_rad;
  };
  const double wd = 2.0 * std::sqrt(1.0 - 0.49);
  const double scale = kInertia * 1000.0;
  EXPECT_LT(std::abs(chi({-1.4, wd})) / scale, 1e-12);
  EXPECT_LT(std::abs(chi({-g.third_pole_rad_s, 0.0})) / scale, 1e-12);
}

TEST(GovernorTest, DesignWithoutFilterIsTextbookPi) {
  const GovernorGains g = designGovernorGains(ourDesign(0.0));
  EXPECT_DOUBLE_EQ(g.kp_nm_per_rad_s, 2.0 * 0.7 * 2.0 * kInertia - kDamping);
  EXPECT_DOUBLE_EQ(g.ki_nm_per_rad, kInertia * 4.0);
}

TEST(GovernorTest, DesignRejectsTooSlowFilter) {
  EXPECT_THROW((void)designGovernorGains({kInertia, kDamping, 10.0, 0.7, 10.0}), std::invalid_argument);
  EXPECT_THROW((void)designGovernorGains({-1.0, kDamping, 1.0, 0.7, 10.0}), std::invalid_argument);
}

TEST(GovernorTest, TrimmedStartHoldsTorque) {
  Governor gov(adamsPaperGovernor());
  gov.initialize(kOmega0, kOmega0, kTorque0);
  for (int k = 0; k < 100; ++k) EXPECT_DOUBLE_EQ(gov.step(0.01, kOmega0, kOmega0), kTorque0);
}

TEST(GovernorTest, FirstStepWithoutInitializeStartsFilterAtMeasuredSpeed) {
  GovernorConfig c;
  c.kp_nm_per_rad_s = 100.0;
  Governor gov(c);
  EXPECT_DOUBLE_EQ(gov.step(0.01, 39.0, 40.0), 100.0);
  EXPECT_DOUBLE_EQ(gov.filteredSpeed(), 39.0);
}

TEST(GovernorTest, TorqueLimitsAndAntiWindup) {
  GovernorConfig c = adamsPaperGovernor();
  c.torque_max_nm = 30000.0;
  c.torque_min_nm = -5000.0;
  Governor gov(c);
  gov.initialize(kOmega0, kOmega0, kTorque0);
  const double x2_before = gov.integralState();
  for (int k = 0; k < 200; ++k) EXPECT_EQ(gov.step(0.01, kOmega0, kOmega0 + 5.0), 30000.0);
  EXPECT_TRUE(gov.saturated());
  EXPECT_EQ(gov.integralState(), x2_before);  // frozen, no windup
}

TEST(GovernorTest, TorqueRateLimit) {
  GovernorConfig c = adamsPaperGovernor();
  c.torque_rate_max_nm_per_s = 1000.0;
  Governor gov(c);
  gov.initialize(kOmega0, kOmega0, kTorque0);
  EXPECT_DOUBLE_EQ(gov.step(0.01, kOmega0, kOmega0 + 1.0), kTorque0 + 10.0);
}

TEST(GovernorTest, SaveRestoreBitForBit) {
  Governor gov(adamsPaperGovernor());
  LinearShaft shaft;
  gov.initialize(kOmega0, kOmega0, kTorque0);
  const auto run = [&](int n) {
    std::vector<double> q;
    for (int k = 0; k < n; ++k) {
      q.push_back(gov.step(0.002, shaft.omega, kOmega0 + 1.0));
      shaft.advance(0.002, q.back());
    }
    return q;
  };
  run(123);
  const Governor::State saved = gov.save();
  const double omega_saved = shaft.omega;
  const auto first = run(500);
  gov.restore(saved);
  shaft.omega = omega_saved;
  EXPECT_EQ(run(500), first);
  EXPECT_TRUE(gov.save() == gov.save());
}

// ---------------------------------------------------------------------------------------------------
// Validation: closed loop on the linear shaft against the analytic response.

// Paper structure (b = 1, rpm smoother a = 10 rad/s) with gains from the tuning rule: the simulated
// discrete loop must follow the analytic third-order step response of the designed poles.
TEST(GovernorValidation, StepFollowsDesignedThirdOrderResponse) {
  const GovernorDesign d = ourDesign(10.0);
  const GovernorGains g = designGovernorGains(d);
  const double step = 2.0;  // rad/s (5 % speed change)
  const double dt = 1e-3;
  const StepRun run = simulateStep(configFrom(d, g, 1.0), step, dt, 10.0);
  const AnalyticStep analytic(d, g, 1.0);
  EXPECT_NEAR(analytic.dc, 1.0, 1e-12);
  double max_error = 0.0;
  double peak = 0.0;
  double analytic_peak = 0.0;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const double expected = step * analytic.at(run.t[k]);
    max_error = std::max(max_error, std::abs(run.omega[k] - kOmega0 - expected));
    peak = std::max(peak, run.omega[k] - kOmega0);
    analytic_peak = std::max(analytic_peak, expected);
  }
  // Tolerance: 0.2 % of the step, covering the O(dt) lag of sampling the speed once per step (1 ms
  // against a 0.7 s time constant; measured 0.03 %).
  EXPECT_LT(max_error / step, 2e-3) << "max deviation " << max_error << " rad/s";
  EXPECT_NEAR(peak / step, analytic_peak / step, 2e-3);
  EXPECT_NEAR(run.omega.back() - kOmega0, step, 1e-4 * step);
  RecordProperty("max_error_fraction_of_step", std::to_string(max_error / step));
  RecordProperty("overshoot_percent", std::to_string(100.0 * (peak / step - 1.0)));
}

// With set-point weight b = 0 and a fast smoother the loop is the pure second-order system of the
// design: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) and envelope time constant 1 / (zeta wn).
TEST(GovernorValidation, StepMatchesSecondOrderDesign) {
  const double zeta = 0.5;
  const double wn = 2.0;
  const GovernorDesign d{kInertia, kDamping, wn, zeta, /*a=*/100.0};
  const GovernorGains g = designGovernorGains(d);
  const double step = 1.0;
  const double dt = 5e-4;
  const StepRun run = simulateStep(configFrom(d, g, 0.0), step, dt, 8.0);
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  double max_error = 0.0;
  double peak = 0.0;
  double t_peak = 0.0;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const double t = run.t[k];
    const double second_order =
        1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
    const double y = (run.omega[k] - kOmega0) / step;
    max_error = std::max(max_error, std::abs(y - second_order));
    if (y > peak) {
      peak = y;
      t_peak = t;
    }
  }
  const double overshoot = peak - 1.0;
  const double expected_overshoot = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  // Tolerance 0.2 % of the step: the third pole (p3 = 99 rad/s) and the filter zero (-100 rad/s) do
  // not cancel exactly, plus the O(dt) sampling lag (measured 0.03 %).
  EXPECT_LT(max_error, 2e-3) << "max deviation from the second-order response " << max_error;
  EXPECT_NEAR(overshoot, expected_overshoot, 2e-3);
  EXPECT_NEAR(t_peak, std::numbers::pi / wd, 0.02 * std::numbers::pi / wd);
  // Time constant 1/(zeta wn): from 4 time constants on, the error stays inside the second-order
  // envelope exp(-zeta wn t)/sqrt(1 - zeta^2) (+ 0.2 % tolerance).
  const auto k4 = static_cast<std::size_t>(std::lround(4.0 / (zeta * wn) / dt));
  for (std::size_t k = k4; k < run.t.size(); ++k) {
    ASSERT_LT(std::abs((run.omega[k] - kOmega0) / step - 1.0),
              std::exp(-zeta * wn * run.t[k]) / std::sqrt(1.0 - zeta * zeta) + 2e-3);
  }
  RecordProperty("overshoot", std::to_string(overshoot));
  RecordProperty("max_error_vs_second_order", std::to_string(max_error));
}

}  // namespace
}  // namespace swashplate::control
