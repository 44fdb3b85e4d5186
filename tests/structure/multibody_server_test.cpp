// The multibody structure server in process, without DDS: marker kinematics and the load map
// (rigid-offset identities, finite differences), the server's stations against the prescribed-rotor
// closed form for the same geometry, and the model checks that case validation reports.
#include "adapters/kinematics/prescribed_rotor.hpp"
#include "adapters/models.hpp"
#include "adapters/structure/markers.hpp"
#include "adapters/structure/multibody_server.hpp"
#include "tests/structure/multibody_test_support.hpp"
#include "case.pb.h"
#include "hub/case/case_files.hpp"
#include "hub/case/case_loader.hpp"
#include "hub/case/case_validation.hpp"
#include "hub/protocol/layout.hpp"
#include "solvers/structure/rotation.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <random>
#include <string>

namespace swashplate::testing {
namespace {

namespace kin = protocol::kinematics;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using structure::Vec6;
constexpr double kDeg = std::numbers::pi / 180.0;

// ------------------------------------------------------------------------------ markers, loads
struct Kinematics {
  Vector3d x, v, w, a, dw;
  Matrix3d r;
};
Kinematics unpack(const double* d) {
  const auto v3 = [&](std::size_t at) { return Vector3d(d[at], d[at + 1], d[at + 2]); };
  const Eigen::Quaterniond q(d[kin::kOrientation], d[kin::kOrientation + 1], d[kin::kOrientation + 2],
                             d[kin::kOrientation + 3]);
  return {v3(kin::kPosition), v3(kin::kVelocity), v3(kin::kAngularVelocity), v3(kin::kAcceleration),
          v3(kin::kAngularAcceleration), q.toRotationMatrix()};
}

// A node moving like a point of a flapping, pitching, spinning blade (the prescribed-rotor closed
// form), and a station fixed to it at an offset.
struct NodeMotion {
  adapters::PrescribedRotorMotion motion{30.0, 0.2, 8 * kDeg, 2 * kDeg, -3 * kDeg, 0.3, 4 * kDeg, 1.5 * kDeg, -2 * kDeg};
  Vector3d node_point{2.0, 0.0, 0.0};
  Kinematics at(double t, const Vector3d& p) const {
    std::array<double, kin::kStride> d{};
    adapters::prescribedRotorStation(motion, 0.4, t, p, d.data());
    return unpack(d.data());
  }
  Kinematics station(double t, const adapters::MarkerStation& st) const {
    const Kinematics n = at(t, node_point);
    std::array<double, kin::kStride> d{};
    Vec6 vel, acc;
    vel << n.v, n.w;
    acc << n.a, n.dw;
    adapters::markerKinematics(st, {n.x, n.r}, vel, acc, d.data());
    return unpack(d.data());
  }
};

TEST(MultibodyMarkers, KinematicsMatchFiniteDifferencesAndTheRigidBlade) {
  const NodeMotion m;
  // Station 0.7 m outboard of the node, 5 cm ahead of it, 2 cm up, its frame turned 3 deg about e1
  // (all in the blade frame at psi = 0), bound at t = 0.
  const Vector3d p(2.7, 0.05, 0.02);
  const Kinematics n0 = m.at(0.0, m.node_point), s0 = m.at(0.0, p);
  const Matrix3d station_frame = s0.r * Eigen::AngleAxisd(3 * kDeg, Vector3d::UnitX()).toRotationMatrix();
  const adapters::MarkerStation st = adapters::bindStation(0, {n0.x, n0.r}, s0.x, station_frame);
  const double h = 1e-6;
  for (double t : {0.0, 0.017, 0.09}) {
    const Kinematics s = m.station(t, st), minus = m.station(t - h, st), plus = m.station(t + h, st);
    // Central differences: O(h^2) truncation, O(eps/h) rounding, ~1e-8 relative.
    EXPECT_NEAR((s.v - (plus.x - minus.x) / (2 * h)).norm(), 0.0, 1e-6 * s.v.norm()) << t;
    EXPECT_NEAR((s.a - (plus.v - minus.v) / (2 * h)).norm(), 0.0, 1e-6 * s.a.norm()) << t;
    const Eigen::AngleAxisd turn(plus.r * minus.r.transpose());
    EXPECT_NEAR((s.w - turn.angle() * turn.axis() / (2 * h)).norm(), 0.0, 1e-6 * s.w.norm()) << t;
    EXPECT_NEAR((s.dw - (plus.w - minus.w) / (2 * h)).norm(), 0.0, 1e-6 * s.w.norm() * 30.0) << t;
    // The station is a point of the same rigid blade: the closed form at p must agree exactly.
    const Kinematics exact = m.at(t, p);
    EXPECT_NEAR((s.x - exact.x).norm(), 0.0, 1e-12);
    EXPECT_NEAR((s.v - exact.v).norm(), 0.0, 1e-10);
    EXPECT_NEAR((s.a - exact.a).norm(), 0.0, 1e-8);
    EXPECT_NEAR((s.r - exact.r * Eigen::AngleAxisd(3 * kDeg, Vector3d::UnitX()).toRotationMatrix()).norm(), 0.0, 1e-12);
  }
}

TEST(MultibodyMarkers, LoadMapPreservesForceAndMomentAboutAnyPoint) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto random = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  std::vector<Vector3d> nodes;
  for (int i = 0; i < 5; ++i) nodes.push_back(3.0 * random());
  Vector3d station_force = Vector3d::Zero(), node_force = Vector3d::Zero();
  const Vector3d o = 10.0 * random();  // any reference point
  Vector3d station_moment = Vector3d::Zero(), node_moment = Vector3d::Zero();
  for (int k = 0; k < 40; ++k) {
    const Vector3d p = 3.0 * random();
    std::array<double, 6> load{};
    const Vector3d f = 100.0 * random(), m = 20.0 * random();
    for (int i = 0; i < 3; ++i) load[static_cast<std::size_t>(i)] = f(i), load[static_cast<std::size_t>(3 + i)] = m(i);
    const Vector3d& x = nodes[static_cast<std::size_t>(k) % nodes.size()];
    const Vec6 on_node = adapters::stationLoadOnNode(p, x, load.data());
    station_force += f;
    station_moment += m + (p - o).cross(f);
    node_force += on_node.head<3>();
    node_moment += on_node.tail<3>() + (x - o).cross(on_node.head<3>());
  }
  EXPECT_NEAR((node_force - station_force).norm(), 0.0, 1e-11 * station_force.norm());
  EXPECT_NEAR((node_moment - station_moment).norm(), 0.0, 1e-11 * station_moment.norm());
}

// ------------------------------------------------------------------------------ the server
TEST(MultibodyServer, StiffRotorStationsMatchPrescribedRotor) {
  const cases::LoadedCase loaded = loadFile(sourceRoot() / "cases" / "stiff_rotor_strip_hover.case");
  const casefile::Case& c = loaded.value;
  ASSERT_TRUE(cases::validateCase(loaded, adapters::modelInfo).empty())
      << cases::formatDiagnostics(cases::validateCase(loaded, adapters::modelInfo));
  const casefile::Participant& p = c.participants(0);
  auto server = adapters::makeServer(c, p);
  server->connect({}, {});
  runtime::StepOutputs out;
  server->initialize({}, out);
  const adapters::PrescribedRotorMotion motion{30.0, 0.0, 6 * kDeg, 0, 0, 0, 0, 0, 0};
  // Zero loads: the stiff blades only stretch under centrifugal force (~m Omega^2 R^2 / (2 EA) =
  // 1e-5 m); each step must stay within a few 1e-5 of the rigid closed form.
  runtime::StepInputs loads;
  for (const auto& s : p.surfaces()) loads.surfaces[s].assign(20 * 6, 0.0);
  const double dt = c.time().dt();
  for (int n = 0; n <= 10; ++n) {
    if (n > 0) {
      runtime::StepContext ctx;
      ctx.tag.step = n - 1;
      ctx.time = (n - 1) * dt;
      ctx.dt = dt;
      out = {};
      server->advance(ctx, loads, out);
    }
    double worst_x = 0, worst_r = 0, worst_v = 0, worst_w = 0, worst_a = 0;
    for (int k = 0; k < p.surfaces_size(); ++k) {
      const auto& data = out.surfaces.at(p.surfaces(k));
      const casefile::Surface& surface = c.surfaces(k);
      ASSERT_EQ(data.size(), static_cast<std::size_t>(surface.stations_size()) * kin::kStride);
      for (int i = 0; i < surface.stations_size(); ++i) {
        const auto& rp = surface.stations(i).reference_point();
        std::array<double, kin::kStride> exact{};
        adapters::prescribedRotorStation(motion, 2 * std::numbers::pi * k / 4, n * dt, {rp.x(), rp.y(), rp.z()},
                                         exact.data());
        const Kinematics a = unpack(&data[static_cast<std::size_t>(i) * kin::kStride]), b = unpack(exact.data());
        worst_x = std::max(worst_x, (a.x - b.x).norm());
        worst_r = std::max(worst_r, (a.r - b.r).norm());
        worst_v = std::max(worst_v, (a.v - b.v).norm());
        worst_w = std::max(worst_w, (a.w - b.w).norm());
        worst_a = std::max(worst_a, (a.a - b.a).norm());
      }
    }
    if (n == 0) {
      // Reference configuration and rigid initial rotation: the same numbers up to round-off.
      EXPECT_LT(worst_x, 1e-12);
      EXPECT_LT(worst_r, 1e-12);
      EXPECT_LT(worst_v, 1e-10);
      EXPECT_LT(worst_w, 1e-12);
      EXPECT_LT(worst_a, 1e-8);
    } else {
      EXPECT_LT(worst_x, 1e-4) << "step " << n;
      EXPECT_LT(worst_r, 1e-4) << "step " << n;
      // Of 150 m/s at the tip: the blades start unstretched, so centrifugal force rings their axial
      // modes (~1e4 rad/s, amplitude ~4e-6 m: ~0.04 m/s), slowly damped by rho_inf.
      EXPECT_LT(worst_v, 1e-3 * 150.0) << "step " << n;
      EXPECT_LT(worst_w, 1e-2) << "step " << n;
    }
    if (n == 10)
      std::printf("[stiff rotor vs prescribed_rotor, 10 steps, zero load] |dx| %.2e m, |dR| %.2e, |dv| %.2e m/s, "
                  "|dw| %.2e rad/s\n",
                  worst_x, worst_r, worst_v, worst_w);
  }
}


// A pitch bearing driven by an actuator channel: phi = scale u + offset, reached at the end of each
// coupling step (ramped over it), with the joint angle, rate and the blade's rotation as sensors.
// Gravity is on: from rest with no force at all, DynamicSolver takes the zero first residual as its
// divergence reference and calls the next (round-off) residual diverging (reported to issue 3).
TEST(MultibodyServer, RevoluteDrivenByAnActuatorFollowsTheCommand) {
  const std::string text = R"(name: "pitch"
time { start: 0 end: 1 dt: 0.01 }
participants { name: "blade" role: STRUCTURE model: "multibody" multibody {
  nodes { name: "p0" }
  nodes { name: "p1" position { x: 0.5 } }
  nodes { name: "p2" position { x: 1 } }
  sections { name: "s" ea: 1e9 ga2: 1e8 ga3: 1e8 gj: 1e6 ei2: 1e6 ei3: 1e7 mass_per_length: 5 i22: 0.001 i33: 0.01 }
  beams { name: "e" nodes: ["p0", "p1", "p2"] section: "s" }
  joints { name: "bearing" type: REVOLUTE node_b: "p0" axis { x: 1 } driver { actuator: "ctl.pitch" scale: 0.5 offset: 0.01 } }
  gravity { z: -9.81 }
  solver { substeps: 4 }
  sensors { name: "angle" kind: JOINT_ANGLE target: "bearing" }
  sensors { name: "rate" kind: JOINT_RATE target: "bearing" }
  sensors { name: "tip_pitch" kind: NODE_ROTATION target: "p2" component: 0 }
  sensors { name: "bearing_moment" kind: JOINT_MOMENT target: "bearing" component: 0 }
} }
)";
  const cases::LoadedCase loaded = load(text);
  // The case lacks an AERO participant (the in-process test needs none); the model itself is valid.
  for (const auto& d : cases::validateCase(loaded, adapters::modelInfo))
    EXPECT_FALSE(contains(d.field, "multibody")) << d.format();
  auto server = adapters::makeMultibody(loaded.value, loaded.value.participants(0));
  EXPECT_THROW(server->connect({}, {{"ctl", {{"collective", "rad", ""}}}}), std::runtime_error)
      << "a channel no controller publishes is named at connect";
  server = adapters::makeMultibody(loaded.value, loaded.value.participants(0));
  server->connect({}, {{"ctl", {{"collective", "rad", ""}, {"pitch", "rad", ""}}}});
  runtime::StepOutputs out;
  server->initialize({}, out);
  EXPECT_EQ(out.sensors[0], 0.0);
  const double dt = 0.01;
  double previous = 0.0;
  double iterations = 0.0;  // the newton_iterations channel, summed
  for (int n = 0; n < 20; ++n) {
    const double u = 0.2 * std::sin(0.3 * n);
    runtime::StepInputs in;
    in.signals["ctl"] = {99.0, u};  // the first channel is not ours
    runtime::StepContext ctx;
    ctx.tag.step = n;
    ctx.time = n * dt;
    ctx.dt = dt;
    out = {};
    server->advance(ctx, in, out);
    const double phi = 0.5 * u + 0.01;
    EXPECT_NEAR(out.sensors[0], phi, 1e-9) << n;                       // the constraint tolerance
    // The C1 command path ends each step at the step's secant rate. Generalized alpha with index-3
    // constraints holds the angle exactly but its velocities only follow the path: with 4 substeps
    // within 0.2 rad/s of a 3 rad/s peak (with 1 substep they ring up to twice the rate).
    EXPECT_NEAR(out.sensors[1], (phi - previous) / dt, 0.2) << n;
    EXPECT_NEAR(out.sensors[2], phi, 1e-5) << n;                       // a stiff blade turns with its root
    previous = phi;
    iterations += out.sensors.back();
  }
  // The bearing drives the blade's pitch inertia: its moment about x is not zero while it turns.
  EXPECT_GT(std::abs(out.sensors[3]), 0.0);
  // The benchmark's profile (multibodyProfile) counts what the channels report, and the solver's
  // split lies inside the solve part (4 substeps a step).
  const std::optional<adapters::MultibodyProfile> profile = adapters::multibodyProfile(*server);
  ASSERT_TRUE(profile.has_value());
  EXPECT_EQ(profile->steps, 20);
  EXPECT_EQ(static_cast<double>(profile->iterations), iterations);
  EXPECT_EQ(profile->solver.steps, 80);
  EXPECT_EQ(profile->solver.iterations, profile->iterations);
  const structure::DynamicStats& s = profile->solver;
  EXPECT_GT(profile->solveSeconds, 0.0);
  EXPECT_LE(s.residualSeconds + s.jacobianSeconds + s.factorSeconds + s.solveSeconds, profile->solveSeconds);
  EXPECT_GE(profile->loadSeconds, 0.0);
  EXPECT_GT(profile->markerSeconds + profile->sensorSeconds, 0.0);
}


