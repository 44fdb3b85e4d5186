// The strip aero server and the prescribed-rotor player driven in process, without DDS: the
// player's closed form against finite differences and the solver's rigid blade, the server's
// inflow models in hover, and its bad-input messages.
#include "adapters/aero/strip_server.hpp"
#include "adapters/kinematics/prescribed_rotor.hpp"
#include "adapters/models.hpp"
#include "case.pb.h"
#include "hub/case/case_files.hpp"
#include "hub/case/case_loader.hpp"
#include "hub/case/case_validation.hpp"
#include "hub/protocol/layout.hpp"
#include "solvers/aero/strip/rotor.hpp"
#include "tests/strip/strip_common.hpp"
#include "tests/support/server_lockstep.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace swashplate::testing {
namespace {

namespace kin = protocol::kinematics;
using adapters::PrescribedRotorMotion;
using adapters::prescribedRotorStation;
using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// ------------------------------------------------------------------------------ prescribed rotor
struct Sample {
  Vector3d x, v, w, a, dw;
  Eigen::Matrix3d r;
};
Sample sampleAt(const PrescribedRotorMotion& m, double t, const Vector3d& p) {
  std::array<double, kin::kStride> d{};
  prescribedRotorStation(m, 0.5, t, p, d.data());
  const auto v3 = [&](std::size_t at) { return Vector3d(d[at], d[at + 1], d[at + 2]); };
  const Eigen::Quaterniond q(d[kin::kOrientation], d[kin::kOrientation + 1], d[kin::kOrientation + 2],
                             d[kin::kOrientation + 3]);
  return {v3(kin::kPosition), v3(kin::kVelocity), v3(kin::kAngularVelocity), v3(kin::kAcceleration),
          v3(kin::kAngularAcceleration), q.toRotationMatrix()};
}

TEST(PrescribedRotor, ClosedFormMatchesFiniteDifferences) {
  PrescribedRotorMotion m{30.0, 0.2, 8 * kDeg, 2 * kDeg, -3 * kDeg, 0.3, 4 * kDeg, 1.5 * kDeg, -2 * kDeg};
  const Vector3d p(3.2, 0.05, -0.02);
  const double h = 1e-6;
  for (double t : {0.0, 0.013, 0.071}) {
    const Sample s = sampleAt(m, t, p), minus = sampleAt(m, t - h, p), plus = sampleAt(m, t + h, p);
    // Central differences have O(h^2) truncation and O(eps / h) rounding: about 1e-8 relative here.
    EXPECT_NEAR((s.v - (plus.x - minus.x) / (2 * h)).norm(), 0.0, 1e-6 * s.v.norm());
    EXPECT_NEAR((s.a - (plus.v - minus.v) / (2 * h)).norm(), 0.0, 1e-6 * s.a.norm());
    EXPECT_NEAR((s.dw - (plus.w - minus.w) / (2 * h)).norm(), 0.0, 1e-6 * s.w.norm() * 30.0);
    // dR/dt = skew(omega) R: omega from the rotation between t - h and t + h.
    const Eigen::AngleAxisd turn(plus.r * minus.r.transpose());
    EXPECT_NEAR((s.w - turn.angle() / (2 * h) * turn.axis()).norm(), 0.0, 1e-6 * s.w.norm());
    EXPECT_NEAR(std::abs(s.r.determinant() - 1.0), 0.0, 1e-12);
  }
}

TEST(PrescribedRotor, WithoutFlapMatchesTheSolversRigidBlade) {
  PrescribedRotorMotion m{25.0, 0.0, 7 * kDeg, 1 * kDeg, 2 * kDeg, 0.0, 0.0, 0.0, 0.0};
  strip::RotorDisk disk;
  disk.omega = 25.0;
  const double t = 0.037, radius = 2.7;
  const double psi = 0.5 + m.omega * t;
  const double c = std::cos(psi), s = std::sin(psi);
  const auto ref = strip::rigidBladeStation(disk, psi, radius, m.theta_0 + m.theta_1c * c + m.theta_1s * s,
                                            m.omega * (-m.theta_1c * s + m.theta_1s * c),
                                            -m.omega * m.omega * (m.theta_1c * c + m.theta_1s * s));
  const Sample got = sampleAt(m, t, Vector3d(radius, 0, 0));
  EXPECT_NEAR((got.x - ref.position).norm(), 0.0, 1e-12);
  EXPECT_NEAR((got.r - ref.orientation.toRotationMatrix()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((got.v - ref.velocity).norm(), 0.0, 1e-10);
  EXPECT_NEAR((got.w - ref.angular_velocity).norm(), 0.0, 1e-12);
  EXPECT_NEAR((got.a - ref.acceleration).norm(), 0.0, 1e-9);
  EXPECT_NEAR((got.dw - ref.angular_acceleration).norm(), 0.0, 1e-10);
}

// --------------------------------------------------------------------------------- strip server
cases::LoadedCase loadHover() {
  auto loaded = cases::loadCase(hoverCase());
  cases::inlineReferencedFiles(loaded);
  cases::applyDefaults(loaded.value);
  cases::requireValid(loaded, adapters::modelInfo);
  return loaded;
}

casefile::Participant& participant(casefile::Case& c, const std::string& name) {
  for (auto& p : *c.mutable_participants())
    if (p.name() == name) return p;
  throw std::runtime_error("no participant " + name);
}

std::size_t channel(const std::string& name) {
  const auto channels = adapters::stripChannels();
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name) return i;
  throw std::runtime_error("no channel " + name);
}

// Runs player and strip server in lockstep for `steps` steps; returns the aero outputs.
runtime::StepOutputs runInProcess(const casefile::Case& c, int steps = 0) {
  Lockstep run(c);
  for (int n = 0; n < steps; ++n) run.step(n);
  return run.loads;
}

TEST(StripServer, HoverMatchesClosedForm) {
  auto loaded = loadHover();
  const auto out = runInProcess(loaded.value, 3);
  ASSERT_EQ(out.surfaces.size(), 4u);
  EXPECT_EQ(out.surfaces.at("blade1").size(), 20u * protocol::loads::kStride);
  const double ct = out.sensors[channel("ct")];
  const double ct_ref = closedFormHoverCt(kHoverSigma, kHoverTheta);
  std::printf("[in process] CT = %.6e vs closed form %.6e (err %+.3f%%)\n", ct, ct_ref, 100.0 * (ct / ct_ref - 1.0));
  EXPECT_NEAR(ct / ct_ref - 1.0, 0.0, 0.005);  // 0.5%: inflow angle and 20-strip midpoint sum (case comment)
  // Momentum consistency of the iterated inflow, and induced power C_P = C_T lambda (no drag).
  const double lambda = out.sensors[channel("lambda_i")];
  EXPECT_NEAR(lambda, std::sqrt(ct / 2.0), 1e-10);
  EXPECT_NEAR(out.sensors[channel("cq")] / (ct * lambda) - 1.0, 0.0, 0.005);
  // Thrust is the sum of the station forces along +z; the section channels are consistent.
  double fz = 0.0;
  for (const auto& [name, data] : out.surfaces)
    for (std::size_t i = 0; i < data.size(); i += protocol::loads::kStride) fz += data[i + 2];
  EXPECT_NEAR(fz, out.sensors[channel("thrust")], 1e-9 * fz);
  EXPECT_NEAR(out.sensors[channel("cl_r75")], 2.0 * std::numbers::pi * out.sensors[channel("alpha_r75")] * kDeg, 1e-12);
  EXPECT_NEAR(out.sensors[channel("lambda_r75")], lambda, 1e-12);
  // r/R = 0.75 lies between two strip middles (3.625 m, 3.875 m): ties go to the inner one.
  EXPECT_NEAR(out.sensors[channel("mach_r75")], std::hypot(30.0 * 3.625, lambda * 150.0) / 340.3, 1e-12);
}

TEST(StripServer, InflowModelsAgreeInSteadyHover) {
  auto loaded = loadHover();
  const double ct_uniform = runInProcess(loaded.value).sensors[channel("ct")];
  auto& cfg = *participant(loaded.value, "aero").mutable_strip_aero();
  // At mu = 0 the Drees gradients vanish and steady Pitt-Peters is momentum theory: same CT.
  cfg.set_inflow(casefile::DREES_LINEAR);
  EXPECT_NEAR(runInProcess(loaded.value).sensors[channel("ct")] / ct_uniform - 1.0, 0.0, 1e-9);
  cfg.set_inflow(casefile::PITT_PETERS);
  const auto pp = runInProcess(loaded.value, 5);  // started at its steady state, it stays there
  EXPECT_NEAR(pp.sensors[channel("ct")] / ct_uniform - 1.0, 0.0, 1e-8);
  cfg.set_inflow(casefile::UNIFORM_MOMENTUM);
  cfg.set_unsteady(casefile::WAGNER);  // constant angle of attack: the Wagner states stay at zero
  EXPECT_NEAR(runInProcess(loaded.value, 5).sensors[channel("ct")] / ct_uniform - 1.0, 0.0, 1e-9);
  cfg.set_unsteady(casefile::QUASI_STEADY);
  cfg.set_tip_loss(true);  // Prandtl: a few percent less thrust for 4 blades at this loading
  const double ct_loss = runInProcess(loaded.value).sensors[channel("ct")];
  std::printf("[tip loss] CT %.6e -> %.6e (%+.2f%%)\n", ct_uniform, ct_loss, 100.0 * (ct_loss / ct_uniform - 1.0));
  EXPECT_LT(ct_loss, 0.99 * ct_uniform);
  EXPECT_GT(ct_loss, 0.85 * ct_uniform);
}

// Checkpoint and restore (the runtime's CHECKPOINT/RESTORE hooks): forward flight with cyclic
// pitch, Wagner sections and tip loss, so that the Wagner states, the inflow states and the warm
// start of the inflow iteration all change every step. A fresh server restored from the file
// continues exactly as the original (bit for bit), and so does the original sent back to it.
TEST(StripServer, CheckpointRestoreIsBitForBit) {
  auto loaded = loadHover();
  loaded.value.mutable_flight()->mutable_free_stream()->set_x(40.0);  // mu = 0.27
  auto& player = *participant(loaded.value, "rotor").mutable_prescribed_rotor();
  player.set_cyclic_cos_deg(1.5);
  player.set_cyclic_sin_deg(-4.0);
  auto& cfg = *participant(loaded.value, "aero").mutable_strip_aero();
  cfg.set_unsteady(casefile::WAGNER);
  cfg.set_tip_loss(true);
  cfg.set_inflow(casefile::UNIFORM_MOMENTUM);
  const auto tmp = std::filesystem::temp_directory_path();
  checkRestoreIsBitForBit(loaded.value, 12, 12, tmp / "swashplate_strip_ckpt_uniform", "uniform");
  cfg.set_inflow(casefile::DREES_LINEAR);
  checkRestoreIsBitForBit(loaded.value, 12, 12, tmp / "swashplate_strip_ckpt_drees", "drees");
  cfg.set_inflow(casefile::PITT_PETERS);
  checkRestoreIsBitForBit(loaded.value, 12, 12, tmp / "swashplate_strip_ckpt_pitt_peters", "pitt_peters");
}

TEST(StripServer, RestoreRefusesAnotherModelsCheckpoint) {
  auto loaded = loadHover();
  auto aero = adapters::makeServer(loaded.value, loaded.value.participants(1));
  const auto dir = std::filesystem::temp_directory_path() / "swashplate_strip_ckpt_bad";
  std::filesystem::create_directories(dir);
  try {
    aero->restore(dir / "missing");
    ADD_FAILURE() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_TRUE(contains(e.what(), "aero: cannot read its checkpoint")) << e.what();
    EXPECT_TRUE(contains(e.what(), "aero.strip-state")) << e.what();
  }
  {
    std::ofstream(dir / "aero.strip-state", std::ios::binary) << "SWSPSTAT garbage";
  }
  try {
    aero->restore(dir);
    ADD_FAILURE() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_TRUE(contains(e.what(), "aero.strip-state: byte 8, field 'kind'")) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// The factory defers configuration errors to INITIALIZE (adapters/deferred_failure.hpp).
std::string initializeError(const casefile::Case& c) {
  try {
    runInProcess(c);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(StripServer, PittPetersRunsInForwardFlightAtHighWakeSkew) {
  // mu = 0.27 puts the wake skew near 80 deg, where the solver's L matrix used to be indefinite
  // (both couplings positive) and the server refused; with the Peters & HaQuang signs it runs.
  auto loaded = loadHover();
  loaded.value.mutable_flight()->mutable_free_stream()->set_x(40.0);  // mu = 0.27
  participant(loaded.value, "aero").mutable_strip_aero()->set_inflow(casefile::UNIFORM_MOMENTUM);
  const auto momentum = runInProcess(loaded.value, 10);
  participant(loaded.value, "aero").mutable_strip_aero()->set_inflow(casefile::PITT_PETERS);
  const auto pitt_peters = runInProcess(loaded.value, 40);
  const double li = pitt_peters.sensors[channel("lambda_i")];
  const double li_momentum = momentum.sensors[channel("lambda_i")];
  // Uniform momentum in forward flight: less induced inflow than in hover.
  EXPECT_GT(li_momentum, 0.0);
  EXPECT_LT(li_momentum, std::sqrt(momentum.sensors[channel("ct")] / 2.0));
  // Pitt-Peters' mean inflow is the momentum value up to the C_c coupling of lambda_0 (a few
  // percent here); 10% tells a stable answer from a growing one.
  EXPECT_NEAR(li / li_momentum, 1.0, 0.10) << li << " vs " << li_momentum;
  EXPECT_NEAR(pitt_peters.sensors[channel("ct")] / momentum.sensors[channel("ct")], 1.0, 0.10);
}

TEST(StripServer, UnknownAirfoilNameIsNamed) {
  auto loaded = loadHover();
  loaded.value.mutable_surfaces(2)->mutable_stations(5)->set_airfoil("naca0012");
  const std::string message = initializeError(loaded.value);
  EXPECT_TRUE(contains(message, "participant 'aero'")) << message;
  EXPECT_TRUE(contains(message, "surface 'blade3' station 5")) << message;
  EXPECT_TRUE(contains(message, "airfoil 'naca0012' is not among the case's airfoils (known: 'linear_2pi')")) << message;
}

TEST(StripServer, NonMonotonicTableNamesFileAndLine) {
  auto loaded = loadHover();
  std::string content = loaded.value.airfoils(0).content();
  const auto at = content.find("\n-175 ");
  ASSERT_NE(at, std::string::npos);
  content.replace(at + 1, 4, "-185");  // line 8 of the file: angles must increase
  loaded.value.mutable_airfoils(0)->set_content(content);
  const std::string message = initializeError(loaded.value);
  EXPECT_TRUE(contains(message, "linear_2pi.c81:8")) << message;
  EXPECT_TRUE(contains(message, "-185")) << message;
}

TEST(StripServer, BadConfigAndBadKinematicsAreNamed) {
  auto loaded = loadHover();
  participant(loaded.value, "aero").mutable_strip_aero()->set_radius(0.0);
  EXPECT_TRUE(contains(initializeError(loaded.value), "strip_aero.radius must be > 0 m, found 0"));

  // A zero quaternion (a structure that forgot the orientation) is refused, not normalized.
  auto good = loadHover();
  auto aero = adapters::makeServer(good.value, good.value.participants(1));
  runtime::StepInputs in{0, 0.0, {}, {}};
  for (const auto& s : good.value.surfaces()) in.surfaces[s.name()].assign(20 * kin::kStride, 0.0);
  runtime::StepOutputs out;
  try {
    aero->initialize(in, out);
    ADD_FAILURE() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_TRUE(contains(e.what(), "station 0: orientation quaternion has norm 0")) << e.what();
  }
}

TEST(StripServer, MissingAirfoilFileNamesFileLineAndPath) {
  cases::LoadedCase loaded = cases::parseCase(
      "name: \"x\"\nairfoils {\n  name: \"a\"\n  path: \"no/such.c81\"\n}\n", "/tmp/where/x.case");
  try {
    cases::inlineReferencedFiles(loaded);
    ADD_FAILURE() << "expected CaseInvalid";
  } catch (const cases::CaseInvalid& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "/tmp/where/x.case:4:")) << m;
    EXPECT_TRUE(contains(m, "'no/such.c81' (/tmp/where/no/such.c81): No such file or directory")) << m;
  }
}

}  // namespace
}  // namespace swashplate::testing
