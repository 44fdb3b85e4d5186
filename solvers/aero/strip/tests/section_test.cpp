#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "solvers/aero/strip/section.hpp"
#include "solvers/aero/strip/strip_state.hpp"
#include "solvers/aero/strip/strip_surface.hpp"

namespace swashplate::strip {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

const AirfoilTable& linearTable() {
  static const AirfoilTable table = makeLinearTable(2.0 * kPi, 0.01);
  return table;
}

StationGeometry station(double chord = 0.5, double width = 0.2, double twist = 0.0) {
  return {1.0, 1.0 + width, chord, twist, &linearTable()};
}

// Station frame = inertial frame: e1 = x, e2 = y (leading edge), e3 = z.
TEST(SectionFlow, AngleOfAttackSignsAndDirections) {
  const StationKinematics k;
  const Eigen::Vector3d air(0.0, -50.0, 50.0 * std::tan(4.0 * kDeg));  // from the LE, rising
  const SectionFlow f = computeSectionFlow(station(), k, air, Atmosphere{});
  EXPECT_NEAR(f.alpha(), 4.0 * kDeg, 1e-14);
  EXPECT_NEAR(f.speed, std::hypot(50.0, 50.0 * std::tan(4.0 * kDeg)), 1e-12);
  const SectionResult r = evaluateSection(station(), k, air, Atmosphere{}, SectionOptions{}, SectionState{}, 0.0);
  // Lift normal to the flow and "up", drag along the flow (aft, so -y, and slightly up).
  const Eigen::Vector3d lift_dir = f.flow_direction.cross(f.span_axis);
  EXPECT_GT(lift_dir.z(), 0.99);
  EXPECT_NEAR(lift_dir.dot(f.flow_direction), 0.0, 1e-15);
  EXPECT_GT(r.loads.force.z(), 0.0);
  EXPECT_NEAR(r.loads.force.x(), 0.0, 1e-12);
}

TEST(SectionFlow, TwistAndPitchAddNoseUp) {
  const Eigen::Vector3d air(0.0, -50.0, 0.0);
  StationKinematics k;
  k.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * kDeg, Eigen::Vector3d::UnitX()));
  const SectionFlow f = computeSectionFlow(station(0.5, 0.2, 2.0 * kDeg), k, air, Atmosphere{});
  EXPECT_NEAR(f.alpha(), 5.0 * kDeg, 1e-14);
  // Nose-up pitch rate q adds b q of upwash at the 3/4 chord.
  k.angular_velocity = Eigen::Vector3d(0.4, 0.0, 0.0);
  const SectionFlow g = computeSectionFlow(station(0.5, 0.2, 2.0 * kDeg), k, air, Atmosphere{});
  EXPECT_NEAR(std::tan(g.alpha_34) - std::tan(g.alpha()), 0.25 * 0.4 / (50.0 * std::cos(5.0 * kDeg)), 1e-12);
}

TEST(SectionLoadsTest, ApparentMassOfPlungeAccelerationInStillAir) {
  StationKinematics k;
  k.acceleration = Eigen::Vector3d(0.0, 0.0, 3.0);  // accelerating up
  const Atmosphere atm;
  const SectionResult r = evaluateSection(station(), k, Eigen::Vector3d::Zero(), atm, SectionOptions{}, SectionState{}, 0.0);
  const double b = 0.25;
  // L_nc = pi rho b^2 dw/dt with dw/dt = -3 (the air moves down relative to the section).
  EXPECT_NEAR(r.loads.lift_noncirculatory, -kPi * atm.density * b * b * 3.0, 1e-12);
  EXPECT_NEAR(r.loads.force.z(), -0.2 * kPi * atm.density * b * b * 3.0, 1e-12);
  // acting at mid-chord, b/2 aft of the quarter chord: nose-down moment for a down load is + here.
  EXPECT_NEAR(r.loads.moment, -0.5 * b * r.loads.lift_noncirculatory, 1e-12);
}

