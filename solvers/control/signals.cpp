// CONTROL: signal generators. See signals.hpp.
#include "solvers/control/signals.hpp"

#include "solvers/control/check.hpp"

#include <cmath>
#include <numbers>

namespace swashplate::control {

using detail::finite;
using detail::require;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

void validate(const ChirpSignal& s) {
  require(finite(s.duration_s) && s.duration_s > 0.0, "chirp duration must be > 0");
  require(finite(s.f0_hz) && finite(s.f1_hz), "chirp frequencies must be finite");
  if (s.sweep == ChirpSweep::Logarithmic) require(s.f0_hz > 0.0 && s.f1_hz > 0.0, "log chirp needs f0, f1 > 0");
}

double phaseAt(const ChirpSignal& s, double tau) {
  const double T = s.duration_s;
  if (s.sweep == ChirpSweep::Linear) return kTwoPi * (s.f0_hz * tau + (s.f1_hz - s.f0_hz) * tau * tau / (2.0 * T));
  const double log_ratio = std::log(s.f1_hz / s.f0_hz);
  if (log_ratio == 0.0) return kTwoPi * s.f0_hz * tau;
  // expm1 keeps the phase accurate near tau = 0, where (k^x - 1) would cancel.
  return kTwoPi * s.f0_hz * T * std::expm1(log_ratio * tau / T) / log_ratio;
}
}  // namespace

double evaluate(const StepSignal& s, double t_s) { return t_s >= s.start_s ? s.offset + s.amplitude : s.offset; }

double evaluate(const RampSignal& s, double t_s) {
  require(s.end_s >= s.start_s, "ramp end must not precede its start");
  if (t_s < s.start_s) return s.offset;
  const double t = t_s < s.end_s ? t_s : s.end_s;
  return s.offset + s.slope_per_s * (t - s.start_s);
}

double evaluate(const DoubletSignal& s, double t_s) {
  require(finite(s.width_s) && s.width_s > 0.0, "doublet width must be > 0");
  const double tau = t_s - s.start_s;
  if (tau < 0.0 || tau >= 2.0 * s.width_s) return 0.0;
  return tau < s.width_s ? s.amplitude : -s.amplitude;
}

double evaluate(const ChirpSignal& s, double t_s) {
  validate(s);
  const double tau = t_s - s.start_s;
  if (tau < 0.0 || tau > s.duration_s) return 0.0;
  return s.amplitude * std::sin(phaseAt(s, tau));
}

double chirpPhase(const ChirpSignal& s, double t_s) {
  validate(s);
  return phaseAt(s, t_s - s.start_s);
}

double chirpFrequency(const ChirpSignal& s, double t_s) {
  validate(s);
  const double tau = t_s - s.start_s;
  if (s.sweep == ChirpSweep::Linear) return s.f0_hz + (s.f1_hz - s.f0_hz) * tau / s.duration_s;
  return s.f0_hz * std::pow(s.f1_hz / s.f0_hz, tau / s.duration_s);
}

double evaluate(const MultisineSignal& s, double t_s) {
  require(s.amplitudes.size() == s.frequencies_hz.size() && s.phases_rad.size() == s.frequencies_hz.size(),
          "multisine needs one amplitude and phase per frequency");
  if (t_s < s.start_s) return 0.0;
  const double tau = t_s - s.start_s;
  double sum = 0.0;
  for (std::size_t k = 0; k < s.frequencies_hz.size(); ++k) {
    sum += s.amplitudes[k] * std::cos(kTwoPi * s.frequencies_hz[k] * tau + s.phases_rad[k]);
  }
  return sum;
}

std::vector<double> schroederPhases(const std::vector<double>& amplitudes) {
  double total = 0.0;
  for (double a : amplitudes) total += a * a;
  require(total > 0.0 && finite(total), "Schroeder phases need non-zero finite amplitudes");
  std::vector<double> phases(amplitudes.size());
  for (std::size_t k = 0; k < amplitudes.size(); ++k) {
    double sum = 0.0;
    for (std::size_t l = 0; l < k; ++l) sum += static_cast<double>(k - l) * amplitudes[l] * amplitudes[l] / total;
    phases[k] = -kTwoPi * sum;
  }
  return phases;
}

MultisineSignal schroederMultisine(double base_hz, std::size_t count, double rms, double start_s) {
  require(finite(base_hz) && base_hz > 0.0, "multisine base frequency must be > 0");
  require(count >= 1, "multisine needs at least one component");
  require(finite(rms) && rms >= 0.0, "multisine rms must be >= 0");
  MultisineSignal s;
  s.start_s = start_s;
  // Each cosine contributes A^2/2 to the mean square.
  const double amplitude = rms * std::sqrt(2.0 / static_cast<double>(count));
  for (std::size_t k = 1; k <= count; ++k) {
    s.frequencies_hz.push_back(base_hz * static_cast<double>(k));
    s.amplitudes.push_back(amplitude);
  }
  s.phases_rad = amplitude > 0.0 ? schroederPhases(s.amplitudes) : std::vector<double>(count, 0.0);
  return s;
}

}  // namespace swashplate::control
