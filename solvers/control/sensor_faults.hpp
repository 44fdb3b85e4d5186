#pragma once
// CONTROL: deterministic sensor-fault injection.
//
// A SensorChannel applies a list of faults in order (the output of one is the input of the next), each
// active for start_s <= t < end_s:
//   Noise         y = u + sigma n,   n ~ N(0, 1) from xoshiro256** seeded by splitmix64 + Box-Muller
//   Bias          y = u + bias
//   Drift         y = u + rate (t - start)
//   Dropout       y = last value that passed before the dropout (each active sample is dropped with
//                 probability p, p = 1: a continuous outage)
//   Delay         y = input of N calls ago (the history is recorded even while inactive, so the delay is
//                 immediate when the window opens; until N samples exist, the oldest sample)
//   Quantization  y = q round(u / q)   (ties away from zero)
//   StuckAt       y = value, or the input at the first active sample if stuck_at_onset
// Random numbers never come from <random> distributions, whose output differs between standard
// library versions: a seed gives the same sequence on every platform. Random draws happen only on active
// samples, so the sequence depends on the seed and the number of active samples, nothing else.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace swashplate::control {

// xoshiro256** (Blackman & Vigna) with the state expanded from a 64-bit seed by splitmix64.
class Rng {
 public:
  struct State {
    std::array<std::uint64_t, 4> s{};
    double spare = 0.0;  // second Box-Muller deviate
    bool has_spare = false;
    bool operator==(const State&) const = default;
  };

  explicit Rng(std::uint64_t seed);

  std::uint64_t next();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  // Standard normal by Box-Muller (both deviates used).
  double gaussian();

  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state) { state_ = state; }

 private:
  State state_;
};

// splitmix64 step: a good 64-bit mix, also for deriving per-channel seeds from one run seed.
[[nodiscard]] std::uint64_t splitmix64(std::uint64_t& x);
[[nodiscard]] std::uint64_t deriveSeed(std::uint64_t base_seed, std::uint64_t stream);

enum class FaultKind { Noise, Bias, Drift, Dropout, Delay, Quantization, StuckAt };

struct FaultSpec {
  FaultKind kind = FaultKind::Bias;
  double start_s = -1e300;  // s, active for start_s <= t < end_s
  double end_s = 1e300;     // s
  // Noise: sigma; Bias: bias; Drift: rate per s; Quantization: step q (> 0); StuckAt: value (signal unit).
  double magnitude = 0.0;
  double probability = 1.0;     // Dropout: per-sample drop probability in [0, 1]
  unsigned delay_samples = 0;   // Delay: N
  bool stuck_at_onset = false;  // StuckAt: freeze the input at the first active sample instead of value
  std::uint64_t seed = 0;       // Noise and probabilistic Dropout
};

// Convenience constructors.
[[nodiscard]] FaultSpec noiseFault(double sigma, std::uint64_t seed, double start_s = -1e300, double end_s = 1e300);
[[nodiscard]] FaultSpec biasFault(double bias, double start_s = -1e300, double end_s = 1e300);
[[nodiscard]] FaultSpec driftFault(double rate_per_s, double start_s, double end_s = 1e300);
[[nodiscard]] FaultSpec dropoutFault(double start_s, double end_s, double probability = 1.0, std::uint64_t seed = 0);
[[nodiscard]] FaultSpec delayFault(unsigned samples, double start_s = -1e300, double end_s = 1e300);
[[nodiscard]] FaultSpec quantizationFault(double step, double start_s = -1e300, double end_s = 1e300);
[[nodiscard]] FaultSpec stuckAtFault(double value, double start_s, double end_s = 1e300);
[[nodiscard]] FaultSpec stuckAtOnsetFault(double start_s, double end_s = 1e300);

class SensorChannel {
 public:
  struct FaultState {
    Rng::State rng;
    double held = 0.0;  // Dropout: last passed value; StuckAt (onset): frozen value
    bool has_held = false;
    bool was_active = false;
    std::vector<double> history;  // Delay: ring buffer of N + 1 inputs
    std::size_t head = 0;         // next write position
    std::size_t filled = 0;       // valid entries
    bool operator==(const FaultState&) const = default;
  };
  struct State {
    std::vector<FaultState> faults;
    bool operator==(const State&) const = default;
  };

  // Throws std::invalid_argument for an invalid spec (negative sigma, q <= 0, p outside [0,1],
  // end < start, non-finite magnitude).
  explicit SensorChannel(std::vector<FaultSpec> faults = {});

  // One sample of the measured signal at time t_s; call once per sample, in time order.
  double apply(double t_s, double value);

  [[nodiscard]] const std::vector<FaultSpec>& faults() const { return specs_; }
  [[nodiscard]] State save() const { return state_; }
  void restore(const State& state);

 private:
  std::vector<FaultSpec> specs_;
  State state_;
};

// One SensorChannel per measured channel.
class SensorFaultInjector {
 public:
  struct State {
    std::vector<SensorChannel::State> channels;
    bool operator==(const State&) const = default;
  };

  explicit SensorFaultInjector(std::size_t num_channels);
  void setFaults(std::size_t channel, std::vector<FaultSpec> faults);
  // values.size() must equal the channel count; faults are applied in place.
  void apply(double t_s, std::vector<double>& values);
  [[nodiscard]] std::size_t size() const { return channels_.size(); }

  [[nodiscard]] State save() const;
  void restore(const State& state);

 private:
  std::vector<SensorChannel> channels_;
};

}  // namespace swashplate::control
