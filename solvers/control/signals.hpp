#pragma once
// CONTROL: test-input signal generators. Every generator is a pure function of time (s): no state, so a
// restarted or checkpointed run reproduces its input exactly. Amplitudes carry the unit of the driven
// channel (rad for pitch inputs, N m for torque...). Frequencies in Hz.

#include <cstddef>
#include <vector>

namespace swashplate::control {

// offset + amplitude for t >= start (t < start: offset).
struct StepSignal {
  double start_s = 0.0;
  double amplitude = 1.0;
  double offset = 0.0;
};

// offset + slope (t - start) for start <= t < end, held at the end value after end, offset before start.
struct RampSignal {
  double start_s = 0.0;
  double slope_per_s = 1.0;  // unit/s
  double end_s = 1e300;      // s, ramp holds after this
  double offset = 0.0;
};

// +amplitude on [start, start + width), -amplitude on [start + width, start + 2 width), else 0.
struct DoubletSignal {
  double start_s = 0.0;
  double width_s = 1.0;  // s, > 0 (half of the doublet)
  double amplitude = 1.0;
};

enum class ChirpSweep { Linear, Logarithmic };

// amplitude sin(phase(t - start)) on [start, start + duration], 0 outside; instantaneous frequency
//   linear:       f(tau) = f0 + (f1 - f0) tau / T,   phase = 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T))
//   logarithmic:  f(tau) = f0 (f1/f0)^(tau/T),       phase = 2 pi f0 T ((f1/f0)^(tau/T) - 1) / ln(f1/f0)
// (f0, f1 > 0 for the logarithmic sweep; f0 == f1 degenerates to a sine).
struct ChirpSignal {
  double start_s = 0.0;
  double duration_s = 1.0;  // T, > 0
  double f0_hz = 1.0;
  double f1_hz = 10.0;
  double amplitude = 1.0;
  ChirpSweep sweep = ChirpSweep::Linear;
};

// sum_k amplitude_k cos(2 pi f_k (t - start) + phase_k) for t >= start, 0 before.
struct MultisineSignal {
  double start_s = 0.0;
  std::vector<double> frequencies_hz;
  std::vector<double> amplitudes;
  std::vector<double> phases_rad;
};

[[nodiscard]] double evaluate(const StepSignal& s, double t_s);
[[nodiscard]] double evaluate(const RampSignal& s, double t_s);
[[nodiscard]] double evaluate(const DoubletSignal& s, double t_s);
[[nodiscard]] double evaluate(const ChirpSignal& s, double t_s);
[[nodiscard]] double evaluate(const MultisineSignal& s, double t_s);

// Phase of the chirp (rad) at t (the argument of the sine), also outside the active window.
[[nodiscard]] double chirpPhase(const ChirpSignal& s, double t_s);

// Instantaneous frequency of the chirp (Hz) at t, for checks and for labelling response data.
[[nodiscard]] double chirpFrequency(const ChirpSignal& s, double t_s);

// Schroeder phases for component powers p_k = A_k^2/2 normalised to sum 1 (k = 1..K):
//   phi_k = -2 pi sum_{l<k} (k - l) p_l,  which for equal amplitudes is phi_k = -pi k (k - 1) / K.
// They keep the crest factor low (about 1.7 instead of sqrt(2K) with zero phases).
[[nodiscard]] std::vector<double> schroederPhases(const std::vector<double>& amplitudes);

// K harmonics f_k = k * base_hz (k = 1..K), equal amplitudes chosen so the signal RMS is rms, Schroeder
// phases. Periodic with period 1/base_hz, so whole periods give leakage-free spectra.
[[nodiscard]] MultisineSignal schroederMultisine(double base_hz, std::size_t count, double rms, double start_s = 0.0);

}  // namespace swashplate::control
