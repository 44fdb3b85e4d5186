// CONTROL: harmonic analysis. See harmonic_estimator.hpp.
#include "solvers/control/harmonic_estimator.hpp"

#include "solvers/control/check.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace swashplate::control {

using detail::finite;
using detail::require;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

HarmonicCoefficients project(std::span<const double> samples, std::span<const double> azimuth, int harmonic) {
  const double n = static_cast<double>(harmonic);
  double sc = 0.0;
  double ss = 0.0;
  double s0 = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    sc += samples[k] * std::cos(n * azimuth[k]);
    ss += samples[k] * std::sin(n * azimuth[k]);
    s0 += samples[k];
  }
  const double m = static_cast<double>(samples.size());
  if (harmonic == 0) return {s0 / m, 0.0};
  return {2.0 * sc / m, 2.0 * ss / m};
}

void checkGrid(std::size_t m, std::span<const double> azimuth, int harmonic) {
  require(harmonic >= 0, "harmonic must be >= 0");
  require(m >= 1 && azimuth.size() == m, "samples and azimuths must have the same, non-zero size");
  require(m >= 2 || harmonic == 0, "a harmonic needs at least 2 samples");
  if (m == 1) return;
  const double dpsi = (azimuth[m - 1] - azimuth[0]) / static_cast<double>(m - 1);
  require(finite(dpsi) && dpsi != 0.0, "azimuths must be finite and distinct");
  for (std::size_t k = 1; k < m; ++k) {
    const double expected = azimuth[0] + dpsi * static_cast<double>(k);
    require(std::abs(azimuth[k] - expected) <= 1e-9 * kTwoPi, "azimuths must be uniformly spaced");
  }
  // Whole revolutions: otherwise the harmonics are not orthogonal and leak into each other.
  const double revs = std::abs(dpsi) * static_cast<double>(m) / kTwoPi;
  require(std::abs(revs - std::round(revs)) <= 1e-9 && std::round(revs) >= 1.0,
          "samples must span a whole number of revolutions");
  const double per_rev = static_cast<double>(m) / std::round(revs);
  require(per_rev > 2.0 * harmonic, "fewer than 2 samples per period of the harmonic (aliased)");
}

std::vector<double> uniformGrid(std::size_t m, std::size_t samples_per_rev, double psi0) {
  require(samples_per_rev >= 1 && m % samples_per_rev == 0 && m >= 1,
          "sample count must be a non-zero multiple of samples_per_rev");
  std::vector<double> psi(m);
  for (std::size_t k = 0; k < m; ++k) {
    // Computed from the index, not accumulated, so the grid is exactly uniform to round-off.
    psi[k] = psi0 + kTwoPi * static_cast<double>(k) / static_cast<double>(samples_per_rev);
  }
  return psi;
}

HarmonicTransfer transfer(const HarmonicCoefficients& in, const HarmonicCoefficients& out) {
  require(in.amplitude() > 1e-300, "actuator has no content at this harmonic");
  const std::complex<double> h = out.phasor() / in.phasor();
  return {h, std::abs(h), std::arg(h), in, out};
}
}  // namespace

HarmonicCoefficients fourierProjection(std::span<const double> samples, std::span<const double> azimuth_rad,
                                       int harmonic) {
  checkGrid(samples.size(), azimuth_rad, harmonic);
  return project(samples, azimuth_rad, harmonic);
}

HarmonicCoefficients fourierProjection(std::span<const double> samples, std::size_t samples_per_rev, double psi0_rad,
                                       int harmonic) {
  const std::vector<double> psi = uniformGrid(samples.size(), samples_per_rev, psi0_rad);
  return fourierProjection(samples, psi, harmonic);
}

HarmonicTransfer estimateHarmonicTransfer(std::span<const double> actuator, std::span<const double> sensor,
                                          std::span<const double> azimuth_rad, int harmonic) {
  require(actuator.size() == sensor.size(), "actuator and sensor histories must have the same length");
  return transfer(fourierProjection(actuator, azimuth_rad, harmonic), fourierProjection(sensor, azimuth_rad, harmonic));
}

HarmonicTransfer estimateHarmonicTransfer(std::span<const double> actuator, std::span<const double> sensor,
                                          std::size_t samples_per_rev, double psi0_rad, int harmonic) {
  require(actuator.size() == sensor.size(), "actuator and sensor histories must have the same length");
  const std::vector<double> psi = uniformGrid(actuator.size(), samples_per_rev, psi0_rad);
  return estimateHarmonicTransfer(actuator, sensor, psi, harmonic);
}

// ---------------------------------------------------------------------------------------------------
// HarmonicAccumulator

HarmonicAccumulator::HarmonicAccumulator(int harmonic, std::size_t samples_per_rev)
    : harmonic_(harmonic), samples_per_rev_(samples_per_rev) {
  require(harmonic >= 0, "harmonic must be >= 0");
  require(samples_per_rev > 2 * static_cast<std::size_t>(harmonic), "fewer than 2 samples per period (aliased)");
}

std::optional<HarmonicCoefficients> HarmonicAccumulator::add(double psi_rad, double value) {
  const double n = static_cast<double>(harmonic_);
  state_.sum_cos += value * std::cos(n * psi_rad);
  state_.sum_sin += value * std::sin(n * psi_rad);
  state_.sum += value;
  if (++state_.count < samples_per_rev_) return std::nullopt;
  const double m = static_cast<double>(state_.count);
  const HarmonicCoefficients c = harmonic_ == 0
                                     ? HarmonicCoefficients{state_.sum / m, 0.0}
                                     : HarmonicCoefficients{2.0 * state_.sum_cos / m, 2.0 * state_.sum_sin / m};
  state_ = {};
  return c;
}

}  // namespace swashplate::control
