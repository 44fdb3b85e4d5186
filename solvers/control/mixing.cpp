// CONTROL: swashplate mixing and open-loop IBC. See mixing.hpp.
#include "solvers/control/mixing.hpp"

#include "solvers/control/check.hpp"

#include <cmath>
#include <numbers>

namespace swashplate::control {

using detail::finite;
using detail::require;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

double bladeAzimuth(double psi_rad, std::size_t blade, std::size_t num_blades) {
  require(num_blades >= 1 && blade < num_blades, "blade index must be < number of blades");
  return psi_rad + kTwoPi * static_cast<double>(blade) / static_cast<double>(num_blades);
}

double bladePitch(const SwashplateCommand& c, double psi_b_rad) {
  return c.collective_rad + c.cyclic_cos_rad * std::cos(psi_b_rad) + c.cyclic_sin_rad * std::sin(psi_b_rad);
}

void mixBladePitches(const SwashplateCommand& command, double psi_rad, std::span<double> pitches_rad) {
  const std::size_t n = pitches_rad.size();
  require(n >= 1, "mixBladePitches needs at least one blade");
  for (std::size_t b = 0; b < n; ++b) pitches_rad[b] = bladePitch(command, bladeAzimuth(psi_rad, b, n));
}

std::vector<double> mixBladePitches(const SwashplateCommand& command, double psi_rad, std::size_t num_blades) {
  std::vector<double> pitches(num_blades);
  mixBladePitches(command, psi_rad, pitches);
  return pitches;
}

SwashplateCommand demixBladePitches(std::span<const double> pitches_rad, double psi_rad) {
  const std::size_t n = pitches_rad.size();
  // With fewer than 3 blades cos/sin over the blades are not orthogonal: cyclic is not observable.
  require(n >= 3, "demixBladePitches needs at least 3 blades");
  SwashplateCommand c;
  for (std::size_t b = 0; b < n; ++b) {
    const double psi_b = bladeAzimuth(psi_rad, b, n);
    c.collective_rad += pitches_rad[b];
    c.cyclic_cos_rad += pitches_rad[b] * std::cos(psi_b);
    c.cyclic_sin_rad += pitches_rad[b] * std::sin(psi_b);
  }
  const double nb = static_cast<double>(n);
  c.collective_rad /= nb;
  c.cyclic_cos_rad *= 2.0 / nb;
  c.cyclic_sin_rad *= 2.0 / nb;
  return c;
}

double ibcPitch(const IbcHarmonic& input, double psi_b_rad) {
  require(input.harmonic >= 0, "IBC harmonic must be >= 0");
  return input.amplitude_rad * std::cos(static_cast<double>(input.harmonic) * psi_b_rad - input.phase_rad);
}

double ibcPitch(std::span<const IbcHarmonic> inputs, double psi_b_rad) {
  double sum = 0.0;
  for (const auto& input : inputs) sum += ibcPitch(input, psi_b_rad);
  return sum;
}

double harmonicPitch(std::span<const int> harmonics, std::span<const double> coefficients_rad, double psi_b_rad) {
  require(coefficients_rad.size() == 2 * harmonics.size(), "harmonicPitch needs 2 coefficients per harmonic");
  double sum = 0.0;
  for (std::size_t k = 0; k < harmonics.size(); ++k) {
    require(harmonics[k] >= 0, "IBC harmonic must be >= 0");
    const double arg = static_cast<double>(harmonics[k]) * psi_b_rad;
    sum += coefficients_rad[2 * k] * std::cos(arg) + coefficients_rad[2 * k + 1] * std::sin(arg);
  }
  return sum;
}

long phaseSweepIndex(const IbcPhaseSweep& sweep, double psi_rad) {
  require(sweep.dwell_revolutions >= 1 && sweep.num_steps >= 1, "phase sweep needs dwell >= 1 and steps >= 1");
  require(finite(psi_rad), "phase sweep azimuth must be finite");
  const double revs = (psi_rad - sweep.start_psi_rad) / kTwoPi;
  if (revs < 0.0) return -1;
  // 1e-9 rev: an azimuth accumulated step by step may land a hair short of a dwell boundary.
  const double dwell = std::floor((revs + 1e-9) / static_cast<double>(sweep.dwell_revolutions));
  const double last = static_cast<double>(sweep.num_steps - 1);
  return static_cast<long>(dwell < last ? dwell : last);
}

double phaseSweepPhase(const IbcPhaseSweep& sweep, double psi_rad) {
  const long index = phaseSweepIndex(sweep, psi_rad);
  return sweep.phase_start_rad + sweep.phase_step_rad * static_cast<double>(index < 0 ? 0 : index);
}

double phaseSweepPitch(const IbcPhaseSweep& sweep, double psi_rad, std::size_t blade, std::size_t num_blades) {
  if (phaseSweepIndex(sweep, psi_rad) < 0) return 0.0;
  const IbcHarmonic h{sweep.amplitude_rad, sweep.harmonic, phaseSweepPhase(sweep, psi_rad)};
  return ibcPitch(h, bladeAzimuth(psi_rad, blade, num_blades));
}

}  // namespace swashplate::control
