// Solver unit tests: lattice geometry, factorization reuse, state round trip, invalid input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "solvers/aero/vlm/tests/test_wings.hpp"
#include "solvers/aero/vlm/uvlm_solver.hpp"

namespace swashplate::vlm {
namespace {

using testing::makeWing;

TEST(Lattice, RingsSitAQuarterPanelBehindThePanelEdges) {
  const auto w = makeWing(4.0, 4, 2, false, [](double) { return 1.0; });
  const Lattice lat = buildLattice(w.surface, w.kinematics);
  ASSERT_EQ(lat.nodes.size(), 15u);
  // Quarter chord at x = 0, leading edge at x = -0.25, panels 0.5 long: ring rows at
  // x = -0.25 + 0.125, +0.375, +0.875 (a quarter panel behind the trailing edge).
  EXPECT_NEAR(lat.node(0, 0).x(), -0.125, 1e-15);
  EXPECT_NEAR(lat.node(1, 0).x(), 0.375, 1e-15);
  EXPECT_NEAR(lat.node(2, 0).x(), 0.875, 1e-15);
  EXPECT_NEAR(lat.node(0, 0).y(), -2.0, 1e-15);
  EXPECT_NEAR(lat.node(0, 4).y(), 2.0, 1e-15);
  EXPECT_NEAR(lat.collocation[0].x(), 0.125, 1e-15);  // 3/4 of the first panel
  EXPECT_NEAR(lat.collocation[0].y(), -1.5, 1e-15);
  EXPECT_NEAR(lat.normal[5].z(), 1.0, 1e-15);
  EXPECT_NEAR(lat.area[0], 0.5, 1e-15);
}

TEST(Lattice, RejectsBadInput) {
  auto w = makeWing(4.0, 4, 2, false, [](double) { return 1.0; });
  auto k = w.kinematics;
  k[2].position.x() = std::nan("");
  EXPECT_THROW(buildLattice(w.surface, k), std::invalid_argument);
  k.pop_back();
  EXPECT_THROW(buildLattice(w.surface, k), std::invalid_argument);
  w.surface.stations[1].chord = 0.0;
  EXPECT_THROW(buildLattice(w.surface, w.kinematics), std::invalid_argument);
}

// A rigid blade spinning about z at constant pitch: the matrix is factored once.
std::vector<StationKinematics> spinningBlade(double psi, double omega) {
  std::vector<StationKinematics> ks;
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Blade frame at psi = 0: e1 = +x (radial), e2 = +y (toward the leading edge for rotation +z).
  for (int j = 0; j < 6; ++j) {
    StationKinematics k;
    const double r = 0.5 + 0.5 * (j + 0.5);
    k.position = rz * Eigen::Vector3d(r, 0.0, 0.0);
    k.orientation = Eigen::Quaterniond(rz * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix());
    k.angular_velocity = Eigen::Vector3d(0.0, 0.0, omega);
    k.velocity = k.angular_velocity.cross(k.position);
    ks.push_back(k);
  }
  return ks;
}

SurfaceDefinition blade() {
  SurfaceDefinition s;
  s.chordwise_panels = 2;
  for (int j = 0; j < 6; ++j) {
    StationGeometry g;
    g.span_start = 0.5 + 0.5 * j;
    g.span_end = g.span_start + 0.5;
    g.span_position = g.span_start + 0.25;
    g.chord = 0.3;
    s.stations.push_back(g);
  }
  return s;
}

TEST(Solver, ReusesTheFactorizationUnderRigidMotion) {
  UvlmSolver solver({blade()}, SolverOptions{});
  const double omega = 5.0, dt = 0.01;
  for (int n = 0; n < 6; ++n) {
    const std::vector<std::vector<StationKinematics>> k{spinningBlade(omega * dt * n, omega)};
    solver.step(k, Eigen::Vector3d(0.0, 0.0, -1.0), dt);
  }
  EXPECT_EQ(solver.factorizations(), 1);
  EXPECT_EQ(solver.wake(0).rows, 6);
  // A pitch change is not rigid: refactor.
  auto k = spinningBlade(omega * dt * 6, omega);
  k[5].orientation = Eigen::Quaterniond(k[5].orientation * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  solver.step(std::vector<std::vector<StationKinematics>>{k}, Eigen::Vector3d(0.0, 0.0, -1.0), dt);
  EXPECT_EQ(solver.factorizations(), 2);
}

TEST(Solver, SaveAndRestoreReproduceTheRun) {
  for (WakeConvection c : {WakeConvection::kAdamsBashforth2, WakeConvection::kRungeKutta2}) {
    SolverOptions opt;
    opt.convection = c;
    opt.max_wake_rows = 5;
    UvlmSolver solver({blade()}, opt);
    const double omega = 5.0, dt = 0.02;
    auto run = [&](int n0, int n1) {
      std::vector<double> fz;
      for (int n = n0; n < n1; ++n) {
        solver.step(std::vector<std::vector<StationKinematics>>{spinningBlade(omega * dt * n, omega)},
                    Eigen::Vector3d(0.0, 0.0, -1.0), dt);
        for (const auto& l : solver.loads(0)) fz.push_back(l.force.z());
      }
      return fz;
    };
    run(0, 8);
    EXPECT_EQ(solver.wake(0).rows, 6);  // truncated at 5 ring rows
    const SolverState saved = solver.saveState();
    const auto a = run(8, 12);
    solver.restoreState(saved);
    const auto b = run(8, 12);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_DOUBLE_EQ(a[i], b[i]);
    SolverState bad = saved;
    bad.wakes[0].gamma.pop_back();
    EXPECT_THROW(solver.restoreState(bad), std::invalid_argument);
  }
}

TEST(Solver, PrescribedWakeMovesAtFreeStreamPlusInflow) {
  SolverOptions opt;
  opt.convection = WakeConvection::kPrescribed;
  opt.prescribed_inflow = Eigen::Vector3d(0.0, 0.0, -0.5);
  auto w = makeWing(6.0, 6, 2, false, [](double) { return 1.0; });
  UvlmSolver solver({w.surface}, opt);
  const std::vector<std::vector<StationKinematics>> k{w.kinematics};
  const Eigen::Vector3d v(10.0, 0.0, 1.0);
  for (int n = 0; n < 3; ++n) solver.step(k, v, 0.1);
  const WakeState& ws = solver.wake(0);
  ASSERT_EQ(ws.rows, 3);
  // Node (2, 0) left the trailing edge two steps ago.
  const Eigen::Vector3d te = solver.lattice(0).node(2, 0);
  EXPECT_NEAR(ws.nodes[3 * 14 + 0], te.x() + 2.0, 1e-12);
  EXPECT_NEAR(ws.nodes[3 * 14 + 2], te.z() + 2 * 0.1 * 0.5, 1e-12);
}

TEST(Solver, SymmetricWingHasNoSideForceOrRoll) {
  auto w = makeWing(6.0, 8, 3, true, [](double) { return 1.0; });
  UvlmSolver solver({w.surface}, SolverOptions{});
  const double a = 0.05;
  solver.solveSteady(std::vector<std::vector<StationKinematics>>{w.kinematics},
                     Eigen::Vector3d(std::cos(a), 0.0, std::sin(a)), 100.0);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  double roll = 0.0;
  for (std::size_t j = 0; j < 8; ++j) {
    f += solver.loads(0)[j].force;
    roll += (w.kinematics[j].position.cross(solver.loads(0)[j].force) + solver.loads(0)[j].moment).x();
  }
  EXPECT_GT(f.z(), 0.0);
  EXPECT_NEAR(f.y(), 0.0, 1e-12 * f.z());
  EXPECT_NEAR(roll, 0.0, 1e-12 * f.z());
  EXPECT_THROW(solver.step(std::vector<std::vector<StationKinematics>>{}, Eigen::Vector3d::UnitX(), 0.1),
               std::invalid_argument);
}

TEST(Solver, ProfileDragActsAlongTheRelativeFlow) {
  auto w = makeWing(6.0, 4, 1, false, [](double) { return 1.0; });
  w.surface.profile_drag = [](double, double) { return 0.01; };
  UvlmSolver solver({w.surface}, SolverOptions{});
  solver.solveSteady(std::vector<std::vector<StationKinematics>>{w.kinematics}, Eigen::Vector3d(20.0, 0.0, 0.0),
                     100.0);
  double fx = 0.0;
  for (const auto& l : solver.loads(0)) fx += l.force.x();
  // No lift at zero incidence: the drag is the profile drag alone, 1/2 rho V^2 S cd.
  EXPECT_NEAR(fx, 0.5 * 1.225 * 400.0 * 6.0 * 0.01, 1e-9);
}

}  // namespace
}  // namespace swashplate::vlm