// A hub driven about +z at `omega`, a straight blade along +x of length 1 clamped to it, made of
// `elements` beams of 2 or 3 nodes with section `section`, the whole model started turning rigidly
// (`initial` is added to initial_rotation); `extra` goes at the end of the multibody block.
std::string spinningBlade(const std::string& name, double dt, int elements, int beam_nodes, double omega,
                          const std::string& section, const std::string& initial, const std::string& extra) {
  const int nodes = elements * (beam_nodes - 1);
  std::string text = "name: \"" + name + "\"\ntime { start: 0 end: 10 dt: " + fmt::format("{}", dt) + " }\n" +
                     "participants { name: \"blade\" role: STRUCTURE model: \"multibody\" multibody {\n"
                     "  nodes { name: \"hub\" }\n";
  for (int i = 0; i <= nodes; ++i)
    text += fmt::format("  nodes {{ name: \"n{}\" position {{ x: {} }} }}\n", i, static_cast<double>(i) / nodes);
  text += "  sections { name: \"s\" " + section + " }\n";
  for (int e = 0; e < elements; ++e) {
    std::string list;
    for (int k = 0; k < beam_nodes; ++k) list += fmt::format("{}\"n{}\"", k ? ", " : "", e * (beam_nodes - 1) + k);
    text += fmt::format("  beams {{ name: \"e{}\" nodes: [{}] section: \"s\" }}\n", e, list);
  }
  text += fmt::format("  joints {{ name: \"shaft\" type: REVOLUTE node_b: \"hub\" axis {{ z: 1 }} driver {{ function {{ "
                      "rate: {} }} }} }}\n",
                      omega) +
          "  joints { name: \"root\" type: CLAMP node_a: \"hub\" node_b: \"n0\" }\n" +
          fmt::format("  initial_rotation {{ axis {{ z: 1 }} speed: {} {} }}\n", omega, initial) + extra + "} }\n";
  return text;
}

