#pragma once
// CONTROL: rotor-speed governor after Elliott, "ADAMS analysis of a variable-speed rotor" (seed 003),
// equations 1 to 3:
//
//   x1' = a (Omega - x1)                      rpm smoother, a = 10 rad/s in the paper
//   x2' = Omega_c - x1                        integral of the speed error (rad)
//   Q   = Kp (b Omega_c - x1) + Ki x2         shaft torque, clamped to [Q_min, Q_max]
//
// (the paper writes x2' = (100/pi)(Omega_c - x1) and Q = 25000 (Omega_c - x1) + 375 x2 in ft-lbf, so its
// effective Ki is 375 * 100/pi ft-lbf/rad; the OCR of "100/pi" is uncertain). b is a set-point weight
// (1 in the paper). Q may be negative (the paper's drive both motors and brakes); limits are configurable.
//
// Units: SI. Omega in rad/s, Q in N m, x2 in rad, inertia in kg m^2.
//
// Discretization per step(dt): x1 <- exact low-pass of the measured Omega; e = Omega_c - x1;
// Q = clamp(Kp (b Omega_c - x1) + Ki x2); x2 += e dt unless clamping anti-windup freezes it; then an
// optional torque rate limit. The governor never sees Q_aero; it only regulates speed. The slew limit
// sits downstream of the anti-windup (the integrator only knows the torque limits), so keep it fast
// compared with the loop or expect some windup while slewing.

#include "solvers/control/blocks.hpp"

namespace swashplate::control {

struct GovernorConfig {
  // rad/s, a in x1' = a (Omega - x1). 0 means NO filter (x1 = Omega), not a frozen x1.
  double filter_bandwidth_rad_s = 10.0;
  double kp_nm_per_rad_s = 0.0;                 // N m per rad/s
  double ki_nm_per_rad = 0.0;                   // N m per rad (of integrated speed error)
  double setpoint_weight = 1.0;                 // b, dimensionless
  double torque_min_nm = -kInfinity;            // N m
  double torque_max_nm = kInfinity;             // N m
  double torque_rate_max_nm_per_s = kInfinity;  // N m/s, engine/drive slew limit (both directions)
};

// The paper's values converted to SI (1 ft-lbf = 1.3558179483314004 N m): Kp = 25000 ft-lbf s/rad,
// Ki = 375 * 100/pi ft-lbf/rad, a = 10 rad/s, unlimited torque. They suit the paper's ~30,000 lb-thrust,
// 5 x 164 lb blade rotor; scale with designGovernorGains() for another shaft.
[[nodiscard]] GovernorConfig adamsPaperGovernor();

// Tuning rule. Linearize the shaft about the operating speed Omega0:
//   I dOmega' = dQ_engine - D dOmega,   D = dQ_aero/dOmega (N m s/rad, > 0 is stabilizing; for a rotor at
//   fixed pitch Q_aero ~ Omega^2 so D ~ 2 Q0/Omega0).
// With the filter (pole at -a) the loop is third order:
//   I s^3 + (D + I a) s^2 + a (D + Kp) s + a Ki = 0.
// Place a dominant pair (wn, zeta) and let the third pole p3 fall where the filter puts it:
//   p3 = a + D/I - 2 zeta wn,   Kp = I (wn^2 + 2 zeta wn p3)/a - D,   Ki = I wn^2 p3 / a.
// For a -> inf (no filter) this is the textbook PI rule Kp = 2 zeta wn I - D, Ki = I wn^2. The speed
// response to a set-point step is then
//   Omega/Omega_c = (b Kp s + Ki)(s + a) / (I (s^2 + 2 zeta wn s + wn^2)(s + p3))
// (without filter: (b Kp s + Ki) / (I (s^2 + 2 zeta wn s + wn^2))). The zero at -Ki/(b Kp) adds overshoot
// over the pure second-order value exp(-pi zeta / sqrt(1 - zeta^2)); b = 0 removes it.
// Requirement: p3 > 0, i.e. a + D/I > 2 zeta wn (the filter must be faster than the loop); for the pair to
// dominate take p3 >~ 3 zeta wn. Throws std::invalid_argument otherwise (p3 <= 0) or on bad inputs.
struct GovernorDesign {
  double shaft_inertia_kg_m2;            // I, kg m^2 (rotor + drive referred to the rotor shaft)
  double aero_damping_nm_s_per_rad;      // D = dQ_aero/dOmega, N m s/rad
  double bandwidth_rad_s;                // wn, rad/s, natural frequency of the dominant pair
  double damping_ratio;                  // zeta, > 0
  double filter_bandwidth_rad_s = 10.0;  // a, rad/s; 0 = no filter (p3 is then absent)
};

struct GovernorGains {
  double kp_nm_per_rad_s;   // N m per rad/s
  double ki_nm_per_rad;     // N m per rad
  double third_pole_rad_s;  // p3 (rad/s, closed-loop pole at -p3); 0 when there is no filter
};

[[nodiscard]] GovernorGains designGovernorGains(const GovernorDesign& design);

class Governor {
 public:
  struct State {
    LowPass::State filter;    // x1, rad/s
    PiController::State pi;   // x2 (rad) and saturation flag
    RateLimiter::State rate;  // last torque, N m
    bool initialized = false;
    bool operator==(const State&) const = default;
  };

  explicit Governor(GovernorConfig config);

  // Bumpless start at measured speed omega with torque trim_torque (N m): x1 = omega, x2 such that
  // Q = trim_torque for the current set point omega_command. Without it, the first step() sets x1 to
  // the measured speed and x2 = 0.
  void initialize(double omega_rad_s, double omega_command_rad_s, double trim_torque_nm);

  // One coupling/sample step: returns the torque (N m) to hold over the next dt_s.
  double step(double dt_s, double omega_rad_s, double omega_command_rad_s);

  [[nodiscard]] double filteredSpeed() const { return filter_.output(); }  // x1, rad/s
  [[nodiscard]] double integralState() const { return pi_.integral(); }    // x2, rad
  [[nodiscard]] double torque() const { return rate_.output(); }           // N m
  [[nodiscard]] bool saturated() const { return pi_.saturated(); }

  [[nodiscard]] State save() const { return {filter_.save(), pi_.save(), rate_.save(), initialized_}; }
  void restore(const State& state);
  [[nodiscard]] const GovernorConfig& config() const { return config_; }

 private:
  GovernorConfig config_;
  LowPass filter_;
  PiController pi_;
  RateLimiter rate_;
  bool initialized_ = false;
};

}  // namespace swashplate::control
