// CONTROL: discrete-time building blocks. See blocks.hpp.
#include "solvers/control/blocks.hpp"

#include "solvers/control/check.hpp"

#include <algorithm>
#include <cmath>

namespace swashplate::control {

using detail::finite;
using detail::notNan;
using detail::require;

namespace {
void requireStep(double dt_s) { require(finite(dt_s) && dt_s >= 0.0, "dt must be finite and >= 0"); }
}  // namespace

// ---------------------------------------------------------------------------------------------------
// LowPass

LowPass::LowPass(Config config, double y0) : config_(config), state_{y0} {
  require(finite(config_.time_constant_s) && config_.time_constant_s >= 0.0,
          "LowPass time constant must be finite and >= 0");
}

double LowPass::step(double dt_s, double u) {
  requireStep(dt_s);
  if (config_.time_constant_s == 0.0) {
    state_.y = u;
  } else {
    // -expm1(-x) = 1 - exp(-x) without cancellation for the small dt/tau typical of coupling steps.
    const double alpha = -std::expm1(-dt_s / config_.time_constant_s);
    state_.y += alpha * (u - state_.y);
  }
  return state_.y;
}

// ---------------------------------------------------------------------------------------------------
// Integrator

Integrator::Integrator(Config config, double v0) : config_(config) {
  require(finite(config_.gain), "Integrator gain must be finite");
  require(notNan(config_.lower) && notNan(config_.upper) && config_.lower <= config_.upper,
          "Integrator limits must satisfy lower <= upper");
  reset(v0);
}

void Integrator::reset(double v0) {
  state_.value = std::clamp(v0, config_.lower, config_.upper);
  state_.saturated = state_.value != v0;
}

double Integrator::step(double dt_s, double u, bool hold) {
  requireStep(dt_s);
  if (hold) return state_.value;
  const double next = state_.value + config_.gain * u * dt_s;
  state_.value = std::clamp(next, config_.lower, config_.upper);
  state_.saturated = state_.value != next;
  return state_.value;
}

// ---------------------------------------------------------------------------------------------------
// PiController

PiController::PiController(Config config)
    : config_(config), integral_(Integrator::Config{1.0, config.integral_min, config.integral_max}) {
  require(finite(config_.kp) && finite(config_.ki), "PI gains must be finite");
  require(notNan(config_.output_min) && notNan(config_.output_max) && config_.output_min <= config_.output_max,
          "PI output limits must satisfy min <= max");
}

double PiController::step(double dt_s, double error, double proportional_error) {
  const double unclamped = config_.kp * proportional_error + config_.ki * integral_.value();
  const double output = std::clamp(unclamped, config_.output_min, config_.output_max);
  saturated_ = output != unclamped;
  // Clamping anti-windup: integrating would only drive the output further into the limit, and the
  // stored excess would have to be unwound (overshoot) before the controller reacts again.
  const double push = config_.ki * error;
  const bool hold = (unclamped > config_.output_max && push > 0.0) || (unclamped < config_.output_min && push < 0.0);
  integral_.step(dt_s, error, hold);
  return output;
}

void PiController::initialize(double output, double error) {
  require(finite(output) && finite(error), "PI initialize needs finite output and error");
  if (config_.ki == 0.0) {
    integral_.reset(0.0);
    return;
  }
  integral_.reset((output - config_.kp * error) / config_.ki);
}

void PiController::restore(const State& state) {
  integral_.restore(state.integral);
  saturated_ = state.saturated;
}

// ---------------------------------------------------------------------------------------------------
// RateLimiter

RateLimiter::RateLimiter(Config config) : config_(config) {
  require(notNan(config_.rising_rate) && config_.rising_rate > 0.0, "RateLimiter rising rate must be > 0");
  require(notNan(config_.falling_rate) && config_.falling_rate > 0.0, "RateLimiter falling rate must be > 0");
}

double RateLimiter::step(double dt_s, double u) {
  requireStep(dt_s);
  if (!state_.initialized) {
    state_ = {u, true, false};
    return u;
  }
  const double delta = u - state_.y;
  // inf * 0 would be NaN for dt = 0; a zero-length step simply cannot move a rate-limited output.
  const double up = dt_s == 0.0 ? 0.0 : config_.rising_rate * dt_s;
  const double down = dt_s == 0.0 ? 0.0 : config_.falling_rate * dt_s;
  const double applied = std::clamp(delta, -down, up);
  state_.limited = applied != delta;
  state_.y = state_.limited ? state_.y + applied : u;
  return state_.y;
}

// ---------------------------------------------------------------------------------------------------
// PositionLimiter

PositionLimiter::PositionLimiter(Config config) : config_(config) {
  require(notNan(config_.lower) && notNan(config_.upper) && config_.lower <= config_.upper,
          "PositionLimiter limits must satisfy lower <= upper");
}

PositionLimiter::Result PositionLimiter::apply(double u) {
  if (u > config_.upper) {
    state_.saturation = 1;
    return {config_.upper, 1};
  }
  if (u < config_.lower) {
    state_.saturation = -1;
    return {config_.lower, -1};
  }
  state_.saturation = 0;
  return {u, 0};
}

// ---------------------------------------------------------------------------------------------------
// SampleHold

SampleHold::SampleHold(unsigned ratio, std::size_t width, double initial_value) : ratio_(ratio) {
  require(ratio >= 1, "SampleHold ratio must be >= 1");
  require(width >= 1, "SampleHold width must be >= 1");
  state_.held.assign(width, initial_value);
}

bool SampleHold::tick() {
  const bool due = state_.ticks % ratio_ == 0;
  ++state_.ticks;
  return due;
}

void SampleHold::latch(std::span<const double> outputs) {
  require(outputs.size() == state_.held.size(), "SampleHold latch width mismatch");
  std::copy(outputs.begin(), outputs.end(), state_.held.begin());
}

void SampleHold::latch(double output) {
  require(state_.held.size() == 1, "SampleHold scalar latch needs width 1");
  state_.held[0] = output;
}

void SampleHold::restore(const State& state) {
  require(state.held.size() == state_.held.size(), "SampleHold restore width mismatch");
  state_ = state;
}

}  // namespace swashplate::control
