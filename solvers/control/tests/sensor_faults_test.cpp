// CONTROL: sensor-fault injection: determinism and the analytic effect of each fault.
#include "solvers/control/sensor_faults.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace swashplate::control {
namespace {

constexpr double kDt = 0.01;  // s, sample period of the test signals

double signal(int k) { return std::sin(0.05 * k) + 0.01 * k; }

std::vector<double> runChannel(SensorChannel& ch, int from, int to) {
  std::vector<double> out;
  for (int k = from; k < to; ++k) out.push_back(ch.apply(k * kDt, signal(k)));
  return out;
}

TEST(Rng, SplitmixReferenceValue) {
  std::uint64_t x = 0;
  // Published first output of splitmix64 seeded with 0.
  EXPECT_EQ(splitmix64(x), 0xe220a8397b1dcdafULL);
}

TEST(Rng, SameSeedSameSequenceDifferentSeedDifferent) {
  Rng a(1234);
  Rng b(1234);
  Rng c(1235);
  int same_as_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const double va = a.gaussian();
    EXPECT_EQ(va, b.gaussian());
    if (va == c.gaussian()) ++same_as_c;
  }
  EXPECT_EQ(same_as_c, 0);
  EXPECT_NE(deriveSeed(1, 0), deriveSeed(1, 1));
}

TEST(Rng, UniformAndGaussianStatistics) {
  Rng rng(99);
  const int n = 200000;
  double sum = 0.0;
  double sum_sq = 0.0;
  double umin = 1.0;
  double umax = 0.0;
  for (int i = 0; i < n; ++i) {
    const double g = rng.gaussian();
    sum += g;
    sum_sq += g * g;
    const double u = rng.uniform();
    umin = std::min(umin, u);
    umax = std::max(umax, u);
  }
  // Deterministic seed, so these bounds cannot flake: mean within 5 standard errors, variance 2 %.
  EXPECT_LT(std::abs(sum / n), 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum_sq / n, 1.0, 0.02);
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
}

TEST(SensorFaults, NoiseIsDeterministicAndConfinedToItsWindow) {
  const std::vector<FaultSpec> spec{noiseFault(0.1, 777, 0.5, 1.5)};
  SensorChannel first(spec);
  SensorChannel second(spec);
  const auto a = runChannel(first, 0, 300);
  const auto b = runChannel(second, 0, 300);
  EXPECT_EQ(a, b);
  double sum_sq = 0.0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kDt;
    if (t < 0.5 || t >= 1.5) {
      EXPECT_EQ(a[k], signal(k)) << k;
    } else {
      sum_sq += (a[k] - signal(k)) * (a[k] - signal(k));
    }
  }
  EXPECT_NEAR(std::sqrt(sum_sq / 100.0), 0.1, 0.03);
  SensorChannel other({noiseFault(0.1, 778, 0.5, 1.5)});
  EXPECT_NE(runChannel(other, 0, 300), a);
}

TEST(SensorFaults, BiasDriftQuantization) {
  SensorChannel bias({biasFault(0.25, 1.0, 2.0)});
  SensorChannel drift({driftFault(0.5, 1.0, 2.0)});
  SensorChannel quant({quantizationFault(0.1)});
  for (int k = 0; k < 300; ++k) {
    const double t = k * kDt;
    const bool on = t >= 1.0 && t < 2.0;
    EXPECT_DOUBLE_EQ(bias.apply(t, signal(k)), signal(k) + (on ? 0.25 : 0.0));
    EXPECT_DOUBLE_EQ(drift.apply(t, signal(k)), signal(k) + (on ? 0.5 * (t - 1.0) : 0.0));
    const double q = quant.apply(t, signal(k));
    EXPECT_DOUBLE_EQ(q, 0.1 * std::round(signal(k) / 0.1));
    EXPECT_LE(std::abs(q - signal(k)), 0.05 + 1e-15);
  }
}