TEST(SectionLoadsTest, CompressibilityFactorOnNonCirculatoryOnly) {
  StationKinematics k;
  k.acceleration = Eigen::Vector3d(0.0, 0.0, 3.0);
  const Eigen::Vector3d air(0.0, -170.15, 0.0);  // M = 0.5
  const SectionResult with = evaluateSection(station(), k, air, Atmosphere{}, SectionOptions{}, SectionState{}, 0.0);
  SectionOptions off;
  off.compressibility_factor = false;
  const SectionResult without = evaluateSection(station(), k, air, Atmosphere{}, off, SectionState{}, 0.0);
  EXPECT_NEAR(with.flow.mach, 0.5, 1e-12);
  EXPECT_NEAR(with.loads.lift_noncirculatory, 0.75 * without.loads.lift_noncirculatory, 1e-12);
  EXPECT_DOUBLE_EQ(with.loads.lift_circulatory, without.loads.lift_circulatory);
}

// A section pitching nose-up at q in a 50 m/s stream, no acceleration, with the apparent mass omitted:
// keep_pitch_damping (pitch_damping_only) leaves exactly the velocity-dependent moment
// -pi rho b^3 U q / 2 (times the (1 - M^2) factor) and no non-circulatory lift; without it the
// non-circulatory moment is zero; with the full non-circulatory model the same term is part of it.
TEST(SectionLoadsTest, PitchDampingWithoutApparentMass) {
  StationKinematics k;
  k.angular_velocity = Eigen::Vector3d(0.4, 0.0, 0.0);  // nose-up pitch rate about the span axis
  const Eigen::Vector3d air(0.0, -50.0, 0.0);
  const Atmosphere atm;
  const double b = 0.25, q = 0.4;
  SectionOptions omitted;
  omitted.non_circulatory = false;
  const SectionResult none = evaluateSection(station(), k, air, atm, omitted, SectionState{}, 0.0);
  EXPECT_EQ(none.loads.moment_noncirculatory, 0.0);
  SectionOptions damped = omitted;
  damped.pitch_damping_only = true;
  const SectionResult only = evaluateSection(station(), k, air, atm, damped, SectionState{}, 0.0);
  const double mach_factor = 1.0 - only.flow.mach * only.flow.mach;
  EXPECT_NEAR(only.loads.moment_noncirculatory,
              -mach_factor * kPi * atm.density * b * b * b * 0.5 * only.flow.u_tangential * q, 1e-12);
  EXPECT_LT(only.loads.moment_noncirculatory, 0.0) << "a nose-up rate meets a nose-down moment";
  EXPECT_NEAR(only.flow.u_tangential, 50.0, 1e-12);
  EXPECT_EQ(only.loads.lift_noncirculatory, 0.0);
  EXPECT_DOUBLE_EQ(only.loads.lift_circulatory, none.loads.lift_circulatory);
  // The full model's moment contains the same term (here with the mid-chord lift of the upwash rate 0).
  const SectionResult full = evaluateSection(station(), k, air, atm, SectionOptions{}, SectionState{}, 0.0);
  EXPECT_NEAR(full.loads.moment_noncirculatory + 0.5 * b * full.loads.lift_noncirculatory,
              only.loads.moment_noncirculatory, 1e-12);
}

TEST(WagnerStates, ExactForPiecewiseLinearInput) {
  // A ramp integrated in one step or in four equal steps gives the same states (exactness).
  WagnerState s0;
  s0 = advanceWagner(s0, 0.0, 0.0);
  const WagnerState one = advanceWagner(s0, 0.1, 2.0);
  WagnerState four = s0;
  for (int i = 1; i <= 4; ++i) four = advanceWagner(four, 0.025 * i, 0.5);
  EXPECT_NEAR(one.x1, four.x1, 1e-15);
  EXPECT_NEAR(one.x2, four.x2, 1e-15);
  // Closed form of a ramp alpha = r s: x_i = A_i r (1 - exp(-b_i s)) / b_i.
  EXPECT_NEAR(one.x1, kWagnerA1 * 0.05 * (1.0 - std::exp(-kWagnerB1 * 2.0)) / kWagnerB1, 1e-15);
}

