// Validation of the explicit staggered schemes (runStaggered) against the analytic monolithic solution.
// Registered in ctest as hub_split_oscillator_* with LABEL validation.
//
// Case: m1 = m2 = 1 kg, k1 = k2 = k3 = k = (2 pi)^2 N/m, x1(0) = 1 m, all else 0, T = 2 s.
// Modes: in-phase w1 = 2 pi rad/s (1 Hz), out-of-phase w2 = 2 pi sqrt(3) rad/s; E0 = k J.
// One RK4 substep per step: the RK4 error (~(w2 dt)^4 ~ 1e-8 at dt = 1e-3) is 6 orders below the
// coupling error, so what is measured is the coupling scheme alone.
//
// Theory (modified equation). Averaged over a step, holding a quantity y over [t_n, t_n + dt] that was
// sampled at t_n - l acts like y(t - l - dt/2) ~ y(t) - (l + dt/2) y'(t): a mean lag. Collecting the
// lags of each coupling term turns M x'' + K x = 0 into
//   M x'' + K x = dt D x' + O(dt^2),
// so x_staggered = x_exact + dt e(t) + O(dt^2) with  M e'' + K e = D x_exact'(t), e(0) = e'(0) = 0,
// and energy changes by dE/dt = dt x'^T D x'.
//   Serial (Gauss-Seidel): mass 1 holds F(n) = k2 (x2(n) - x1(n)) -> lag dt/2 on both terms; aero
//     interpolates x1 between two known values (O(dt^2)), no first-order term:
//       D_s = k2 [[ 1/2, -1/2 ], [ 0, 0 ]].
//   Parallel (Jacobi): mass 1 holds F(n) = k2 (x2(n) - x1(n-1)) -> lag dt/2 on x2, 3 dt/2 on x1; aero
//     holds x1(n) -> lag dt/2:
//       D_p = k2 [[ 3/2, -1/2 ], [ -1/2, 0 ]].
// Both are first order (the global error is dt e(t)). Projected on the M-normalised modes, D's diagonal
// gives each mode an amplitude growth rate dt phi^T D phi / 2 (negative damping: energy injection):
//   serial:   mode 1: 0,            mode 2: k dt / 4
//   parallel: mode 1: k dt / 8,     mode 2: 5 k dt / 8
// Jacobi lags both coupling quantities where Gauss-Seidel lags only the force, so its error constant
// is larger. The secular (growing) terms alone, dt t (s1 cos w1 t + s2 cos w2 t) / 2 with the rates
// above, give a parallel/serial x1 error ratio between 2.5 and 3 depending on the mode phases; the
// tests integrate the e(t) equation (bounded cross-mode terms included) for the exact first-order
// prediction, 2.42 for this case, and require the measured ratio to match it.
//   Energy: time-averaged <x'^T D x'> = 3 k^2 / 8 (serial), k^2 (parallel) with E0 = k, so
//   (E(T) - E0) / E0 ~ +3 k T dt / 8 (serial, 29.6 dt) and +k T dt (parallel, 79 dt) for T = 2 s
//   (the exact integral over a non-whole number of periods gives 30.2 dt and 80.6 dt).
#include "solvers/testphysics/split_oscillator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace swashplate::testphysics {
namespace {

constexpr double kK = 4.0 * std::numbers::pi * std::numbers::pi;
constexpr MassParams kStructure{1.0, kK, kK, 1.0, 0.0, 1};
constexpr MassParams kAero{1.0, kK, kK, 0.0, 0.0, 1};
constexpr double kEndTime = 2.0;
constexpr double kSteps[] = {1e-3, 5e-4, 2.5e-4};

using Matrix2 = std::array<std::array<double, 2>, 2>;
constexpr Matrix2 kDSerial{{{0.5 * kK, -0.5 * kK}, {0.0, 0.0}}};
constexpr Matrix2 kDParallel{{{1.5 * kK, -0.5 * kK}, {-0.5 * kK, 0.0}}};

int stepCount(double dt) { return static_cast<int>(std::lround(kEndTime / dt)); }

double maxX1Error(Scheme scheme, double dt) {
  const MonolithicOscillator exact(kStructure, kAero);
  double err = 0.0;
  for (const Sample& s : runStaggered(kStructure, kAero, dt, stepCount(dt), scheme)) {
    err = std::max(err, std::abs(s.x1 - exact.at(s.t).x1));
  }
  return err;
}

double relativeEnergyDrift(Scheme scheme, double dt) {
  const MonolithicOscillator exact(kStructure, kAero);
  const auto samples = runStaggered(kStructure, kAero, dt, stepCount(dt), scheme);
  const auto energyOf = [&](const Sample& s) {
    return exact.energy(MonolithicOscillator::Solution{s.x1, s.v1, 0.0, s.x2, s.v2, 0.0});
  };
  const double e0 = energyOf(samples.front());
  return (energyOf(samples.back()) - e0) / e0;
}

// First-order predictions from the modified equation: max_t |e1(t)| over [0, T] and
// (1/E0) integral_0^T x'^T D x' dt, i.e. the coefficients of dt in the x1 error and the energy drift.
struct Prediction {
  double x1_error_per_dt;
  double energy_drift_per_dt;
};

Prediction predict(const Matrix2& d) {
  const MonolithicOscillator exact(kStructure, kAero);
  // y = (e1, e2, e1', e2', energy integral); M = I here. RK4 at h = 1e-4: error ~(w2 h)^4 ~ 1e-12.
  using State = std::array<double, 5>;
  const auto rhs = [&](double t, const State& y) {
    const auto s = exact.at(t);
    const double f1 = d[0][0] * s.v1 + d[0][1] * s.v2;
    const double f2 = d[1][0] * s.v1 + d[1][1] * s.v2;
    return State{y[2], y[3], -2.0 * kK * y[0] + kK * y[1] + f1, kK * y[0] - 2.0 * kK * y[1] + f2,
                 s.v1 * f1 + s.v2 * f2};
  };
  const auto axpy = [](const State& y, double a, const State& k) {
    State r{};
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = y[i] + a * k[i];
    return r;
  };
  const int n = 20000;
  const double h = kEndTime / n;
  State y{};
  double max_e1 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i * h;
    const State k1 = rhs(t, y);
    const State k2 = rhs(t + 0.5 * h, axpy(y, 0.5 * h, k1));
    const State k3 = rhs(t + 0.5 * h, axpy(y, 0.5 * h, k2));
    const State k4 = rhs(t + h, axpy(y, h, k3));
    for (std::size_t j = 0; j < y.size(); ++j) y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    max_e1 = std::max(max_e1, std::abs(y[0]));
  }
  const double e0 = exact.energy(exact.at(0.0));
  return {max_e1, y[4] / e0};
}

