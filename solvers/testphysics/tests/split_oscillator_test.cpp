// Unit tests of the TEST PHYSICS split oscillator: each integrator against a closed form, the analytic
// monolithic reference against its own ODE, and the runStaggered operation sequence.
#include "solvers/testphysics/split_oscillator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <array>
#include <stdexcept>
#include <string>

namespace swashplate::testphysics {
namespace {

// Closed-form m x'' + k x = f (f constant) from (x0, v0).
struct SingleOscillator {
  double mass, k, f, x0, v0;
  [[nodiscard]] double omega() const { return std::sqrt(k / mass); }
  [[nodiscard]] double x(double t) const {
    const double xe = f / k;
    return xe + (x0 - xe) * std::cos(omega() * t) + v0 / omega() * std::sin(omega() * t);
  }
  [[nodiscard]] double v(double t) const {
    const double xe = f / k;
    return -(x0 - xe) * omega() * std::sin(omega() * t) + v0 * std::cos(omega() * t);
  }
};

// Max |x error| of StructureMass with F = 0 over `steps` steps of dt, `substeps` RK4 sub-steps each.
double structureFreeError(unsigned substeps, double dt, int steps) {
  const MassParams p{2.0, 8.0, 1.0, 1.0, 0.5, substeps};  // omega = 2 rad/s
  const SingleOscillator exact{p.mass, p.k_wall, 0.0, p.x0, p.v0};
  StructureMass mass(p);
  double err = 0.0;
  for (int n = 1; n <= steps; ++n) {
    mass.advance(dt);
    const double t = n * dt;
    err = std::max({err, std::abs(mass.state().x - exact.x(t)), std::abs(mass.state().v - exact.v(t)) / exact.omega()});
  }
  return err;
}

TEST(StructureMass, Rk4IsFourthOrderInSubsteps) {
  // F = 0 isolates the integrator (the coupling cannot be switched off by a tiny k_coupling: params
  // reject k_coupling <= 0, and the structure equation has no k_coupling term anyway).
  // omega h = 0.2, 0.1, 0.05: well inside the asymptotic range, errors ~1e-4..4e-7, far above round-off.
  const double e1 = structureFreeError(1, 0.1, 40);
  const double e2 = structureFreeError(2, 0.1, 40);
  const double e4 = structureFreeError(4, 0.1, 40);
  const double order12 = std::log2(e1 / e2);
  const double order24 = std::log2(e2 / e4);
  std::printf("RK4 max error, substeps 1/2/4: %.3e %.3e %.3e; orders %.3f %.3f\n", e1, e2, e4, order12, order24);
  EXPECT_NEAR(order12, 4.0, 0.2) << "errors " << e1 << " " << e2;
  EXPECT_NEAR(order24, 4.0, 0.2) << "errors " << e2 << " " << e4;
}

TEST(StructureMass, HeldForceShiftsEquilibriumAndSetsAcceleration) {
  const MassParams p{2.0, 8.0, 1.0, 0.3, -0.2, 8};
  const double force = 1.5;
  const SingleOscillator exact{p.mass, p.k_wall, force, p.x0, p.v0};
  StructureMass mass(p);
  EXPECT_DOUBLE_EQ(mass.state().a, -p.k_wall * p.x0 / p.mass);  // no force held before the first setForce
  mass.setForce(force);
  EXPECT_DOUBLE_EQ(mass.state().a, (-p.k_wall * p.x0 + force) / p.mass);
  for (int n = 1; n <= 20; ++n) mass.advance(0.1);
  // RK4, h = 0.0125, omega = 2, t = 2: error ~1e-9.
  EXPECT_NEAR(mass.state().x, exact.x(2.0), 1e-8);
  EXPECT_NEAR(mass.state().v, exact.v(2.0), 1e-8);
  EXPECT_DOUBLE_EQ(mass.state().a, (-p.k_wall * mass.state().x + force) / p.mass);
}

TEST(AeroMass, LinearlyInterpolatesOtherDisplacement) {
  // With x_other(t) = c0 + c1 t exactly linear, the per-step interpolation is exact and the solution is
  // x = x_p(t) + homogeneous, x_p = k_c (c0 + c1 t) / (k_w + k_c) (x_p'' = 0).
  const MassParams p{0.5, 3.0, 5.0, 0.1, 0.4, 4};
  const double kk = p.k_wall + p.k_coupling;
  const double w = std::sqrt(kk / p.mass);
  const double c0 = 0.2;
  const double c1 = -0.3;
  const double g = p.k_coupling / kk;
  const auto exact = [&](double t) {
    const double a = p.x0 - g * c0;
    const double b = (p.v0 - g * c1) / w;
    return g * (c0 + c1 * t) + a * std::cos(w * t) + b * std::sin(w * t);
  };
  AeroMass mass(p);
  const double dt = 0.05;
  for (int n = 0; n < 40; ++n) {
    mass.advance(dt, c0 + c1 * (n * dt), c0 + c1 * ((n + 1) * dt));
  }
  // RK4 with h = 0.0125, omega = 4 rad/s over 2 s: ~1e-9.
  EXPECT_NEAR(mass.state().x, exact(2.0), 1e-8);
  const double x_other_end = c0 + c1 * 2.0;
  const double x = mass.state().x;
  EXPECT_DOUBLE_EQ(mass.state().a, (-p.k_wall * x - p.k_coupling * (x - x_other_end)) / p.mass);
}

TEST(AeroMass, CouplingForceIsTheForceOnTheOtherMass) {
  // Spring k between the masses, stretched by x - x_other > 0, pulls mass 1 towards +x.
  const AeroMass mass(MassParams{1.0, 2.0, 4.0, 0.25, 0.0});
  EXPECT_DOUBLE_EQ(mass.couplingForce(0.0), 1.0);
  EXPECT_DOUBLE_EQ(mass.couplingForce(0.25), 0.0);
  EXPECT_DOUBLE_EQ(mass.couplingForce(0.5), -1.0);
}

TEST(Checkpoint, RestoreReplaysBitIdentically) {
  const MassParams ps{1.0, 40.0, 30.0, 1.0, 0.0, 3};
  const MassParams pa{1.3, 20.0, 30.0, -0.5, 0.2, 2};
  StructureMass s(ps);
  AeroMass a(pa);
  s.setForce(2.0);
  s.advance(0.01);
  a.advance(0.01, 1.0, 0.9);
  const auto cs = s.save();
  const auto ca = a.save();
  const auto run = [](StructureMass& st, AeroMass& ae) {
    st.setForce(-1.0);  // overwritten by restore: the held force is part of the checkpoint
    st.restore(st.save());
    ae.advance(0.01, 0.9, 0.8);
    st.advance(0.01);
    return std::array<double, 6>{st.state().x, st.state().v, st.state().a, ae.state().x, ae.state().v, ae.state().a};
  };
  const auto first = run(s, a);
  s.setForce(123.0);
  s.restore(cs);
  a.restore(ca);
  EXPECT_EQ(s.force(), 2.0);
  const auto second = run(s, a);
  EXPECT_EQ(first, second);
}

TEST(Params, InvalidValuesAreRejected) {
  const MassParams ok{1.0, 1.0, 1.0, 0.0, 0.0, 1};
  auto bad = ok;
  bad.mass = 0.0;
  EXPECT_THROW(StructureMass{bad}, std::invalid_argument);
  bad = ok;
  bad.substeps = 0;
  EXPECT_THROW(AeroMass{bad}, std::invalid_argument);
  bad = ok;
  bad.k_coupling = 0.0;
  EXPECT_THROW(AeroMass{bad}, std::invalid_argument);
  bad = ok;
  bad.x0 = std::nan("");
  EXPECT_THROW(StructureMass{bad}, std::invalid_argument);
  StructureMass s(ok);
  EXPECT_THROW(s.advance(0.0), std::invalid_argument);
  EXPECT_THROW((void)runStaggered(ok, ok, 1e-3, -1, Scheme::Serial), std::invalid_argument);
}

// An asymmetric system, so that no symmetry hides a transposed matrix entry.
constexpr MassParams kAsymStructure{1.5, 30.0, 12.0, 0.7, -1.1, 1};
constexpr MassParams kAsymAero{0.7, 50.0, 12.0, -0.4, 2.3, 1};

TEST(MonolithicOscillator, MatchesInitialConditionsAndSymmetricFrequencies) {
  const MonolithicOscillator asym(kAsymStructure, kAsymAero);
  const auto s0 = asym.at(0.0);
  EXPECT_NEAR(s0.x1, kAsymStructure.x0, 1e-14);
  EXPECT_NEAR(s0.v1, kAsymStructure.v0, 1e-14);
  EXPECT_NEAR(s0.x2, kAsymAero.x0, 1e-14);
  EXPECT_NEAR(s0.v2, kAsymAero.v0, 1e-14);

  // Equal masses m, equal wall springs k: in-phase mode sqrt(k/m), out-of-phase sqrt((k + 2 kc)/m).
  const MonolithicOscillator sym(MassParams{2.0, 10.0, 3.0, 1.0, 0.0}, MassParams{2.0, 10.0, 3.0, 0.0, 0.0});
  const auto w = sym.naturalFrequencies();
  EXPECT_NEAR(w[0], std::sqrt(5.0), 1e-13);
  EXPECT_NEAR(w[1], std::sqrt(8.0), 1e-13);
}

TEST(MonolithicOscillator, SatisfiesTheEquationsOfMotion) {
  const MonolithicOscillator osc(kAsymStructure, kAsymAero);
  const double m1 = kAsymStructure.mass, m2 = kAsymAero.mass;
  const double k1 = kAsymStructure.k_wall, k2 = kAsymAero.k_coupling, k3 = kAsymAero.k_wall;
  // Central differences: h = 1e-5 for a = dv/dt (truncation ~h^2 w^2/6 ~ 1e-9, round-off ~1e-11) and
  // h = 1e-4 for a = d2x/dt2 (truncation ~1e-7, round-off ~1e-8), relative to the acceleration scale.
  const double scale = 60.0;  // ~ max |a| for this case (w_max ~ 9.6 rad/s, |x| ~ 0.6)
  for (double t : {0.0, 0.37, 1.9, 7.3, 25.0}) {
    const auto s = osc.at(t);
    EXPECT_NEAR(s.a1, (-(k1 + k2) * s.x1 + k2 * s.x2) / m1, 1e-12 * scale) << "t=" << t;
    EXPECT_NEAR(s.a2, (k2 * s.x1 - (k2 + k3) * s.x2) / m2, 1e-12 * scale) << "t=" << t;
    const double hv = 1e-5;
    const auto pv = osc.at(t + hv);
    const auto mv = osc.at(t - hv);
    EXPECT_NEAR(s.a1, (pv.v1 - mv.v1) / (2 * hv), 1e-6 * scale) << "t=" << t;
    EXPECT_NEAR(s.a2, (pv.v2 - mv.v2) / (2 * hv), 1e-6 * scale) << "t=" << t;
    const double hx = 1e-4;
    const auto px = osc.at(t + hx);
    const auto mx = osc.at(t - hx);
    EXPECT_NEAR(s.a1, (px.x1 - 2 * s.x1 + mx.x1) / (hx * hx), 1e-6 * scale) << "t=" << t;
    EXPECT_NEAR(s.a2, (px.x2 - 2 * s.x2 + mx.x2) / (hx * hx), 1e-6 * scale) << "t=" << t;
    EXPECT_NEAR(s.v1, (px.x1 - mx.x1) / (2 * hx), 1e-6 * scale) << "t=" << t;
  }
}

TEST(MonolithicOscillator, ConservesEnergy) {
  const MonolithicOscillator osc(kAsymStructure, kAsymAero);
  const double e0 = osc.energy(osc.at(0.0));
  const double expected = 0.5 * (1.5 * 1.1 * 1.1 + 0.7 * 2.3 * 2.3) +
                          0.5 * (30.0 * 0.7 * 0.7 + 12.0 * 1.1 * 1.1 + 50.0 * 0.4 * 0.4);
  EXPECT_NEAR(e0, expected, 1e-13 * expected);
  for (int i = 1; i <= 1000; ++i) {
    const double t = 0.0731 * i;
    EXPECT_NEAR(osc.energy(osc.at(t)), e0, 1e-12 * e0) << "t=" << t;
  }
}

TEST(MonolithicOscillator, HandlesRigidBodyMode) {
  // No wall springs: one mode at 0 rad/s, total momentum conserved, centre of mass drifts uniformly.
  const MonolithicOscillator osc(MassParams{1.0, 0.0, 4.0, 0.0, 1.0}, MassParams{3.0, 0.0, 4.0, 0.5, 0.0});
  EXPECT_NEAR(osc.naturalFrequencies()[0], 0.0, 1e-7);
  const auto s = osc.at(2.0);
  EXPECT_NEAR(1.0 * s.v1 + 3.0 * s.v2, 1.0, 1e-12);
  EXPECT_NEAR((1.0 * s.x1 + 3.0 * s.x2) / 4.0, 1.5 / 4.0 + 0.25 * 2.0, 1e-12);
}

TEST(MonolithicOscillator, RejectsMismatchedCoupling) {
  try {
    const MonolithicOscillator osc(MassParams{1.0, 1.0, 12.5, 0.0, 0.0}, MassParams{1.0, 1.0, 13.25, 0.0, 0.0});
    FAIL() << "mismatched k_coupling accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("12.5"), std::string::npos) << what;
    EXPECT_NE(what.find("13.25"), std::string::npos) << what;
  }
}

// The contract the distributed run implements, written out by hand: runStaggered must be exactly this.
TEST(RunStaggered, IsExactlyTheDocumentedSequence) {
  const MassParams ps{1.0, 40.0, 30.0, 1.0, 0.1, 2};
  const MassParams pa{1.3, 20.0, 30.0, -0.5, 0.2, 3};
  const double dt = 1e-2;
  const int steps = 25;
  for (Scheme scheme : {Scheme::Serial, Scheme::Parallel}) {
    const auto samples = runStaggered(ps, pa, dt, steps, scheme);
    ASSERT_EQ(samples.size(), static_cast<std::size_t>(steps + 1));
    StructureMass s(ps);
    AeroMass a(pa);
    double x1 = s.state().x;
    s.setForce(a.couplingForce(x1));
    EXPECT_EQ(samples[0].F, pa.k_coupling * (pa.x0 - ps.x0));
    for (int n = 0; n <= steps; ++n) {
      const auto& sample = samples[static_cast<std::size_t>(n)];
      EXPECT_EQ(sample.t, n * dt);
      EXPECT_EQ(sample.x1, s.state().x);
      EXPECT_EQ(sample.v1, s.state().v);
      EXPECT_EQ(sample.x2, a.state().x);
      EXPECT_EQ(sample.v2, a.state().v);
      EXPECT_EQ(sample.F, s.force());
      if (n == steps) break;
      const double x1_n = x1;
      s.advance(dt);
      x1 = s.state().x;
      if (scheme == Scheme::Serial) {
        a.advance(dt, x1_n, x1);
        s.setForce(a.couplingForce(x1));
      } else {
        a.advance(dt, x1_n, x1_n);
        s.setForce(a.couplingForce(x1_n));
      }
    }
  }
}

}  // namespace
}  // namespace swashplate::testphysics