TEST(WagnerStates, ReverseFlowCrossingIsNotAHugeStep) {
  WagnerState s = advanceWagner(WagnerState{}, 179.0 * kDeg, 0.0);
  s = advanceWagner(s, -179.0 * kDeg, 1e-9);
  EXPECT_NEAR(s.x1 + s.x2, (kWagnerA1 + kWagnerA2) * 2.0 * kDeg, 1e-9);
}

std::vector<StationKinematics> oscillating(double t) {
  std::vector<StationKinematics> ks(3);
  for (int i = 0; i < 3; ++i) {
    const double a = 0.05 * std::sin(3.0 * t + i);
    ks[i].position = Eigen::Vector3d(1.0 + i, 0.0, 0.01 * std::sin(2.0 * t));
    ks[i].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
    ks[i].angular_velocity = Eigen::Vector3d(0.15 * std::cos(3.0 * t + i), 0.0, 0.0);
    ks[i].angular_acceleration = Eigen::Vector3d(-0.45 * std::sin(3.0 * t + i), 0.0, 0.0);
    ks[i].velocity = Eigen::Vector3d(0.0, 0.0, 0.02 * std::cos(2.0 * t));
    ks[i].acceleration = Eigen::Vector3d(0.0, 0.0, -0.04 * std::sin(2.0 * t));
  }
  return ks;
}

// The save/restore tests' surface: three Wagner stations in a 40 m/s stream, steps of 2 ms.
const std::vector<StationGeometry>& wagnerStations() {
  static const std::vector<StationGeometry> st = {station(0.5, 1.0), station(0.4, 1.0), station(0.3, 1.0)};
  return st;
}
SectionOptions wagnerOptions() {
  SectionOptions opt;
  opt.unsteady = UnsteadyModel::kWagner;
  return opt;
}
const Eigen::Vector3d kWind(0.0, -40.0, 0.0);
constexpr double kStep = 0.002;
// Steps `surface` through the oscillating kinematics from step `first` to `last`.
void stepThrough(StripSurface& surface, int first, int last) {
  for (int n = first; n <= last; ++n) surface.step(oscillating(n * kStep), kWind, nullptr, n == 0 ? 0.0 : kStep);
}

TEST(StripSurfaceTest, SaveRestoreIsBitForBit) {
  StripSurface surface(wagnerStations(), Atmosphere{}, wagnerOptions());
  stepThrough(surface, 0, 50);
  const StripSurfaceState saved = surface.saveState();
  std::vector<NodeLoad> first;
  for (int n = 51; n <= 100; ++n) {
    stepThrough(surface, n, n);
    const auto l = surface.loads();
    first.insert(first.end(), l.begin(), l.end());
  }
  surface.restoreState(saved);
  std::size_t idx = 0;
  for (int n = 51; n <= 100; ++n) {
    stepThrough(surface, n, n);
    for (const NodeLoad& l : surface.loads()) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(l.force(c), first[idx].force(c));   // exact equality: bit for bit
        ASSERT_EQ(l.moment(c), first[idx].moment(c));
      }
      ++idx;
    }
  }
  // ... and the unsteady state really matters (quasi-steady would differ).
  EXPECT_NE(saved.sections[0].wagner.x1, 0.0);
}

// The angle seeded by an earlier pass (an inflow iteration) equals atan2 to rounding: every flow
// direction around the circle, turned by 1e-12 to 1e-3 rad, including the +-180 deg cut and
// turns too large for the series (both fall back to atan2 itself).
TEST(SectionFlow, AngleFromAnEarlierPassEqualsAtan2ToRounding) {
  const StationGeometry g = station(0.4, 1.0);
  StationKinematics k;
  k.angular_velocity = Eigen::Vector3d(0.3, 0.0, 0.0);  // a pitch rate: b q enters both angles
  const Atmosphere atm;
  const SectionFrame frame = sectionFrame(g, k);
  for (double deg = -180.0; deg < 180.0; deg += 7.3) {
    const double a = deg * kDeg;
    const Eigen::Vector3d air0(0.0, -80.0 * std::cos(a), 80.0 * std::sin(a));
    const SectionFlow earlier = computeSectionFlow(g, frame, k, air0, atm);
    for (double turn : {1e-12, 1e-9, 1e-6, 1e-3}) {
      const Eigen::Vector3d air1 = air0 + Eigen::Vector3d(0.0, 0.0, -80.0 * turn);
      const SectionFlow seeded = computeSectionFlow(g, frame, k, air1, atm, &earlier);
      const SectionFlow direct = computeSectionFlow(g, frame, k, air1, atm);
      // Two units in the last place of the angle: the sum of the earlier angle and the turn is
      // rounded once more than atan2's result.
      const double a34 = std::abs(direct.alpha_34);
      const double ulp = std::nextafter(std::max(a34, 1e-300), 10.0) - std::max(a34, 1e-300);
      EXPECT_LE(std::abs(seeded.alpha_34 - direct.alpha_34), 2.0 * ulp) << deg << " " << turn;
    }
  }
}