// Steady-rotation equilibrium before the first step: a uniform bar turning at Omega about its root
// stretches by u(L) = m Omega^2 L^3 / (3 EA) (N(x) = m Omega^2 (L^2 - x^2)/2 integrated over EA); the
// server starts from there, so the tip stays there instead of ringing between 0 and 2u.
TEST(MultibodyServer, SteadyRotationEquilibriumStartsStretched) {
  const double ea = 1e5, mass = 1.0, omega = 10.0, length = 1.0;
  const double u_exact = mass * omega * omega * length * length * length / (3 * ea);
  const std::string text = spinningBlade(
      "spin", 0.002, 10, 2, omega, "ea: 1e5 ga2: 1e5 ga3: 1e5 gj: 10 ei2: 10 ei3: 10 mass_per_length: 1 i22: 1e-5 i33: 1e-5",
      "steady_equilibrium: true",
      "  sensors { name: \"tip_radial\" kind: NODE_POSITION target: \"n10\" component: 0 frame_node: \"hub\" }\n"
      "  sensors { name: \"root_tension\" kind: BEAM_FORCE target: \"e0\" component: 0 }\n");
  const cases::LoadedCase loaded = load(text);
  auto server = adapters::makeMultibody(loaded.value, loaded.value.participants(0));
  server->connect({}, {});
  runtime::StepOutputs out;
  server->initialize({}, out);
  // Linear elements with the load integrated exactly give the exact nodal displacement of the bar
  // (the geometric nonlinearity is of the order of the strain, 3e-4).
  const double stretch = out.sensors[0] - length;
  EXPECT_NEAR(stretch / u_exact - 1.0, 0.0, 0.005) << out.sensors[0];
  // Tension at the first element's midpoint x = 0.05 L: m Omega^2 (L^2 - x^2) / 2.
  EXPECT_NEAR(out.sensors[1] / (mass * omega * omega * (1.0 - 0.05 * 0.05) / 2.0) - 1.0, 0.0, 0.005) << out.sensors[1];
  double worst = 0.0;
  for (int n = 0; n < 50; ++n) {
    runtime::StepContext ctx;
    ctx.tag.step = n;
    ctx.time = n * 0.002;
    ctx.dt = 0.002;
    out = {};
    server->advance(ctx, {}, out);
    worst = std::max(worst, std::abs((out.sensors[0] - length) / u_exact - 1.0));
  }
  // In the inertial frame the dynamic solution at steady rotation is the same equilibrium (the
  // static one omits Coriolis, which vanishes for a steady state): no ring.
  EXPECT_LT(worst, 0.01);
  std::printf("[steady-rotation start] tip stretch %.6e m vs m Omega^2 L^3/(3 EA) = %.6e m; worst drift over 50 steps "
              "%.2e of it\n",
              stretch, u_exact, worst);
}

