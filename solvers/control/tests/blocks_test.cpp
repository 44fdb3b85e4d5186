// CONTROL: unit tests of the discrete-time building blocks.
#include "solvers/control/blocks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace swashplate::control {
namespace {

TEST(LowPass, StepResponseIsExactForAnyStepSequence) {
  const double tau = 0.1;
  LowPass lp({tau});
  double t = 0.0;
  // Uneven steps: the exact discretization composes, so the samples lie on 1 - exp(-t/tau) regardless.
  const std::vector<double> steps{0.001, 0.013, 0.05, 0.0007, 0.2, 0.031};
  for (double dt : steps) {
    const double y = lp.step(dt, 1.0);
    t += dt;
    EXPECT_NEAR(y, -std::expm1(-t / tau), 1e-15);
  }
}

TEST(LowPass, ZeroTimeConstantPassesThrough) {
  LowPass lp({0.0}, 3.0);
  EXPECT_EQ(lp.step(0.01, -2.5), -2.5);
  EXPECT_THROW(LowPass({-1.0}), std::invalid_argument);
}

TEST(Integrator, ClampsAndHolds) {
  Integrator in({2.0, -1.0, 1.0});
  EXPECT_DOUBLE_EQ(in.step(0.1, 1.0), 0.2);
  EXPECT_DOUBLE_EQ(in.step(0.1, 1.0, /*hold=*/true), 0.2);
  for (int i = 0; i < 10; ++i) in.step(0.1, 1.0);
  EXPECT_EQ(in.value(), 1.0);
  EXPECT_TRUE(in.save().saturated);
  in.step(0.1, -1.0);
  EXPECT_DOUBLE_EQ(in.value(), 0.8);
  EXPECT_FALSE(in.save().saturated);
}

TEST(PiController, OutputIsKpErrorPlusKiIntegralBeforeUpdate) {
  PiController pi({2.0, 5.0});
  EXPECT_DOUBLE_EQ(pi.step(0.1, 1.0), 2.0);  // integral 0 at this step
  EXPECT_DOUBLE_EQ(pi.integral(), 0.1);
  EXPECT_DOUBLE_EQ(pi.step(0.1, 1.0), 2.0 + 0.5);  // uses I = 0.1
}

TEST(PiController, ClampingAntiWindupFreezesIntegralInSaturation) {
  PiController pi({1.0, 10.0, -1.0, 1.0});
  for (int i = 0; i < 100; ++i) EXPECT_EQ(pi.step(0.01, 5.0), 1.0);
  // Saturated from the first step with the error pushing outward: the integral never winds up.
  EXPECT_EQ(pi.integral(), 0.0);
  EXPECT_TRUE(pi.saturated());
  // An error of the other sign integrates immediately: the controller leaves the limit at once.
  EXPECT_DOUBLE_EQ(pi.step(0.01, -0.5), -0.5);
  EXPECT_DOUBLE_EQ(pi.integral(), -0.005);
}

TEST(PiController, InitializeIsBumpless) {
  PiController pi({3.0, 2.0});
  pi.initialize(7.0, 1.0);
  EXPECT_DOUBLE_EQ(pi.step(0.01, 1.0), 7.0);
}

TEST(RateLimiter, FirstSamplePassesThenSlews) {
  RateLimiter rl({2.0, 4.0});
  EXPECT_EQ(rl.step(0.1, 5.0), 5.0);
  EXPECT_DOUBLE_EQ(rl.step(0.1, 10.0), 5.2);
  EXPECT_TRUE(rl.save().limited);
  EXPECT_DOUBLE_EQ(rl.step(0.1, 0.0), 4.8);
  EXPECT_DOUBLE_EQ(rl.step(0.1, 4.7), 4.7);
  EXPECT_FALSE(rl.save().limited);
}

TEST(PositionLimiter, ReportsSaturationSide) {
  PositionLimiter lim({-1.0, 2.0});
  EXPECT_EQ(lim.apply(3.0).value, 2.0);
  EXPECT_EQ(lim.saturation(), 1);
  EXPECT_EQ(lim.apply(-3.0).saturation, -1);
  EXPECT_EQ(lim.apply(0.5).value, 0.5);
  EXPECT_FALSE(lim.saturated());
  EXPECT_THROW(PositionLimiter({1.0, 0.0}), std::invalid_argument);
}

TEST(SampleHold, RunsEveryRatioStepsAndHolds) {
  SampleHold hold(3, 2, -1.0);
  EXPECT_EQ(hold.samplePeriod(0.01), 0.03);
  std::vector<int> due;
  std::vector<double> out;
  for (int k = 0; k < 7; ++k) {
    if (hold.tick()) {
      due.push_back(k);
      const std::vector<double> o{static_cast<double>(k), 10.0 * k};
      hold.latch(o);
    }
    out.push_back(hold.output(1));
  }
  EXPECT_EQ(due, (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(out, (std::vector<double>{0, 0, 0, 30, 30, 30, 60}));
  EXPECT_THROW(hold.latch(1.0), std::invalid_argument);
}

TEST(Blocks, SaveRestoreContinuesBitForBit) {
  LowPass lp({0.05});
  PiController pi({1.5, 4.0, -0.3, 0.3});
  RateLimiter rl({1.0, 1.0});
  SampleHold hold(2, 1);
  const auto run = [&](int from, int to) {
    std::vector<double> out;
    for (int k = from; k < to; ++k) {
      const double u = std::sin(0.37 * k) + 0.2;
      if (hold.tick()) hold.latch(pi.step(hold.samplePeriod(0.01), u - lp.step(0.01, u * 0.5)));
      out.push_back(rl.step(0.01, hold.output(0)));
    }
    return out;
  };
  run(0, 57);
  const auto s_lp = lp.save();
  const auto s_pi = pi.save();
  const auto s_rl = rl.save();
  const auto s_hold = hold.save();
  const auto first = run(57, 300);
  lp.restore(s_lp);
  pi.restore(s_pi);
  rl.restore(s_rl);
  hold.restore(s_hold);
  const auto second = run(57, 300);
  EXPECT_EQ(first, second);  // exact equality, not NEAR
}

}  // namespace
}  // namespace swashplate::control