// The versioned blob (checkpoint files) carries the same state: a fresh surface restored from it
// continues bit for bit, and a blob of another model or version is refused by name.
TEST(StripSurfaceTest, StateBlobRestoresAFreshSurfaceBitForBit) {
  const auto& st = wagnerStations();
  StripSurface original(st, Atmosphere{}, wagnerOptions());
  stepThrough(original, 0, 30);
  state::StateBlobWriter writer("strip-surface-test", 3);
  writeState(writer, original.saveState());
  const std::vector<std::uint8_t> blob = writer.bytes();

  StripSurface fresh(st, Atmosphere{}, wagnerOptions());
  state::StateBlobReader reader(blob, "strip-surface-test", 3, "test blob");
  fresh.restoreState(readStripSurfaceState(reader, st.size()));
  reader.finish();
  for (int n = 31; n <= 60; ++n) {
    stepThrough(original, n, n);
    stepThrough(fresh, n, n);
    for (std::size_t i = 0; i < st.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(fresh.loads()[i].force(c), original.loads()[i].force(c)) << n;  // bit for bit
        ASSERT_EQ(fresh.loads()[i].moment(c), original.loads()[i].moment(c)) << n;
      }
    }
  }

  const auto error = [&](std::vector<std::uint8_t> bytes, std::string_view kind, std::uint32_t version,
                         std::size_t stations) -> std::string {
    try {
      state::StateBlobReader r(bytes, kind, version, "ckpt/aero.strip");
      readStripSurfaceState(r, stations);
      r.finish();
    } catch (const state::StateBlobError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(error(blob, "strip-surface-test", 3, 3), "(no error)");
  EXPECT_NE(error(blob, "strip-surface-test", 4, 3).find("ckpt/aero.strip: byte"), std::string::npos);
  EXPECT_NE(error(blob, "strip-surface-test", 4, 3).find("expected format version 4 (found 3)"), std::string::npos);
  EXPECT_NE(error(blob, "other-model", 3, 3).find("field 'kind': expected state of kind 'other-model'"),
            std::string::npos);
  EXPECT_NE(error(blob, "strip-surface-test", 3, 4).find("field 'station count': expected 4"), std::string::npos);
  std::vector<std::uint8_t> cut(blob.begin(), blob.end() - 5);
  EXPECT_NE(error(cut, "strip-surface-test", 3, 3).find("more bytes (the blob ends at"), std::string::npos);
  std::vector<std::uint8_t> longer = blob;
  longer.push_back(0);
  EXPECT_NE(error(longer, "strip-surface-test", 3, 3).find("1 bytes left over"), std::string::npos);
  EXPECT_NE(error({'n', 'o', 'p', 'e'}, "strip-surface-test", 3, 3).find("field 'magic'"), std::string::npos);
}

TEST(StripSurfaceTest, LoadScalesWithStripWidth) {
  const Eigen::Vector3d air(0.0, -50.0, 2.0);
  const StationKinematics k;
  const auto a = evaluateSection(station(0.5, 0.1), k, air, Atmosphere{}, SectionOptions{}, SectionState{}, 0.0);
  const auto b = evaluateSection(station(0.5, 0.3), k, air, Atmosphere{}, SectionOptions{}, SectionState{}, 0.0);
  EXPECT_NEAR(b.loads.force.z(), 3.0 * a.loads.force.z(), 1e-10);
}

}  // namespace
}  // namespace swashplate::strip