// A free shaft (the governor cases: a revolute without a driver, the rotor speed from an applied
// torque) is a mechanism of the rotating-frame statics: nothing resists the rotor turning about its
// axis. The steady-rotation equilibrium holds it (multibody_model.hpp, shaft_holds) and so lands on
// the driven shaft's equilibrium, at the start angle; unheld, the singular direction left the shipped
// BO105 free-shaft rotor turned by -0.071 rad, and this one by 1.57 rad.
TEST(MultibodyServer, SteadyRotationEquilibriumHoldsAFreeShaft) {
  const std::string section =
      "ea: 1e5 ga2: 1e5 ga3: 1e5 gj: 10 ei2: 20 ei3: 40 mass_per_length: 1 i22: 1e-5 i33: 1e-5";
  const std::string sensors =
      "  loads { node: \"n10\" force { y: 0.2 z: 0.5 } }\n"
      "  bodies { name: \"hub_inertia\" node: \"hub\" mass: 2 inertia_diagonal { x: 1 y: 1 z: 1 } }\n"
      "  sensors { name: \"tip_radial\" kind: NODE_POSITION target: \"n10\" component: 0 frame_node: \"hub\" }\n"
      "  sensors { name: \"tip_z\" kind: NODE_POSITION target: \"n10\" component: 2 }\n"
      "  sensors { name: \"shaft_angle\" kind: JOINT_ANGLE target: \"shaft\" }\n"
      "  sensors { name: \"hub_x\" kind: NODE_POSITION target: \"n10\" component: 1 }\n";
  const std::string driven = spinningBlade("held", 0.002, 10, 2, 10.0, section, "steady_equilibrium: true", sensors);
  std::string free = driven;
  const std::string driver = " driver { function { rate: 10 } }";
  ASSERT_NE(free.find(driver), std::string::npos);
  free.erase(free.find(driver), driver.size());
  const auto start = [](const std::string& text) {
    const cases::LoadedCase loaded = load(text);
    auto server = adapters::makeMultibody(loaded.value, loaded.value.participants(0));
    server->connect({}, {});
    runtime::StepOutputs out;
    server->initialize({}, out);
    return out.sensors;
  };
  const std::vector<double> a = start(driven), b = start(free);
  std::printf("[free-shaft equilibrium] driven: tip radial %.12f z %.3e y %.3e; free: %.12f %.3e %.3e, shaft %.2e rad\n",
              a[0], a[1], a[3], b[0], b[1], b[3], b[2]);
  EXPECT_GT(a[1], 1e-4);  // the tip load bends the blade: a non-trivial equilibrium
  // The tip load's lag component is a torque of 0.2 N m about the shaft, which the hold carries as
  // the driver does, deflecting by torque / k (k: the iteration matrix's largest diagonal): 1e-7
  // rad here. Unheld, this case "converged" with the rotor turned by 1.57 rad (the dead load swung
  // radial). TOLERANCE 1e-6 rad and 1e-6 m.
  EXPECT_NEAR(b[2], 0.0, 1e-6);
  EXPECT_NEAR(b[3], a[3], 1e-6);  // in-plane tip position: the rotor is not turned
  EXPECT_NEAR(b[0], a[0], 1e-6);
  EXPECT_NEAR(b[1], a[1], 1e-6);
}

