// CONTROL: signal generators and harmonic transfer estimation.
#include "solvers/control/blocks.hpp"
#include "solvers/control/harmonic_estimator.hpp"
#include "solvers/control/signals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace swashplate::control {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Signals, StepRampDoublet) {
  const StepSignal step{1.0, 2.0, 0.5};
  EXPECT_EQ(evaluate(step, 0.999), 0.5);
  EXPECT_EQ(evaluate(step, 1.0), 2.5);
  const RampSignal ramp{1.0, 3.0, 2.0, -1.0};
  EXPECT_EQ(evaluate(ramp, 0.0), -1.0);
  EXPECT_DOUBLE_EQ(evaluate(ramp, 1.5), 0.5);
  EXPECT_DOUBLE_EQ(evaluate(ramp, 5.0), 2.0);
  const DoubletSignal doublet{0.5, 0.25, 0.1};
  EXPECT_EQ(evaluate(doublet, 0.49), 0.0);
  EXPECT_EQ(evaluate(doublet, 0.5), 0.1);
  EXPECT_EQ(evaluate(doublet, 0.749), 0.1);
  EXPECT_EQ(evaluate(doublet, 0.75), -0.1);
  EXPECT_EQ(evaluate(doublet, 1.0), 0.0);
}

TEST(Signals, LinearChirpPhaseAndFrequency) {
  const ChirpSignal c{0.5, 10.0, 0.1, 5.0, 2.0, ChirpSweep::Linear};
  EXPECT_EQ(evaluate(c, 0.4), 0.0);
  EXPECT_EQ(evaluate(c, 10.6), 0.0);
  const double tau = 3.7;
  const double phase = 2.0 * kPi * (0.1 * tau + (5.0 - 0.1) * tau * tau / 20.0);
  EXPECT_NEAR(evaluate(c, 0.5 + tau), 2.0 * std::sin(phase), 1e-12);
  EXPECT_DOUBLE_EQ(chirpFrequency(c, 0.5), 0.1);
  EXPECT_DOUBLE_EQ(chirpFrequency(c, 10.5), 5.0);
  EXPECT_NEAR(chirpFrequency(c, 5.5), 2.55, 1e-12);
  // d(phase)/dt / 2 pi equals the instantaneous frequency.
  const double h = 1e-5;
  EXPECT_NEAR((chirpPhase(c, 0.5 + tau + h) - chirpPhase(c, 0.5 + tau - h)) / (2.0 * h) / (2.0 * kPi),
              chirpFrequency(c, 0.5 + tau), 1e-6);
}

TEST(Signals, LogChirpIsGeometric) {
  const ChirpSignal c{0.0, 8.0, 0.5, 32.0, 1.0, ChirpSweep::Logarithmic};
  EXPECT_NEAR(chirpFrequency(c, 4.0), 4.0, 1e-12);        // sqrt(f0 f1)
  EXPECT_NEAR(chirpFrequency(c, 8.0 / 3.0), 2.0, 1e-12);  // 0.5 * 64^(1/3)
  const double h = 1e-5;
  for (double t : {0.1, 2.0, 7.9}) {
    EXPECT_NEAR((chirpPhase(c, t + h) - chirpPhase(c, t - h)) / (2.0 * h) / (2.0 * kPi), chirpFrequency(c, t),
                1e-6 * chirpFrequency(c, t));
  }
  const double t = 5.0;
  const double phase = 2.0 * kPi * 0.5 * 8.0 * (std::pow(64.0, t / 8.0) - 1.0) / std::log(64.0);
  EXPECT_NEAR(evaluate(c, t), std::sin(phase), 1e-9);
  EXPECT_THROW((void)evaluate(ChirpSignal{0.0, 1.0, 0.0, 1.0, 1.0, ChirpSweep::Logarithmic}, 0.5),
               std::invalid_argument);
}

TEST(Signals, SchroederMultisinePhasesRmsAndCrestFactor) {
  const std::size_t k_count = 20;
  const MultisineSignal m = schroederMultisine(0.5, k_count, 0.3);
  for (std::size_t k = 1; k <= k_count; ++k) {
    const double expected = -kPi * static_cast<double>(k * (k - 1)) / static_cast<double>(k_count);
    EXPECT_NEAR(m.phases_rad[k - 1], expected, 1e-9);
    EXPECT_DOUBLE_EQ(m.frequencies_hz[k - 1], 0.5 * static_cast<double>(k));
  }
  // Over one period (2 s), sampled densely: RMS exact (orthogonal cosines), low crest factor.
  const int n = 4000;
  double sum_sq = 0.0;
  double peak = 0.0;
  MultisineSignal zero_phase = m;
  std::fill(zero_phase.phases_rad.begin(), zero_phase.phases_rad.end(), 0.0);
  double peak_zero = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * i / n;
    const double v = evaluate(m, t);
    sum_sq += v * v;
    peak = std::max(peak, std::abs(v));
    peak_zero = std::max(peak_zero, std::abs(evaluate(zero_phase, t)));
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_NEAR(rms, 0.3, 1e-12);
  EXPECT_LT(peak / rms, 2.0);
  EXPECT_NEAR(peak_zero / rms, std::sqrt(2.0 * k_count), 1e-9);  // all cosines peak together at t = 0
  EXPECT_EQ(evaluate(schroederMultisine(1.0, 3, 1.0, 5.0), 4.0), 0.0);
}

// ---------------------------------------------------------------------------------------------------
// Harmonic analysis