TEST(ValidationConvergence, BothSchemesAreFirstOrderAndMatchTheModifiedEquation) {
  const Prediction serial = predict(kDSerial);
  const Prediction parallel = predict(kDParallel);
  const double predicted_ratio = parallel.x1_error_per_dt / serial.x1_error_per_dt;
  std::printf("predicted max|x1 err|/dt: serial %.4f, parallel %.4f, ratio %.4f\n", serial.x1_error_per_dt,
              parallel.x1_error_per_dt, predicted_ratio);

  double e_serial[3];
  double e_parallel[3];
  for (std::size_t i = 0; i < 3; ++i) {
    e_serial[i] = maxX1Error(Scheme::Serial, kSteps[i]);
    e_parallel[i] = maxX1Error(Scheme::Parallel, kSteps[i]);
    const double ratio = e_parallel[i] / e_serial[i];
    std::printf("dt %.2e: max|x1 err| serial %.4e parallel %.4e ratio %.4f\n", kSteps[i], e_serial[i],
                e_parallel[i], ratio);
    // Jacobi is worse at every dt, by the derived ratio (2.42; the secular-term bracket 2.5..3 already
    // excludes anything near 1). The 5% band covers the O(dt) relative remainder of the first-order
    // theory, measured at 1.3% for dt = 1e-3 and shrinking with dt.
    EXPECT_GT(ratio, 2.0) << "dt=" << kSteps[i];
    EXPECT_NEAR(ratio, predicted_ratio, 0.05 * predicted_ratio) << "dt=" << kSteps[i];
  }
  for (std::size_t i = 0; i + 1 < 3; ++i) {
    const double order_serial = std::log2(e_serial[i] / e_serial[i + 1]);
    const double order_parallel = std::log2(e_parallel[i] / e_parallel[i + 1]);
    std::printf("order %.2e -> %.2e: serial %.3f parallel %.3f\n", kSteps[i], kSteps[i + 1], order_serial,
                order_parallel);
    EXPECT_GE(order_serial, 0.9);
    EXPECT_LE(order_serial, 1.1);
    EXPECT_GE(order_parallel, 0.9);
    EXPECT_LE(order_parallel, 1.1);
  }
  // Error constant at the finest dt within 3% of the first-order prediction (remainder < 1% there), so
  // the stated absolute bounds are serial < 1.03 * 11.0 * dt = 2.8e-3 m, parallel < 1.03 * 26.6 * dt
  // = 6.9e-3 m at dt = 2.5e-4.
  EXPECT_NEAR(e_serial[2] / kSteps[2], serial.x1_error_per_dt, 0.03 * serial.x1_error_per_dt);
  EXPECT_NEAR(e_parallel[2] / kSteps[2], parallel.x1_error_per_dt, 0.03 * parallel.x1_error_per_dt);
  // Plain number for readers: at dt = 2.5e-4 both stay below 1 cm on a 1 m amplitude.
  EXPECT_LT(e_serial[2], 1e-2);
  EXPECT_LT(e_parallel[2], 1e-2);
}