// ------------------------------------------------------------------------------ case validation
// A hub driven at 10 rad/s about z and a two-element blade clamped to it; one wet surface.
const std::string kSmall = R"(name: "mb_small"
time { start: 0 end: 0.01 dt: 0.001 }
participants {
  name: "rotor"
  role: STRUCTURE
  model: "multibody"
  surfaces: ["blade"]
  multibody {
    nodes { name: "hub" }
    nodes { name: "n0" }
    nodes { name: "n1" position { x: 1 } }
    nodes { name: "n2" position { x: 2 } }
    sections { name: "s" ea: 1e8 ga2: 1e7 ga3: 1e7 gj: 1e5 ei2: 1e5 ei3: 1e6 mass_per_length: 5 i22: 0.001 i33: 0.01 }
    beams { name: "e0" nodes: ["n0", "n1"] section: "s" }
    beams { name: "e1" nodes: ["n1", "n2"] section: "s" }
    bodies { name: "tip_mass" node: "n2" mass: 2 }
    joints { name: "shaft" type: REVOLUTE node_b: "hub" axis { z: 1 } driver { function { rate: 10 } } }
    joints { name: "root" type: CLAMP node_a: "hub" node_b: "n0" }
    markers { surface: "blade" nodes: ["n0", "n1", "n2"] }
    sensors { name: "tip_z" kind: NODE_POSITION target: "n2" component: 2 }
  }
}
participants { name: "aero" role: AERO model: "null" null_physics {} }
surfaces {
  name: "blade"
  stations { reference_point { x: 0.5 } span_start: 0 span_end: 1 chord: 0.1 }
  stations { reference_point { x: 1.5 } span_start: 1 span_end: 2 chord: 0.1 }
}
)";

