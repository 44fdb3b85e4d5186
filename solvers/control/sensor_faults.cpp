// CONTROL: deterministic sensor-fault injection. See sensor_faults.hpp.
#include "solvers/control/sensor_faults.hpp"

#include "solvers/control/check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace swashplate::control {

using detail::finite;
using detail::require;

namespace {
constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t deriveSeed(std::uint64_t base_seed, std::uint64_t stream) {
  // Odd multiplier spreads consecutive stream numbers before the mix.
  std::uint64_t x = base_seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  return splitmix64(x);
}

// ---------------------------------------------------------------------------------------------------
// Rng

Rng::Rng(std::uint64_t seed) {
  // splitmix64 expansion, as recommended by the xoshiro authors: never yields the all-zero state.
  std::uint64_t x = seed;
  for (auto& word : state_.s) word = splitmix64(x);
}

std::uint64_t Rng::next() {
  auto& s = state_.s;
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::gaussian() {
  if (state_.has_spare) {
    state_.has_spare = false;
    return state_.spare;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: log(0) impossible
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  state_.spare = r * std::sin(angle);
  state_.has_spare = true;
  return r * std::cos(angle);
}

// ---------------------------------------------------------------------------------------------------
// Fault specs

FaultSpec noiseFault(double sigma, std::uint64_t seed, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::Noise;
  f.magnitude = sigma;
  f.seed = seed;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec biasFault(double bias, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::Bias;
  f.magnitude = bias;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec driftFault(double rate_per_s, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::Drift;
  f.magnitude = rate_per_s;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec dropoutFault(double start_s, double end_s, double probability, std::uint64_t seed) {
  FaultSpec f;
  f.kind = FaultKind::Dropout;
  f.probability = probability;
  f.seed = seed;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec delayFault(unsigned samples, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::Delay;
  f.delay_samples = samples;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec quantizationFault(double step, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::Quantization;
  f.magnitude = step;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec stuckAtFault(double value, double start_s, double end_s) {
  FaultSpec f;
  f.kind = FaultKind::StuckAt;
  f.magnitude = value;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

FaultSpec stuckAtOnsetFault(double start_s, double end_s) {
  FaultSpec f = stuckAtFault(0.0, start_s, end_s);
  f.stuck_at_onset = true;
  return f;
}

// ---------------------------------------------------------------------------------------------------
// SensorChannel

namespace {
void validate(const FaultSpec& f) {
  require(!std::isnan(f.start_s) && !std::isnan(f.end_s) && f.start_s <= f.end_s, "fault window needs start <= end");
  require(finite(f.magnitude), "fault magnitude must be finite");
  switch (f.kind) {
    case FaultKind::Noise:
      require(f.magnitude >= 0.0, "noise sigma must be >= 0");
      break;
    case FaultKind::Quantization:
      require(f.magnitude > 0.0, "quantization step must be > 0");
      break;
    case FaultKind::Dropout:
      require(f.probability >= 0.0 && f.probability <= 1.0, "dropout probability must be in [0, 1]");
      break;
    case FaultKind::Delay:
      require(f.delay_samples <= 1000000, "delay above 1e6 samples");
      break;
    case FaultKind::Bias:
    case FaultKind::Drift:
    case FaultKind::StuckAt:
      break;
  }
}

SensorChannel::FaultState initialState(const FaultSpec& f) {
  SensorChannel::FaultState s;
  s.rng = Rng(f.seed).save();
  if (f.kind == FaultKind::Delay) s.history.assign(std::size_t{f.delay_samples} + 1, 0.0);
  return s;
}
}  // namespace

SensorChannel::SensorChannel(std::vector<FaultSpec> faults) : specs_(std::move(faults)) {
  state_.faults.reserve(specs_.size());
  for (const auto& f : specs_) {
    validate(f);
    state_.faults.push_back(initialState(f));
  }
}

void SensorChannel::restore(const State& state) {
  require(state.faults.size() == specs_.size(), "sensor channel restore: fault count mismatch");
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    require(state.faults[i].history.size() == state_.faults[i].history.size(),
            "sensor channel restore: delay length mismatch");
  }
  state_ = state;
}

double SensorChannel::apply(double t_s, double value) {
  double v = value;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const FaultSpec& f = specs_[i];
    FaultState& s = state_.faults[i];
    const bool active = t_s >= f.start_s && t_s < f.end_s;
    switch (f.kind) {
      case FaultKind::Noise:
        if (active) {
          Rng rng(0);
          rng.restore(s.rng);
          v += f.magnitude * rng.gaussian();
          s.rng = rng.save();
        }
        break;
      case FaultKind::Bias:
        if (active) v += f.magnitude;
        break;
      case FaultKind::Drift:
        if (active) v += f.magnitude * (t_s - f.start_s);
        break;
      case FaultKind::Dropout: {
        bool drop = active;
        if (active && f.probability < 1.0) {
          Rng rng(0);
          rng.restore(s.rng);
          drop = rng.uniform() < f.probability;
          s.rng = rng.save();
        }
        // Nothing to hold before the first sample: the very first value passes.
        if (drop && s.has_held) {
          v = s.held;
        } else {
          s.held = v;
          s.has_held = true;
        }
        break;
      }
      case FaultKind::Delay: {
        const std::size_t size = s.history.size();
        s.history[s.head] = v;
        const std::size_t newest = s.head;
        s.head = (s.head + 1) % size;
        s.filled = std::min(s.filled + 1, size);
        if (active) {
          const std::size_t back = std::min<std::size_t>(f.delay_samples, s.filled - 1);
          v = s.history[(newest + size - back) % size];
        }
        break;
      }
      case FaultKind::Quantization:
        if (active) v = f.magnitude * std::round(v / f.magnitude);
        break;
      case FaultKind::StuckAt:
        if (active) {
          if (f.stuck_at_onset) {
            if (!s.was_active) {
              s.held = v;
              s.has_held = true;
            }
            v = s.held;
          } else {
            v = f.magnitude;
          }
        }
        break;
    }
    s.was_active = active;
  }
  return v;
}

// ---------------------------------------------------------------------------------------------------
// SensorFaultInjector

SensorFaultInjector::SensorFaultInjector(std::size_t num_channels) : channels_(num_channels) {}

void SensorFaultInjector::setFaults(std::size_t channel, std::vector<FaultSpec> faults) {
  require(channel < channels_.size(), "fault injector channel out of range");
  channels_[channel] = SensorChannel(std::move(faults));
}

void SensorFaultInjector::apply(double t_s, std::vector<double>& values) {
  require(values.size() == channels_.size(), "fault injector: one value per channel");
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = channels_[i].apply(t_s, values[i]);
}

SensorFaultInjector::State SensorFaultInjector::save() const {
  State s;
  s.channels.reserve(channels_.size());
  for (const auto& c : channels_) s.channels.push_back(c.save());
  return s;
}

void SensorFaultInjector::restore(const State& state) {
  require(state.channels.size() == channels_.size(), "fault injector restore: channel count mismatch");
  for (std::size_t i = 0; i < channels_.size(); ++i) channels_[i].restore(state.channels[i]);
}

}  // namespace swashplate::control