TEST(SensorFaults, DropoutHoldsLastValue) {
  SensorChannel ch({dropoutFault(0.5, 0.8)});
  const auto out = runChannel(ch, 0, 120);
  const double last_before = signal(49);  // t = 0.49
  for (int k = 50; k < 80; ++k) EXPECT_EQ(out[k], last_before) << k;
  for (int k = 80; k < 120; ++k) EXPECT_EQ(out[k], signal(k)) << k;
}

TEST(SensorFaults, ProbabilisticDropoutRate) {
  SensorChannel ch({dropoutFault(-1.0, 1e9, 0.3, 5)});
  int held = 0;
  double previous = ch.apply(0.0, 0.0);
  for (int k = 1; k < 20000; ++k) {
    const double v = ch.apply(k * kDt, static_cast<double>(k));
    if (v != static_cast<double>(k)) {
      ++held;
      EXPECT_EQ(v, previous);
    }
    previous = v;
  }
  EXPECT_NEAR(held / 20000.0, 0.3, 0.015);
}

TEST(SensorFaults, DelayOfNSamples) {
  SensorChannel ch({delayFault(7, 0.3, 1e9)});
  const auto out = runChannel(ch, 0, 100);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(out[k], signal(k));  // inactive: undelayed
  for (int k = 30; k < 100; ++k) EXPECT_EQ(out[k], signal(k - 7)) << k;
  SensorChannel early({delayFault(5)});
  const auto e = runChannel(early, 0, 10);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(e[k], signal(0));  // too little history: the oldest sample
  EXPECT_EQ(e[5], signal(0));
  EXPECT_EQ(e[9], signal(4));
}

TEST(SensorFaults, StuckAtValueAndAtOnset) {
  SensorChannel value({stuckAtFault(-3.0, 0.2, 0.4)});
  SensorChannel onset({stuckAtOnsetFault(0.2, 0.4)});
  for (int k = 0; k < 60; ++k) {
    const double t = k * kDt;
    const bool on = t >= 0.2 && t < 0.4;
    EXPECT_EQ(value.apply(t, signal(k)), on ? -3.0 : signal(k));
    EXPECT_EQ(onset.apply(t, signal(k)), on ? signal(20) : signal(k));
  }
}

TEST(SensorFaults, FaultsComposeInOrder) {
  // bias then quantize != quantize then bias.
  SensorChannel bq({biasFault(0.04), quantizationFault(0.1)});
  SensorChannel qb({quantizationFault(0.1), biasFault(0.04)});
  EXPECT_DOUBLE_EQ(bq.apply(0.0, 0.03), 0.1);
  EXPECT_DOUBLE_EQ(qb.apply(0.0, 0.03), 0.04);
  EXPECT_THROW(SensorChannel({quantizationFault(0.0)}), std::invalid_argument);
  EXPECT_THROW(SensorChannel({noiseFault(-1.0, 1)}), std::invalid_argument);
}

TEST(SensorFaults, SaveRestoreBitForBit) {
  SensorChannel ch({noiseFault(0.05, 3), dropoutFault(0.3, 0.9, 0.5, 4), delayFault(3), biasFault(0.1, 0.5)});
  runChannel(ch, 0, 37);
  const auto saved = ch.save();
  const auto first = runChannel(ch, 37, 200);
  ch.restore(saved);
  EXPECT_EQ(runChannel(ch, 37, 200), first);
}

TEST(SensorFaults, InjectorAppliesPerChannel) {
  SensorFaultInjector inj(3);
  inj.setFaults(0, {biasFault(1.0)});
  inj.setFaults(2, {stuckAtFault(5.0, -1.0)});
  std::vector<double> v{0.0, 0.0, 0.0};
  inj.apply(0.0, v);
  EXPECT_EQ(v, (std::vector<double>{1.0, 0.0, 5.0}));
  const auto s = inj.save();
  inj.restore(s);
  std::vector<double> wrong{0.0};
  EXPECT_THROW(inj.apply(0.0, wrong), std::invalid_argument);
}

}  // namespace
}  // namespace swashplate::control