TEST(MultibodyValidation, TheSmallModelIsValid) {
  const auto diagnostics = diagnose(kSmall);
  EXPECT_TRUE(diagnostics.empty()) << cases::formatDiagnostics(diagnostics);
  // Its sensors become output channels the validator knows.
  EXPECT_TRUE(diagnose(replaced(kSmall, "name: \"mb_small\"", "name: \"mb_small\" output { channels: [\"rotor.tip_z\", "
                                                               "\"rotor.newton_iterations\"] }"))
                  .empty());
}

TEST(MultibodyValidation, BeamOnAMissingNode) {
  const std::string text = replaced(kSmall, "nodes: [\"n1\", \"n2\"]", "nodes: [\"n1\", \"n9\"]");
  expectDiagnostic(text, "participants[0].multibody.beams[1].nodes[1]", "nodes: [\"n1\", \"n9\"]",
                   {"expected the name of a node", "found 'n9'"});
}

TEST(MultibodyValidation, JointOnAMissingNode) {
  const std::string text = replaced(kSmall, "node_a: \"hub\" node_b: \"n0\"", "node_a: \"hubb\" node_b: \"n0\"");
  expectDiagnostic(text, "participants[0].multibody.joints[1].node_a", "node_a: \"hubb\"", {"found 'hubb'"});
}

TEST(MultibodyValidation, DuplicateNames) {
  const std::string text = replaced(kSmall, "nodes { name: \"n2\"", "nodes { name: \"n1\"");
  expectDiagnostic(text, "participants[0].multibody.nodes[3].name", "nodes { name: \"n1\" position { x: 2 }",
                   {"unique node names", "'n1' again"});
}

TEST(MultibodyValidation, IndefiniteAndSingularSectionalStiffness) {
  // Full form: EA, GA2, GA3, GJ, EI2 positive, EI3 negative.
  const std::string upper = "stiffness_upper: [1e8, 0, 0, 0, 0, 0, 1e7, 0, 0, 0, 0, 1e7, 0, 0, 0, 1e5, 0, 0, 1e5, 0, -1e6] "
                            "mass_upper: [5, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0, 5, 0, 0, 0, 0.011, 0, 0, 0.001, 0, 0.01]";
  std::string text = replaced(kSmall, "sections { name: \"s\" ea: 1e8 ga2: 1e7 ga3: 1e7 gj: 1e5 ei2: 1e5 ei3: 1e6",
                              "sections { name: \"s\" " + upper);
  text = replaced(text, "mass_per_length: 5 i22: 0.001 i33: 0.01 }", "}");
  expectDiagnostic(text, "participants[0].multibody.sections[0].stiffness_upper", "stiffness_upper",
                   {"positive definite sectional stiffness", "-1e+06", "indefinite"});
  // Singular: a coupling that makes the EI2-EI3 block rank one.
  const std::string singular = replaced(text, "1e5, 0, -1e6]", "1e5, 1e5, 1e5]");
  expectDiagnostic(singular, "participants[0].multibody.sections[0].stiffness_upper", "stiffness_upper",
                   {"positive definite sectional stiffness", "singular"});
  // Shorthand form: a zero bending stiffness.
  expectDiagnostic(replaced(kSmall, "ei2: 1e5", "ei2: 0"), "participants[0].multibody.sections[0].ei2", "ei2: 0",
                   {"expected > 0", "EI2", "found 0"});
}

TEST(MultibodyValidation, NonPositiveMass) {
  expectDiagnostic(replaced(kSmall, "mass_per_length: 5", "mass_per_length: -5"),
                   "participants[0].multibody.sections[0].mass_per_length", "mass_per_length: -5",
                   {"expected > 0 kg/m", "found -5"});
  expectDiagnostic(replaced(kSmall, "node: \"n2\" mass: 2", "node: \"n2\" mass: 0"),
                   "participants[0].multibody.bodies[0].mass", "bodies {", {"rigid body mass", "found 0"});
}

