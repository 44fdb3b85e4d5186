#pragma once
// CONTROL: harmonic (N/rev) analysis by Fourier projection over whole revolutions.
//
// For samples x_k at azimuths psi_k uniformly spaced over an integer number of revolutions (M samples):
//   a = 2/M sum x_k cos(n psi_k),  b = 2/M sum x_k sin(n psi_k)     (n >= 1; for n = 0: a = mean, b = 0)
// so x(psi) = a cos(n psi) + b sin(n psi) + (other harmonics). This discrete projection is EXACT for every
// harmonic below the Nyquist limit (M > 2 n_max): the other harmonics are orthogonal on the grid.
// Phasor X = a - i b, so x = |X| cos(n psi + arg X).
//
// Transfer: H = Y / U (complex), the N/rev gain |H| and phase arg H (rad, > 0 = output leads input) from
// actuator u to sensor y. Both histories must be sampled on the same azimuths and be in steady state.

#include <complex>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace swashplate::control {

struct HarmonicCoefficients {
  double cos_coeff = 0.0;  // a, signal unit
  double sin_coeff = 0.0;  // b, signal unit
  [[nodiscard]] std::complex<double> phasor() const { return {cos_coeff, -sin_coeff}; }
  [[nodiscard]] double amplitude() const { return std::abs(phasor()); }
  [[nodiscard]] double phase_rad() const { return std::arg(phasor()); }
};

struct HarmonicTransfer {
  std::complex<double> gain;    // Y / U, sensor unit per actuator unit
  double magnitude;             // |H|
  double phase_rad;             // arg H, in (-pi, pi]
  HarmonicCoefficients input;   // actuator harmonic
  HarmonicCoefficients output;  // sensor harmonic
};

// azimuth_rad: the samples' azimuths (any offset, unwrapped or not); they must be uniformly spaced and
// span whole revolutions, i.e. M * dpsi = 2 pi * revolutions within 1e-9 rev. Throws
// std::invalid_argument otherwise, or if M <= 2 n (aliased), or sizes differ.
[[nodiscard]] HarmonicCoefficients fourierProjection(std::span<const double> samples,
                                                     std::span<const double> azimuth_rad, int harmonic);

// Convenience for the common uniform case: psi_k = psi0 + 2 pi k / samples_per_rev; samples.size() must be
// a multiple of samples_per_rev.
[[nodiscard]] HarmonicCoefficients fourierProjection(std::span<const double> samples, std::size_t samples_per_rev,
                                                     double psi0_rad, int harmonic);

// Throws std::invalid_argument if the actuator harmonic is zero (below 1e-300): no transfer is defined.
[[nodiscard]] HarmonicTransfer estimateHarmonicTransfer(std::span<const double> actuator,
                                                        std::span<const double> sensor,
                                                        std::span<const double> azimuth_rad, int harmonic);
[[nodiscard]] HarmonicTransfer estimateHarmonicTransfer(std::span<const double> actuator,
                                                        std::span<const double> sensor, std::size_t samples_per_rev,
                                                        double psi0_rad, int harmonic);

// Streaming projection for in-the-loop use (HHC): feed one sample per coupling step, with a fixed
// number of samples per revolution; every samples_per_rev samples it returns the coefficients of that
// revolution and restarts. The azimuth of each sample is passed in (it need not start at 0).
class HarmonicAccumulator {
 public:
  struct State {
    double sum_cos = 0.0;
    double sum_sin = 0.0;
    double sum = 0.0;
    std::uint64_t count = 0;
    bool operator==(const State&) const = default;
  };

  HarmonicAccumulator(int harmonic, std::size_t samples_per_rev);

  std::optional<HarmonicCoefficients> add(double psi_rad, double value);

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }

 private:
  int harmonic_;
  std::size_t samples_per_rev_;
  State state_;
};

}  // namespace swashplate::control
