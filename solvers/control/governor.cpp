// CONTROL: rotor-speed governor. See governor.hpp.
#include "solvers/control/governor.hpp"

#include "solvers/control/check.hpp"

#include <numbers>

namespace swashplate::control {

using detail::finite;
using detail::notNan;
using detail::require;

namespace {
constexpr double kNewtonMetrePerFootPound = 1.3558179483314004;

void validate(const GovernorConfig& c) {
  require(finite(c.filter_bandwidth_rad_s) && c.filter_bandwidth_rad_s >= 0.0,
          "governor filter bandwidth must be finite and >= 0");
  require(finite(c.kp_nm_per_rad_s) && finite(c.ki_nm_per_rad), "governor gains must be finite");
  require(finite(c.setpoint_weight), "governor set-point weight must be finite");
  require(notNan(c.torque_min_nm) && notNan(c.torque_max_nm) && c.torque_min_nm <= c.torque_max_nm,
          "governor torque limits must satisfy min <= max");
  require(notNan(c.torque_rate_max_nm_per_s) && c.torque_rate_max_nm_per_s > 0.0,
          "governor torque rate limit must be > 0");
}
}  // namespace

GovernorConfig adamsPaperGovernor() {
  GovernorConfig c;
  c.filter_bandwidth_rad_s = 10.0;
  c.kp_nm_per_rad_s = 25000.0 * kNewtonMetrePerFootPound;
  c.ki_nm_per_rad = 375.0 * 100.0 / std::numbers::pi * kNewtonMetrePerFootPound;
  return c;
}

GovernorGains designGovernorGains(const GovernorDesign& d) {
  require(finite(d.shaft_inertia_kg_m2) && d.shaft_inertia_kg_m2 > 0.0, "governor design: inertia must be > 0");
  require(finite(d.aero_damping_nm_s_per_rad), "governor design: aero damping must be finite");
  require(finite(d.bandwidth_rad_s) && d.bandwidth_rad_s > 0.0, "governor design: bandwidth must be > 0");
  require(finite(d.damping_ratio) && d.damping_ratio > 0.0, "governor design: damping ratio must be > 0");
  require(finite(d.filter_bandwidth_rad_s) && d.filter_bandwidth_rad_s >= 0.0,
          "governor design: filter bandwidth must be finite and >= 0");
  const double inertia = d.shaft_inertia_kg_m2;
  const double damping = d.aero_damping_nm_s_per_rad;
  const double wn = d.bandwidth_rad_s;
  const double zeta = d.damping_ratio;
  const double a = d.filter_bandwidth_rad_s;
  if (a == 0.0) {
    return {2.0 * zeta * wn * inertia - damping, inertia * wn * wn, 0.0};
  }
  // The filter fixes the sum of the closed-loop poles (trace), so the third pole is not free.
  const double p3 = a + damping / inertia - 2.0 * zeta * wn;
  require(p3 > 0.0, "governor design: filter too slow for the requested bandwidth (need a + D/I > 2 zeta wn)");
  return {inertia * (wn * wn + 2.0 * zeta * wn * p3) / a - damping, inertia * wn * wn * p3 / a, p3};
}

namespace {
LowPass::Config filterConfig(const GovernorConfig& c) {
  validate(c);
  return {c.filter_bandwidth_rad_s > 0.0 ? 1.0 / c.filter_bandwidth_rad_s : 0.0};
}
}  // namespace

Governor::Governor(GovernorConfig config)
    : config_(config),
      filter_(filterConfig(config)),
      pi_(PiController::Config{config.kp_nm_per_rad_s, config.ki_nm_per_rad, config.torque_min_nm,
                               config.torque_max_nm}),
      rate_(RateLimiter::Config{config.torque_rate_max_nm_per_s, config.torque_rate_max_nm_per_s}) {}

void Governor::initialize(double omega_rad_s, double omega_command_rad_s, double trim_torque_nm) {
  require(finite(omega_rad_s) && finite(omega_command_rad_s) && finite(trim_torque_nm),
          "governor initialize needs finite values");
  filter_.reset(omega_rad_s);
  pi_.initialize(trim_torque_nm, config_.setpoint_weight * omega_command_rad_s - omega_rad_s);
  rate_.reset(trim_torque_nm);
  initialized_ = true;
}

double Governor::step(double dt_s, double omega_rad_s, double omega_command_rad_s) {
  if (!initialized_) {
    // Starting the smoother from zero would read as a huge under-speed and slam the torque limit.
    filter_.reset(omega_rad_s);
    initialized_ = true;
  } else {
    filter_.step(dt_s, omega_rad_s);
  }
  const double x1 = filter_.output();
  const double error = omega_command_rad_s - x1;
  const double proportional_error = config_.setpoint_weight * omega_command_rad_s - x1;
  const double torque = pi_.step(dt_s, error, proportional_error);
  return rate_.step(dt_s, torque);
}

void Governor::restore(const State& state) {
  filter_.restore(state.filter);
  pi_.restore(state.pi);
  rate_.restore(state.rate);
  initialized_ = state.initialized;
}

}  // namespace swashplate::control