TEST(MultibodyValidation, UnconstrainedMechanismNamesTheFreeNode) {
  // A node no beam and no joint holds.
  const std::string loose = replaced(kSmall, "nodes { name: \"n2\" position { x: 2 } }",
                                     "nodes { name: \"n2\" position { x: 2 } }\n    nodes { name: \"loose\" position { x: 3 } }");
  expectDiagnostic(loose, "participants[0].multibody.nodes[4]", "name: \"loose\"",
                   {"node 'loose'", "is not held", "unconstrained mechanism"});
  // The blade not clamped to the hub: it floats (rigid-body modes of n0..n2).
  const std::string unclamped = replaced(kSmall, "    joints { name: \"root\" type: CLAMP node_a: \"hub\" node_b: \"n0\" }\n", "");
  const auto diagnostics = diagnose(unclamped);
  ASSERT_FALSE(diagnostics.empty());
  bool named = false;
  for (const auto& d : diagnostics)
    named = named || (contains(d.message, "unconstrained mechanism") &&
                      (contains(d.message, "node 'n0'") || contains(d.message, "node 'n1'") ||
                       contains(d.message, "node 'n2'")));
  EXPECT_TRUE(named) << cases::formatDiagnostics(diagnostics);
  // A free revolute is a mechanism by design (a shaft for a governor): not an error.
  EXPECT_TRUE(diagnose(replaced(kSmall, "driver { function { rate: 10 } }", "")).empty());
}

TEST(MultibodyValidation, MarkerAndSensorReferences) {
  expectDiagnostic(replaced(kSmall, "markers { surface: \"blade\"", "markers { surface: \"wing\""),
                   "participants[0].multibody.markers[0].surface", "markers {", {"found 'wing'", "'blade'"});
  expectDiagnostic(replaced(kSmall, "    bodies {", "    initial_rotation { axis { z: 1 } speed: 10 center { x: 1 } "
                                                     "steady_equilibrium: true }\n    bodies {"),
                   "participants[0].multibody.initial_rotation.center", "center { x: 1 }",
                   {"expected center (0, 0, 0) with steady_equilibrium", "found (1, 0, 0)"});
  expectDiagnostic(replaced(kSmall, "target: \"n2\" component: 2", "target: \"n2\" component: 3"),
                   "participants[0].multibody.sensors[0].component", "component: 3", {"0, 1 or 2", "found 3"});
}


// ------------------------------------------------------------------------------ dynamics
// Rotating uniform cantilever, no hub offset (issue 3, item 4): with lambda = Omega sqrt(m L^4/EI)
// = 4 the first flap frequency is 5.5850 sqrt(EI/(m L^4)) (Wright et al.; the Southwell-type
// rotating-beam values the solver's modal test also uses). Here through the server: a hub driven at
// Omega, a blade of 10 three-node beams clamped to it, started turning rigidly, excited by a smooth
// tip moment pulse through an ACTUATOR channel (MbTorque), then left free; the flap period is
// measured from upward zero crossings of the tip's z in the hub frame.
TEST(MultibodyDynamics, RotatingCantileverFlapFrequencyFromFreeResponse) {
  const double omega = 4.0, nu_ref = 5.5850;  // L = m = EI = 1: frequencies in rad/s
  const double period = 2 * std::numbers::pi / nu_ref;
  const int steps_per_period = 200;
  // EA/EI = 1e5: close to inextensible (the closed form's assumption) without the axial modes of 1e6.
  const std::string text = spinningBlade(
      "rotating_beam", period / steps_per_period, 10, 3, omega,
      "ea: 1e5 ga2: 1e5 ga3: 1e5 gj: 1 ei2: 1 ei3: 10 mass_per_length: 1 i22: 1e-6 i33: 1e-6", "",
      "  torques { node: \"n20\" axis { y: 1 } actuator: \"ctl.u\" }\n"
      "  solver { rho_inf: 0.9 }\n"
      "  sensors { name: \"tip_flap\" kind: NODE_POSITION target: \"n20\" component: 2 frame_node: \"hub\" }\n");
  const cases::LoadedCase loaded = load(text);
  const double dt = loaded.value.time().dt();
  auto server = adapters::makeMultibody(loaded.value, loaded.value.participants(0));
  server->connect({}, {{"ctl", {{"u", "N m", ""}}}});
  runtime::StepOutputs out;
  server->initialize({}, out);
  ASSERT_EQ(out.sensors.size(), 2u);
  EXPECT_EQ(out.sensors[0], 0.0);
  std::vector<double> t{0.0}, z{0.0};
  const int steps = 6 * steps_per_period;
  for (int n = 0; n < steps; ++n) {
    const double time = n * dt;
    const double pulse = time < period ? std::pow(std::sin(std::numbers::pi * time / period), 2) : 0.0;
    runtime::StepInputs in;
    in.level = n;
    in.signals["ctl"] = {-2e-3 * pulse};  // about -y: tip up
    runtime::StepContext ctx;
    ctx.tag.step = n;
    ctx.time = time;
    ctx.dt = dt;
    out = {};
    server->advance(ctx, in, out);
    t.push_back(time + dt);
    z.push_back(out.sensors[0]);
  }
  std::vector<double> crossings;
  for (std::size_t i = 1; i < z.size(); ++i)
    if (t[i] > 1.5 * period && z[i - 1] < 0.0 && z[i] >= 0.0)
      crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-z[i - 1]) / (z[i] - z[i - 1]));
  ASSERT_GE(crossings.size(), 3u);
  const double measured = 2 * std::numbers::pi * static_cast<double>(crossings.size() - 1) /
                          (crossings.back() - crossings.front());
  const double peak = *std::max_element(z.begin(), z.end());
  EXPECT_GT(peak, 1e-4) << "the pulse must move the tip";
  // 0.5% (issue 3): generalized alpha at 200 steps per period lengthens it by ~(w h)^2/12 = 8e-5.
  EXPECT_NEAR(measured / nu_ref - 1.0, 0.0, 0.005) << "measured " << measured << " rad/s";
  std::printf("[rotating cantilever through the server, lambda = %.0f] flap %.5f vs %.4f (err %+.3f%%), tip peak %.2e m\n",
              omega, measured, nu_ref, 100.0 * (measured / nu_ref - 1.0), peak);
}


