#pragma once
// CONTROL: swashplate mixing and open-loop individual-blade / higher-harmonic pitch inputs.
//
// Sign convention (Johnson, "Helicopter Theory"; the blade-pitch convention of seeds 000 and 003):
//   psi      rotor azimuth, rad, measured in the direction of rotation from the downstream (tail) position:
//            psi = 0 blade over the tail, psi = pi/2 advancing side, psi = pi over the nose.
//   psi_b    azimuth of blade b = 0..N-1: psi_b = psi + 2 pi b / N (blade 0 is the reference blade).
//   theta_b  pitch of blade b, rad, positive nose up (leading edge up):
//            theta_b = theta_0 + theta_1c cos psi_b + theta_1s sin psi_b.
//   So theta_1c > 0 puts maximum pitch over the tail, theta_1s > 0 on the advancing side. In hover without
//   hinge offset the flap response lags 90 deg (beta_1c = -theta_1s, beta_1s = theta_1c): theta_1s > 0
//   tilts the disk aft, theta_1c > 0 toward the retreating side.
//
// Individual blade control adds per blade A cos(n psi_b - phi): amplitude A (rad), harmonic n (per rev),
// phase phi (rad; the input peaks at psi_b = phi / n). For n = N (e.g. 4/rev on a 4-bladed rotor) every
// blade sees the same signal: the "collective" N/rev IBC of seed 004 (0.2 deg, mu = 0.26, phase sweep).

#include <cstddef>
#include <span>
#include <vector>

namespace swashplate::control {

struct SwashplateCommand {
  double collective_rad = 0.0;  // theta_0
  double cyclic_cos_rad = 0.0;  // theta_1c
  double cyclic_sin_rad = 0.0;  // theta_1s
};

// psi + 2 pi b / N (not wrapped). Throws std::invalid_argument unless 0 <= blade < num_blades.
[[nodiscard]] double bladeAzimuth(double psi_rad, std::size_t blade, std::size_t num_blades);

// theta_0 + theta_1c cos psi_b + theta_1s sin psi_b.
[[nodiscard]] double bladePitch(const SwashplateCommand& command, double psi_b_rad);

// Pitch of every blade at rotor azimuth psi; pitches.size() is the blade count (>= 1).
void mixBladePitches(const SwashplateCommand& command, double psi_rad, std::span<double> pitches_rad);
[[nodiscard]] std::vector<double> mixBladePitches(const SwashplateCommand& command, double psi_rad,
                                                  std::size_t num_blades);

// Inverse (multiblade coordinate transform) for N >= 3 blades:
//   theta_0 = mean theta_b, theta_1c = 2/N sum theta_b cos psi_b, theta_1s = 2/N sum theta_b sin psi_b.
// Exact for pitches produced by mixBladePitches (IBC harmonics n with n != 0, 1 mod N vanish; for n = N
// they alias into theta_0, as they physically do). Throws std::invalid_argument for N < 3.
[[nodiscard]] SwashplateCommand demixBladePitches(std::span<const double> pitches_rad, double psi_rad);

struct IbcHarmonic {
  double amplitude_rad = 0.0;  // A
  int harmonic = 0;            // n, per rev (>= 0)
  double phase_rad = 0.0;      // phi
};

// A cos(n psi_b - phi).
[[nodiscard]] double ibcPitch(const IbcHarmonic& input, double psi_b_rad);

// Sum of several harmonics (e.g. 3, 4, 5/rev on a 4-bladed rotor).
[[nodiscard]] double ibcPitch(std::span<const IbcHarmonic> inputs, double psi_b_rad);

// Cos/sin form used by the closed-loop HHC: per harmonic pair k (n_k = harmonics[k])
//   theta_b += c_k cos(n_k psi_b) + s_k sin(n_k psi_b),  coefficients = [c_0, s_0, c_1, s_1, ...] (rad).
// Equivalent to IbcHarmonic{A = hypot(c, s), n, phi = atan2(s, c)}. Throws on size mismatch.
[[nodiscard]] double harmonicPitch(std::span<const int> harmonics, std::span<const double> coefficients_rad,
                                   double psi_b_rad);

// Phase sweep as in seed 004: the phase steps by phase_step every dwell_revolutions revolutions,
// num_steps times, starting at phase_start, then stays at the last phase. Pure function of the
// UNWRAPPED azimuth; revolution count starts at psi = start_psi_rad.
struct IbcPhaseSweep {
  double amplitude_rad = 0.0;      // A
  int harmonic = 0;                // n
  double phase_start_rad = 0.0;    // phi at the first dwell
  double phase_step_rad = 0.0;     // phi increment per dwell
  unsigned dwell_revolutions = 1;  // >= 1; the first revolutions of a dwell are the transient to discard
  unsigned num_steps = 1;          // dwells, >= 1
  double start_psi_rad = 0.0;      // azimuth where the sweep starts (input 0 before it)
};

// Index of the current dwell (0..num_steps-1), or -1 before the start.
[[nodiscard]] long phaseSweepIndex(const IbcPhaseSweep& sweep, double psi_rad);
// Phase of the current dwell (rad); phase_start before the start.
[[nodiscard]] double phaseSweepPhase(const IbcPhaseSweep& sweep, double psi_rad);
// A cos(n psi_b - phi(psi)); 0 before the start.
[[nodiscard]] double phaseSweepPitch(const IbcPhaseSweep& sweep, double psi_rad, std::size_t blade,
                                     std::size_t num_blades);

}  // namespace swashplate::control