TEST(Harmonics, ProjectionIsExactAndRejectsOtherHarmonics) {
  const std::size_t per_rev = 48;
  std::vector<double> x;
  for (std::size_t k = 0; k < 3 * per_rev; ++k) {
    const double psi = 0.3 + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(per_rev);
    x.push_back(1.5 + 0.7 * std::cos(4.0 * psi) - 0.2 * std::sin(4.0 * psi) + 3.0 * std::cos(psi + 1.0) +
                0.9 * std::sin(8.0 * psi));
  }
  const auto c4 = fourierProjection(x, per_rev, 0.3, 4);
  EXPECT_NEAR(c4.cos_coeff, 0.7, 1e-13);
  EXPECT_NEAR(c4.sin_coeff, -0.2, 1e-13);
  EXPECT_NEAR(fourierProjection(x, per_rev, 0.3, 0).cos_coeff, 1.5, 1e-13);
  EXPECT_NEAR(fourierProjection(x, per_rev, 0.3, 1).amplitude(), 3.0, 1e-13);
  // Not a whole number of revolutions, or aliased.
  const std::vector<double> part(x.begin(), x.begin() + 40);
  std::vector<double> psi(40);
  for (std::size_t k = 0; k < 40; ++k) psi[k] = 2.0 * kPi * static_cast<double>(k) / 48.0;
  EXPECT_THROW((void)fourierProjection(part, psi, 4), std::invalid_argument);
  EXPECT_THROW((void)fourierProjection(x, per_rev, 0.0, 24), std::invalid_argument);
}

TEST(Harmonics, TransferOfAnalyticSteadyState) {
  const std::size_t per_rev = 60;
  const std::complex<double> h = std::polar(3.2, 0.75);
  std::vector<double> u;
  std::vector<double> y;
  for (std::size_t k = 0; k < 4 * per_rev; ++k) {
    const double psi = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(per_rev);
    const std::complex<double> input = std::polar(0.2, -0.4) * std::polar(1.0, 5.0 * psi);
    u.push_back(input.real() + 0.05 * std::cos(2.0 * psi));
    y.push_back((h * input).real() + 10.0 + 2.0 * std::sin(10.0 * psi));
  }
  const HarmonicTransfer tr = estimateHarmonicTransfer(u, y, per_rev, 0.0, 5);
  EXPECT_NEAR(tr.magnitude, 3.2, 1e-12);
  EXPECT_NEAR(tr.phase_rad, 0.75, 1e-12);
  EXPECT_NEAR(tr.input.amplitude(), 0.2, 1e-14);
}

// The synthetic linear system is the LowPass block itself (exact first-order discretization),
// y(k+1) = a y(k) + (1 - a) u(k), whose frequency response at w rad/sample is (1 - a) / (e^{i w} - a).
// Driven at 4/rev until the transient (a^k) is gone, the estimator must recover it within 1e-6.
TEST(Harmonics, RecoversGainAndPhaseOfSyntheticLinearSystem) {
  const std::size_t per_rev = 64;
  const double omega = 44.4;  // rad/s, BO105 rotor speed (seed 004)
  const double dt = 2.0 * kPi / omega / static_cast<double>(per_rev);
  const double tau = 0.01;  // s
  LowPass plant({tau});
  std::vector<double> u;
  std::vector<double> y;
  const std::size_t revs = 60;
  const std::size_t keep = 5;
  for (std::size_t k = 0; k < revs * per_rev; ++k) {
    const double psi = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(per_rev);
    const double uk = 0.2 * kPi / 180.0 * std::cos(4.0 * psi - 0.6);  // 0.2 deg 4/rev
    if (k >= (revs - keep) * per_rev) {
      u.push_back(uk);
      y.push_back(plant.output());
    }
    plant.step(dt, uk);
  }
  const double a = std::exp(-dt / tau);
  const double w = 4.0 * 2.0 * kPi / static_cast<double>(per_rev);
  const std::complex<double> expected = (1.0 - a) / (std::polar(1.0, w) - a);
  const HarmonicTransfer tr = estimateHarmonicTransfer(u, y, per_rev, 0.0, 4);
  EXPECT_NEAR(tr.magnitude, std::abs(expected), 1e-6 * std::abs(expected));
  EXPECT_NEAR(tr.phase_rad, std::arg(expected), 1e-6);
  std::ostringstream err;
  err << std::abs(tr.gain - expected) / std::abs(expected);
  RecordProperty("gain_error", err.str());
}

TEST(Harmonics, AccumulatorMatchesBatchProjection) {
  const std::size_t per_rev = 36;
  HarmonicAccumulator acc(3, per_rev);
  std::vector<double> x;
  int completed = 0;
  for (std::size_t k = 0; k < 2 * per_rev; ++k) {
    const double psi = 1.0 + 2.0 * kPi * static_cast<double>(k) / static_cast<double>(per_rev);
    const double v = std::cos(3.0 * psi + 0.2) + 0.1 * static_cast<double>(k);
    x.push_back(v);
    if (const auto c = acc.add(psi, v)) {
      ++completed;
      const std::vector<double> rev(x.end() - static_cast<long>(per_rev), x.end());
      const auto batch = fourierProjection(
          rev, per_rev, psi - 2.0 * kPi * static_cast<double>(per_rev - 1) / static_cast<double>(per_rev), 3);
      EXPECT_NEAR(c->cos_coeff, batch.cos_coeff, 1e-12);
      EXPECT_NEAR(c->sin_coeff, batch.sin_coeff, 1e-12);
    }
  }
  EXPECT_EQ(completed, 2);
}

}  // namespace
}  // namespace swashplate::control