TEST(ValidationEnergy, ExplicitStaggeringInjectsEnergyAtTheDerivedFirstOrderRate) {
  // Explicit staggering is not energy-conserving: the lags act as negative damping of O(dt), so energy
  // grows like exp(c dt t). "Stable" here means: over the fixed horizon the drift is positive, O(dt), and
  // matches the derived rate, so it vanishes as dt -> 0 (no dt-independent blow-up).
  const Prediction serial = predict(kDSerial);
  const Prediction parallel = predict(kDParallel);
  std::printf("predicted (E(T)-E0)/E0 / dt: serial %.3f (period average 3 k T / 8 = %.3f), "
              "parallel %.3f (k T = %.3f)\n",
              serial.energy_drift_per_dt, 0.375 * kK * kEndTime, parallel.energy_drift_per_dt, kK * kEndTime);
  for (const double dt : {5e-4, 2.5e-4}) {
    const double ds = relativeEnergyDrift(Scheme::Serial, dt);
    const double dp = relativeEnergyDrift(Scheme::Parallel, dt);
    std::printf("dt %.2e: relative energy drift serial %.4e parallel %.4e\n", dt, ds, dp);
    // 5%: the O(dt) relative remainder of the linearised rate (exp(c dt T) - 1 vs c dt T is already
    // 2% for the parallel scheme at dt = 5e-4).
    EXPECT_NEAR(ds, serial.energy_drift_per_dt * dt, 0.05 * serial.energy_drift_per_dt * dt) << "dt=" << dt;
    EXPECT_NEAR(dp, parallel.energy_drift_per_dt * dt, 0.05 * parallel.energy_drift_per_dt * dt) << "dt=" << dt;
    EXPECT_GT(ds, 0.0);
    EXPECT_GT(dp, ds);
  }
  // Stated bound: at dt = 2.5e-4 over 2 s, below 1% (serial) and 3% (parallel).
  EXPECT_LT(relativeEnergyDrift(Scheme::Serial, 2.5e-4), 0.01);
  EXPECT_LT(relativeEnergyDrift(Scheme::Parallel, 2.5e-4), 0.03);
}

}  // namespace
}  // namespace swashplate::testphysics
