#pragma once
// CONTROL: discrete-time building blocks.
//
// Every block is stepped once per call with the step length dt (s) it is to advance over. Each keeps its
// whole dynamic state in a plain `State` struct: save() returns it, restore() puts it back, and a restored
// block continues bit for bit like the original (checkpoints). Configuration is not part of State: a
// restored block must be constructed with the same Config.
//
// Discretization convention: inputs are sampled at the start of the step and held over it (zero-order
// hold), which is what a controller in a staggered co-simulation sees.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace swashplate::control {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// First-order low-pass  y' = (u - y) / tau, discretized exactly for u held over the step:
//   y(k+1) = y(k) + (1 - exp(-dt / tau)) (u(k) - y(k)).
// tau = 0 means pass-through (y = u), so a filter can be switched off by configuration.
class LowPass {
 public:
  struct Config {
    double time_constant_s = 0.0;  // s, finite and >= 0
  };
  struct State {
    double y = 0.0;  // same unit as the input
    bool operator==(const State&) const = default;
  };

  explicit LowPass(Config config, double y0 = 0.0);

  // Advances over dt_s (s, finite, >= 0) with input u held, returns the new output.
  double step(double dt_s, double u);
  [[nodiscard]] double output() const { return state_.y; }
  void reset(double y0) { state_.y = y0; }

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  State state_;
};

// Integrator  v' = gain u  (forward Euler: v(k+1) = v(k) + gain u(k) dt), with clamping anti-windup: the
// value never leaves [lower, upper], and a caller may freeze it (conditional integration, used by PI).
class Integrator {
 public:
  struct Config {
    double gain = 1.0;          // value unit per (input unit * s)
    double lower = -kInfinity;  // value unit, lower <= upper
    double upper = kInfinity;   // value unit
  };
  struct State {
    double value = 0.0;      // value unit
    bool saturated = false;  // true if the last step was clamped
    bool operator==(const State&) const = default;
  };

  explicit Integrator(Config config, double v0 = 0.0);

  // hold = true skips integration for this step (the value stays, saturated is unchanged).
  double step(double dt_s, double u, bool hold = false);
  [[nodiscard]] double value() const { return state_.value; }
  // Sets the value (clamped), e.g. for bumpless initialization.
  void reset(double v0);

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  State state_;
};

// PI controller  u = kp e + ki I,  I' = e,  with output limits and clamping anti-windup: while the
// unclamped output is beyond a limit and the error would push it further, I is frozen. The output at step
// k uses I(k) (integrated up to the previous step), then I advances with e(k): forward Euler, no
// algebraic loop.
class PiController {
 public:
  struct Config {
    double kp = 0.0;                   // output unit per error unit
    double ki = 0.0;                   // output unit per (error unit * s)
    double output_min = -kInfinity;    // output unit
    double output_max = kInfinity;     // output unit
    double integral_min = -kInfinity;  // error unit * s, hard clamp on I
    double integral_max = kInfinity;   // error unit * s
  };
  struct State {
    Integrator::State integral;  // error unit * s
    bool saturated = false;      // true if the last output was clamped
    bool operator==(const State&) const = default;
  };

  explicit PiController(Config config);

  double step(double dt_s, double error) { return step(dt_s, error, error); }
  // Two-degree-of-freedom form u = kp e_p + ki I, I' = e (set-point weighting: e_p = b r - y).
  double step(double dt_s, double error, double proportional_error);
  // Bumpless start: chooses I so that the unclamped output equals `output` for this error.
  void initialize(double output, double error);
  [[nodiscard]] double integral() const { return integral_.value(); }
  [[nodiscard]] bool saturated() const { return saturated_; }

  [[nodiscard]] State save() const { return {integral_.save(), saturated_}; }
  void restore(const State& state);
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  Integrator integral_;
  bool saturated_ = false;
};

// Rate limiter: y(k+1) = y(k) + clamp(u(k) - y(k), -falling dt, rising dt). The first step after
// construction (or reset()) passes u through, so a limiter does not ramp from an arbitrary zero.
class RateLimiter {
 public:
  struct Config {
    double rising_rate = kInfinity;   // unit/s, > 0
    double falling_rate = kInfinity;  // unit/s, > 0 (magnitude)
  };
  struct State {
    double y = 0.0;
    bool initialized = false;
    bool limited = false;  // true if the last step was rate limited
    bool operator==(const State&) const = default;
  };

  explicit RateLimiter(Config config);

  double step(double dt_s, double u);
  void reset(double y0) { state_ = {y0, true, false}; }
  [[nodiscard]] double output() const { return state_.y; }

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  State state_;
};

// Position limiter: clamp to [lower, upper] with a saturation flag (-1 at lower, +1 at upper, 0 free).
class PositionLimiter {
 public:
  struct Config {
    double lower = -kInfinity;
    double upper = kInfinity;
  };
  struct Result {
    double value;
    int saturation;  // -1, 0, +1
  };
  struct State {
    int saturation = 0;  // of the last apply()
    bool operator==(const State&) const = default;
  };

  explicit PositionLimiter(Config config);

  Result apply(double u);
  [[nodiscard]] bool saturated() const { return state_.saturation != 0; }
  [[nodiscard]] int saturation() const { return state_.saturation; }

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  State state_;
};

// Sample-and-hold for multi-rate control: a controller runs every `ratio` coupling steps (sample period
// = ratio * coupling dt) and its outputs are held in between. Per coupling step the caller does
//   if (hold.tick()) hold.latch(controller.step(hold.samplePeriod(dt), measurement));
//   use(hold.output());
// tick() is true on the first call and then every ratio-th call.
class SampleHold {
 public:
  struct State {
    std::uint64_t ticks = 0;   // tick() calls so far
    std::vector<double> held;  // last latched outputs, width entries
    bool operator==(const State&) const = default;
  };

  // ratio >= 1, width >= 1 (number of held outputs); outputs start at initial_value.
  SampleHold(unsigned ratio, std::size_t width, double initial_value = 0.0);

  bool tick();
  void latch(std::span<const double> outputs);  // size must equal width
  void latch(double output);                    // width must be 1
  [[nodiscard]] std::span<const double> output() const { return state_.held; }
  [[nodiscard]] double output(std::size_t i) const { return state_.held.at(i); }
  [[nodiscard]] double samplePeriod(double coupling_dt_s) const { return static_cast<double>(ratio_) * coupling_dt_s; }
  [[nodiscard]] unsigned ratio() const { return ratio_; }

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state);

 private:
  unsigned ratio_;
  State state_;
};

}  // namespace swashplate::control