// The case's solver.integrator reaches the dynamic solver. A rigid pendulum (1 kg at 1 m from a
// revolute about y, J = 1.01 kg m^2 about the hinge) released from the horizontal at a coarse step
// (h = 0.1 s, omega h ~ 0.3): E = J rate^2 / 2 - m g l sin(angle) is 0 at the start. The
// energy-preserving scheme keeps it (to the Newton tolerance), the energy-decaying one lowers it
// at every step and visibly by the end, and generalized-alpha gives neither.
TEST(MultibodyServer, IntegratorOptionSelectsTheScheme) {
  const std::string base = R"(name: "pendulum"
time { start: 0 end: 4 dt: 0.1 }
participants { name: "arm" role: STRUCTURE model: "multibody" multibody {
  nodes { name: "p" }
  bodies { name: "bob" node: "p" mass: 1 cg_offset { x: 1 } inertia_diagonal { x: 0.01 y: 0.01 z: 0.01 } }
  joints { name: "hinge" type: REVOLUTE node_b: "p" axis { y: 1 } }
  gravity { z: -9.81 }
  solver { substeps: 1 rho_inf: 0.5 residual_tolerance: 1e-12 increment_tolerance: 1e-12 INTEGRATOR }
  sensors { name: "angle" kind: JOINT_ANGLE target: "hinge" }
  sensors { name: "rate" kind: JOINT_RATE target: "hinge" }
} }
)";
  const double mgl = 9.81;
  auto energies = [&](const std::string& integrator) {
    const cases::LoadedCase loaded = load(replaced(base, "INTEGRATOR", integrator));
    for (const auto& d : cases::validateCase(loaded, adapters::modelInfo))
      EXPECT_FALSE(contains(d.field, "multibody")) << d.format();
    const casefile::Participant& p = loaded.value.participants(0);
    auto server = adapters::makeMultibody(loaded.value, p);
    server->connect({}, {});
    runtime::StepOutputs out;
    server->initialize({}, out);
    std::vector<double> e;
    for (int n = 0; n < 40; ++n) {
      advanceServer(*server, loaded.value, p, n, {}, out);
      const double angle = out.sensors[sensorIndex(p, "angle")], rate = out.sensors[sensorIndex(p, "rate")];
      e.push_back(0.5 * 1.01 * rate * rate - mgl * std::sin(angle));
    }
    return e;
  };
  const auto preserving = energies("integrator: ENERGY_PRESERVING");
  for (std::size_t n = 0; n < preserving.size(); ++n) EXPECT_NEAR(preserving[n], 0.0, 1e-8 * mgl) << n;
  const auto decaying = energies("integrator: ENERGY_DECAYING");
  EXPECT_LT(decaying[0], 0.0);
  for (std::size_t n = 1; n < decaying.size(); ++n) EXPECT_LE(decaying[n], decaying[n - 1] + 1e-10 * mgl) << n;
  EXPECT_LT(decaying.back(), -1e-2 * mgl) << "alpha = 1/6 at omega h ~ 0.3 dissipates visibly";
  const auto alpha = energies("");  // default generalized-alpha
  double drift = 0.0;
  for (double v : alpha) drift = std::max(drift, std::abs(v));
  EXPECT_GT(drift, 1e-6 * mgl) << "generalized-alpha does not conserve this energy exactly";
}

TEST(MultibodyValidation, EnergySchemesRefuseTheCorotatedMatrix) {
  const std::string text =
      replaced(kSmall, "sensors { name: \"tip_z\"",
               "solver { modified_newton: true corotation_node: \"hub\" integrator: ENERGY_DECAYING }\n    sensors { name: \"tip_z\"");
  expectDiagnostic(text, "participants[0].multibody.solver.corotation_node", "corotation_node: \"hub\"",
                   {"integrator ENERGY_DECAYING", "generalized-alpha only"});
}

TEST(MultibodyValidation, CorotatedNodesNeedModifiedNewton) {
  const std::string text =
      replaced(kSmall, "sensors { name: \"tip_z\"", "solver { corotate_nodes: true }\n    sensors { name: \"tip_z\"");
  expectDiagnostic(text, "participants[0].multibody.solver.corotate_nodes", "corotate_nodes: true",
                   {"expected modified_newton: true", "found modified_newton false"});
}

}  // namespace
}  // namespace swashplate::testing
