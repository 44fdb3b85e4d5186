// Dynamics, rigid bodies and joints: unit tests (tangents against finite differences, step-cut
// reporting, clamp by multiplier) and the dynamic validation cases (Validation* suites, registered
// as structure_* ctest tests labelled `validation`).
#include "solvers/structure/dynamic_solver.hpp"
#include "solvers/structure/inertia.hpp"
#include "solvers/structure/modal_analysis.hpp"
#include "solvers/structure/static_solver.hpp"

#include "solvers/structure/tests/beam_models.hpp"
#include "solvers/structure/tests/tangent_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::structure {
namespace {

using testing::makeCantilever;
constexpr double kPi = std::numbers::pi;

Mat3 rotZ(double a) { return expMap(Vec3(0.0, 0.0, a)); }

// ---------------------------------------------------------------- unit tests

TEST(InertiaTangent, MatchesFiniteDifferences) {
  RigidBody body;
  body.mass = 2.5;
  body.offset = Vec3(0.3, -0.2, 0.1);
  body.inertia << 0.7, 0.05, -0.02, 0.05, 0.4, 0.03, -0.02, 0.03, 0.9;
  const Mat6 m0 = body.materialMass();
  const Mat3 r = expMap(Vec3(0.4, -0.7, 1.1));
  Vec6 v;
  v << 0.3, -1.0, 0.5, 1.2, -0.4, 2.0;
  Vec6 a;
  a << -0.6, 0.2, 1.4, 0.3, 0.9, -1.1;
  const Vec3 g(0.0, 0.0, -9.81);
  PointInertia base;
  pointInertia(m0, r, v, a, g, true, base);
  const double h = 1e-6;
  PointInertia p;
  PointInertia m;
  Mat6 fdMass;
  Mat6 fdGyro;
  Mat6 fdStiff = Mat6::Zero();
  for (int k = 0; k < 6; ++k) {
    Vec6 e = Vec6::Zero();
    e(k) = h;
    pointInertia(m0, r, v, a + e, g, false, p);
    pointInertia(m0, r, v, a - e, g, false, m);
    fdMass.col(k) = (p.force - m.force) / (2 * h);
    pointInertia(m0, r, v + e, a, g, false, p);
    pointInertia(m0, r, v - e, a, g, false, m);
    fdGyro.col(k) = (p.force - m.force) / (2 * h);
    if (k >= 3) {
      pointInertia(m0, expMap(e.tail<3>()) * r, v, a, g, false, p);
      pointInertia(m0, expMap(-e.tail<3>()) * r, v, a, g, false, m);
      fdStiff.col(k) = (p.force - m.force) / (2 * h);
    }
  }
  EXPECT_LT((fdMass - base.mass).norm(), 1e-7 * base.mass.norm());
  EXPECT_LT((fdGyro - base.gyroscopic).norm(), 1e-7 * (1.0 + base.gyroscopic.norm()));
  EXPECT_LT((fdStiff - base.stiffness).norm(), 1e-7 * (1.0 + base.stiffness.norm()));
  // Kinetic energy is 1/2 V^T M V with the spatial mass.
  EXPECT_NEAR(base.kineticEnergy, 0.5 * v.dot(base.mass * v), 1e-12);
}

// The beam's inertial iteration matrix: its mass and gyroscopic parts are the exact derivatives of
// the inertial forces with respect to nodal accelerations and velocities.
TEST(BeamInertia, MassAndGyroscopicMatricesMatchFiniteDifferences) {
  BeamSection sec = diagonalSection(1e4, 1e4, 1e4, 10.0, 20.0, 30.0, 2.0, 0.1, 0.3);
  sec.mass(0, 4) = -0.2;  // centre-of-mass offset along local z: m xi_3 = 0.1 (M0 = [m I, -m skew(xi)])
  sec.mass(1, 3) = 0.2;
  sec.mass(4, 0) = 0.2;
  sec.mass(3, 1) = -0.2;
  Beam3::States st;
  for (int i = 0; i < 3; ++i) {
    st[static_cast<std::size_t>(i)].position = Vec3(0.5 * i, 0.05 * i * i, 0.0);
    st[static_cast<std::size_t>(i)].rotation = expMap(Vec3(0.1 * i, 0.0, 0.1 * i));
  }
  const Beam3 beam({0, 1, 2}, sec, st);
  Beam3::NodeVectors vel;
  Beam3::NodeVectors acc;
  for (int i = 0; i < 3; ++i) {
    vel[static_cast<std::size_t>(i)] << 0.1 * i, -0.3, 0.2, 1.0 + i, -0.5, 0.7 * i;
    acc[static_cast<std::size_t>(i)] << 0.4, 0.1 * i, -0.2, 0.3, 0.8 * i, -0.6;
  }
  Beam3::VecE f;
  Beam3::MatE mass;
  Beam3::MatE gyro;
  Beam3::MatE none;
  beam.inertialForces(st, vel, acc, Vec3::Zero(), 1.0, 0.0, f, &mass);
  beam.inertialForces(st, vel, acc, Vec3::Zero(), 0.0, 1.0, f, &gyro);
  beam.inertialForces(st, vel, acc, Vec3::Zero(), 0.0, 0.0, f, &none);
  mass -= none;
  gyro -= none;
  const double h = 1e-6;
  Beam3::VecE fp;
  Beam3::VecE fm;
  for (int c = 0; c < 18; ++c) {
    auto ap = acc;
    auto am = acc;
    ap[static_cast<std::size_t>(c / 6)](c % 6) += h;
    am[static_cast<std::size_t>(c / 6)](c % 6) -= h;
    beam.inertialForces(st, vel, ap, Vec3::Zero(), 0.0, 0.0, fp, nullptr);
    beam.inertialForces(st, vel, am, Vec3::Zero(), 0.0, 0.0, fm, nullptr);
    EXPECT_LT(((fp - fm) / (2 * h) - mass.col(c)).norm(), 1e-7 * mass.norm()) << "column " << c;
    auto vp = vel;
    auto vm = vel;
    vp[static_cast<std::size_t>(c / 6)](c % 6) += h;
    vm[static_cast<std::size_t>(c / 6)](c % 6) -= h;
    beam.inertialForces(st, vp, acc, Vec3::Zero(), 0.0, 0.0, fp, nullptr);
    beam.inertialForces(st, vm, acc, Vec3::Zero(), 0.0, 0.0, fm, nullptr);
    EXPECT_LT(((fp - fm) / (2 * h) - gyro.col(c)).norm(), 1e-7 * (1.0 + gyro.norm())) << "column " << c;
  }
  EXPECT_GT(mass.norm(), 0.1);
}

// Every joint type, away from the constraint manifold and with non-zero multipliers: the assembled
// Jacobian equals the central difference of the residual along the multiplicative update.
TEST(JointTangent, MatchesFiniteDifferences) {
  StructuralModel model;
  const int n0 = model.addNode(Vec3(0.0, 0.0, 0.0));
  const int n1 = model.addNode(Vec3(1.0, 0.2, 0.0), rotZ(0.3));
  const int n2 = model.addNode(Vec3(1.5, 0.2, 0.4), expMap(Vec3(0.1, 0.2, 0.3)));
  const int n3 = model.addNode(Vec3(2.0, -0.3, 0.1));
  model.addJoint({JointType::Revolute, -1, n0, Vec3(0.0, 0.0, 1.0), TimeFunction::constantRate(0.1, 2.0)});
  model.addJoint({JointType::Revolute, n0, n1, Vec3(0.0, 1.0, 0.0), std::nullopt});
  model.addJoint({JointType::Spherical, n1, n2, Vec3::UnitZ(), std::nullopt});
  model.addJoint({JointType::Clamp, n2, n3, Vec3::UnitZ(), std::nullopt});
  model.finalize();
  model.setTime(0.3);
  auto& st = model.mutableState();
  for (int n = 0; n < 4; ++n) {
    st[static_cast<std::size_t>(n)].position += Vec3(0.01 * n, -0.02, 0.015 * n);
    st[static_cast<std::size_t>(n)].rotation = expMap(Vec3(0.02 * n, 0.05, -0.03)) * st[static_cast<std::size_t>(n)].rotation;
  }
  for (int k = 0; k < model.multiplierCount(); ++k) model.multipliers()(k) = 0.3 + 0.1 * k;
  model.setConstraintScale(2.0);
  Eigen::VectorXd r0;
  CscMatrix jac = model.jacobianPattern();
  AssemblyOptions opt;
  model.assembleSystem(opt, r0, &jac);
  const Eigen::MatrixXd k = jac.toDense();
  const Eigen::MatrixXd fd = testing::finiteDifferenceTangent(model, opt);
  Eigen::Index row = 0;
  Eigen::Index col = 0;
  const double err = (fd - k).cwiseAbs().maxCoeff(&row, &col);
  EXPECT_LT(err, 1e-6) << "max error " << err << " at (" << row << ", " << col << "): fd " << fd(row, col)
                       << " vs " << k(row, col);
}

// A clamp written as six multipliers gives the same static deflection as the eliminated clamp.
TEST(JointClamp, MultiplierClampMatchesEliminatedClamp) {
  const BeamSection sec = diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 1.0);
  auto a = makeCantilever(4, 2, 1.0, sec);
  a.model.addPointLoad({a.tip, Vec3(0.0, 0.3, 0.5), Vec3(0.1, 0.0, 0.0), false});
  a.model.finalize();
  ASSERT_TRUE(StaticSolver(a.model).solve().converged);
  StructuralModel b;
  for (int i = 0; i < 5; ++i) b.addNode(Vec3(0.25 * i, 0.0, 0.0));
  for (int e = 0; e < 4; ++e) b.addBeam2({e, e + 1}, sec);
  b.addJoint({JointType::Clamp, -1, 0, Vec3::UnitZ(), std::nullopt});
  b.addPointLoad({4, Vec3(0.0, 0.3, 0.5), Vec3(0.1, 0.0, 0.0), false});
  b.finalize();
  const StaticResult rb = StaticSolver(b).solve();
  ASSERT_TRUE(rb.converged) << rb.failure;
  EXPECT_LT((a.model.state()[4].position - b.state()[4].position).norm(), 1e-8);
  EXPECT_LT(b.constraintViolation(), 1e-12);
  // The multipliers are the support reactions: they balance the applied force.
  EXPECT_NEAR(-b.constraintScale() * b.multipliers()(2), -0.5, 1e-8);
}

TEST(DynamicSolver, ReportsFailureAfterStepCuts) {
  auto c = makeCantilever(4, 2, 1.0, diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 1.0, 1.0, 1e-3, 1e-3));
  c.model.finalize();
  c.model.velocities()[static_cast<std::size_t>(c.tip)] << 0.0, 0.0, 5.0, 0.0, 0.0, 0.0;
  DynamicSolverOptions opt;
  opt.timeStep = 0.05;
  opt.maxIterations = 1;
  opt.maxStepCuts = 2;
  opt.residualTolerance = 1e-14;
  DynamicSolver solver(c.model, opt);
  const DynamicStepReport rep = solver.step();
  EXPECT_FALSE(rep.converged);
  EXPECT_NE(rep.failure.find("abandoned after 2 step cuts"), std::string::npos) << rep.failure;
  EXPECT_NE(rep.failure.find("no convergence"), std::string::npos) << rep.failure;
  EXPECT_DOUBLE_EQ(solver.time(), 0.0);  // state restored to the last converged step
}

// Full Newton with the analytic beam tangent follows the same iterates as with the finite-difference
// one (the matrices differ by ~1e-10 relative): same iteration counts, same states to 1e-9, on a
// large-amplitude whirl of a cantilever of both element types.
TEST(DynamicSolver, AnalyticAndFiniteDifferenceTangentsGiveTheSameIterates) {
  for (const int npe : {2, 3}) {
    std::vector<NodeState> end[2];
    long iterations[2] = {0, 0};
    for (const bool fd : {false, true}) {
      auto c = makeCantilever(4, npe, 1.0, diagonalSection(1e3, 1e3, 1e3, 1.0, 1.0, 2.0, 1.0, 1e-2, 1e-2));
      c.model.finalize();
      c.model.velocities()[static_cast<std::size_t>(c.tip)] << 0.0, 3.0, 5.0, 2.0, 0.0, 0.0;
      DynamicSolverOptions opt;
      opt.timeStep = 0.01;
      opt.residualTolerance = 1e-10;
      opt.incrementTolerance = 1e-10;
      opt.finiteDifferenceBeamTangent = fd;
      DynamicSolver solver(c.model, opt);
      for (int s = 0; s < 50; ++s) ASSERT_TRUE(solver.step().converged) << "step " << s;
      end[fd ? 1 : 0] = c.model.state();
      iterations[fd ? 1 : 0] = solver.stats().iterations;
    }
    EXPECT_EQ(iterations[0], iterations[1]) << npe << "-node";
    double moved = 0.0;
    for (std::size_t i = 0; i < end[0].size(); ++i) {
      EXPECT_LT((end[0][i].position - end[1][i].position).norm(), 1e-9) << npe << "-node, node " << i;
      EXPECT_LT((end[0][i].rotation - end[1][i].rotation).norm(), 1e-9) << npe << "-node, node " << i;
      moved = std::max(moved, (end[0][i].rotation - Mat3::Identity()).norm());
    }
    EXPECT_GT(moved, 0.1);  // the motion is large: the geometric terms matter
    std::printf("  %d-node: %ld Newton iterations over 50 steps with either tangent, largest rotation change %.2f\n",
                npe, iterations[0], moved);
  }
}

// Modified Newton with the reused matrix turned with a spinning root (corotationNode) lands on the
// full-Newton motion, also when Newton starts from the extrapolated co-rotated predictor
// (DynamicPredictor::Extrapolated), which must need fewer iterations; an unknown node is refused
// by name.
TEST(DynamicSolver, CorotatedModifiedNewtonMatchesFullNewton) {
  const double omega = 20.0;
  // Variants: full Newton, modified, modified co-rotated with the root, the same with the
  // extrapolated predictor, and the kept matrix co-rotated node by node (corotateNodes).
  Vec3 tips[5];
  long matrices[5] = {0, 0, 0, 0, 0};
  long iterations[5] = {0, 0, 0, 0, 0};
  double flap = 0.0;
  for (int variant = 0; variant < 5; ++variant) {
    auto c = makeCantilever(6, 2, 1.0, diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 3.0, 1.0, 1e-2, 1e-2));
    c.model.prescribeNodeRotation(0, Vec3::UnitZ(), TimeFunction::constantRate(0.0, omega));
    c.model.finalize();
    const Vec3 w(0.0, 0.0, omega);
    for (int i = 0; i < c.model.nodeCount(); ++i) {
      const Vec3 x = c.model.state()[static_cast<std::size_t>(i)].position;
      c.model.velocities()[static_cast<std::size_t>(i)] << w.cross(x) + Vec3(0.0, 0.0, 0.5 * x.x()), w;
    }
    DynamicSolverOptions opt;
    opt.timeStep = 2e-3;
    opt.residualTolerance = 1e-9;
    opt.incrementTolerance = 1e-9;
    opt.modifiedNewton = variant > 0;
    opt.corotationNode = variant >= 2 ? 0 : -1;
    if (variant >= 3) opt.predictor = DynamicPredictor::Extrapolated;
    opt.corotateNodes = variant == 4;
    DynamicSolver solver(c.model, opt);
    for (int s = 0; s < 300; ++s) {
      ASSERT_TRUE(solver.step().converged) << "variant " << variant << " step " << s;
      flap = std::max(flap, std::abs(c.model.state()[static_cast<std::size_t>(c.tip)].position.z()));
    }
    const NodeState& root = c.model.state().front();
    tips[variant] = root.rotation.transpose() * c.model.state()[static_cast<std::size_t>(c.tip)].position;
    matrices[variant] = solver.stats().jacobianEvaluations;
    iterations[variant] = solver.stats().iterations;
  }
  std::printf("  matrices over 300 steps: full %ld, modified %ld, modified co-rotated %ld, extrapolated %ld, "
              "node-co-rotated %ld; iterations %ld, %ld, %ld, %ld, %ld; largest tip flap %.4f\n",
              matrices[0], matrices[1], matrices[2], matrices[3], matrices[4], iterations[0], iterations[1],
              iterations[2], iterations[3], iterations[4], flap);
  EXPECT_GT(flap, 1e-2);  // the blade does flap
  EXPECT_LT((tips[1] - tips[0]).norm(), 1e-7);
  EXPECT_LT((tips[2] - tips[0]).norm(), 1e-7);
  EXPECT_LT((tips[3] - tips[0]).norm(), 1e-7);
  EXPECT_LT((tips[4] - tips[0]).norm(), 1e-7);
  EXPECT_LT(iterations[3], iterations[2]);
  EXPECT_LT(iterations[4], iterations[3]);  // 1262 against 1465 when written
  EXPECT_LE(matrices[4], matrices[3]);

  auto c = makeCantilever(2, 2, 1.0, diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 1.0, 1.0, 1e-2, 1e-2));
  c.model.finalize();
  DynamicSolverOptions opt;
  opt.corotationNode = 3;
  try {
    DynamicSolver solver(c.model, opt);
    ADD_FAILURE() << "corotationNode 3 of a 3-node model accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("corotationNode 3 is not a node"), std::string::npos) << e.what();
  }
  opt.corotationNode = -1;
  opt.corotateNodes = true;
  opt.scheme = DynamicScheme::EnergyPreserving;
  try {
    DynamicSolver solver(c.model, opt);
    ADD_FAILURE() << "corotateNodes accepted with an energy scheme";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("corotateNodes is for the generalized-alpha"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- validation

BeamSection vibrationSection() { return diagonalSection(1e6, 1e6, 1e6, 1.0, 1.0, 4.0, 1.0, 1e-6, 1e-6); }

// Index of the lowest mode whose translation is dominantly along z.
int firstFlapMode(const StructuralModel& model, const ModalResult& modal) {
  for (int k = 0; k < modal.frequencies.size(); ++k) {
    double z = 0.0;
    double all = 0.0;
    for (int n = 0; n < model.nodeCount(); ++n) {
      const int d = model.dof(n, 0);
      if (d < 0) continue;
      const Vec3 t = modal.modes.col(k).segment<3>(d);
      z += t.z() * t.z();
      all += t.squaredNorm();
    }
    if (all > 0.0 && z > 0.9 * all) return k;
  }
  return -1;
}

// Times where a sampled signal crosses zero (linear interpolation), t = 0 excluded.
std::vector<double> zeroCrossings(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> out;
  for (std::size_t i = 1; i < y.size(); ++i) {
    if (y[i - 1] != 0.0 && (y[i - 1] < 0.0) != (y[i] < 0.0)) {
      out.push_back(t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]));
    }
  }
  return out;
}

struct VibrationRun {
  std::vector<double> time;
  std::vector<double> tipZ;
  std::vector<double> energy;
  double omega1 = 0.0;
  DynamicStats stats;
};

// Cantilever released from the reference with the first flap mode as velocity field (tip velocity
// amplitude * omega_1), plus an optional share of the second flap mode. Full or modified Newton:
// the tests use both so both stay validated.
VibrationRun freeVibration(int elements, int nodesPerElement, double rho, double amplitude,
                           double secondModeShare, int stepsPerPeriod, double periods, bool modifiedNewton,
                           DynamicScheme scheme = DynamicScheme::GeneralizedAlpha) {
  auto c = makeCantilever(elements, nodesPerElement, 1.0, vibrationSection());
  c.model.finalize();
  const ModalResult modal = modalAnalysis(c.model);
  const int k1 = firstFlapMode(c.model, modal);
  EXPECT_GE(k1, 0);
  VibrationRun run;
  run.omega1 = modal.frequencies(k1);
  const int tipDof = c.model.dof(c.tip, 2);
  Eigen::VectorXd velocity = modal.modes.col(k1) * (amplitude * run.omega1 / modal.modes(tipDof, k1));
  if (secondModeShare > 0.0) {
    int k2 = -1;
    for (int k = k1 + 1; k < modal.frequencies.size() && k2 < 0; ++k) {
      double z = 0.0;
      double all = 0.0;
      for (int n = 1; n < c.model.nodeCount(); ++n) {
        const Vec3 t = modal.modes.col(k).segment<3>(c.model.dof(n, 0));
        z += t.z() * t.z();
        all += t.squaredNorm();
      }
      if (z > 0.9 * all) k2 = k;
    }
    velocity += modal.modes.col(k2) * (secondModeShare * amplitude * run.omega1 / modal.modes(tipDof, k2));
  }
  for (int n = 0; n < c.model.nodeCount(); ++n) {
    const int d = c.model.dof(n, 0);
    if (d >= 0) c.model.velocities()[static_cast<std::size_t>(n)] = velocity.segment<6>(d);
  }
  DynamicSolverOptions opt;
  opt.rhoInf = rho;
  opt.timeStep = 2.0 * kPi / run.omega1 / stepsPerPeriod;
  opt.residualTolerance = 1e-8;
  opt.incrementTolerance = 1e-8;
  opt.modifiedNewton = modifiedNewton;
  opt.scheme = scheme;
  DynamicSolver solver(c.model, opt);
  const int steps = static_cast<int>(std::lround(periods * stepsPerPeriod));
  auto sample = [&] {
    run.time.push_back(solver.time());
    run.tipZ.push_back(c.model.state()[static_cast<std::size_t>(c.tip)].position.z());
    run.energy.push_back(c.model.kineticEnergy() + c.model.strainEnergy());
  };
  sample();
  for (int s = 0; s < steps; ++s) {
    const DynamicStepReport rep = solver.step();
    EXPECT_TRUE(rep.converged) << rep.failure;
    if (!rep.converged) break;
    sample();
  }
  run.stats = solver.stats();
  return run;
}

TEST(ValidationDynamicPeriod, CantileverFreeVibrationPeriod) {
  const VibrationRun run = freeVibration(10, 3, 1.0, 1e-4, 0.0, 100, 3.2, true);
  const auto zc = zeroCrossings(run.time, run.tipZ);
  ASSERT_GE(zc.size(), 5u);
  const double period = 2.0 * (zc.back() - zc.front()) / static_cast<double>(zc.size() - 1);
  const double betaL = 1.8751040687;
  const double reference = 2.0 * kPi / (betaL * betaL);  // EI = m = L = 1
  const double rel = std::abs(period - reference) / reference;
  std::printf("  period from %zu zero crossings: %.6f s, (beta L)^2 reference %.6f s, rel. error %.2e "
              "(modal FE %.6f s); %ld steps, %ld Newton iterations, %ld matrix evaluations\n",
              zc.size(), period, reference, rel, 2.0 * kPi / run.omega1, run.stats.steps,
              run.stats.iterations, run.stats.jacobianEvaluations);
  EXPECT_LT(rel, 5e-3);
}

TEST(ValidationDynamicEnergy, UndampedConservesDampedDecays) {
  // Moderately large motion (tip amplitude 0.1 L, two modes): geometric nonlinearity is active.
  // (At 0.25 L the undamped scheme goes unstable: energy leaks into the unresolved axial modes, EA/EI = 1e6.)
  const VibrationRun undamped = freeVibration(8, 2, 1.0, 0.1, 0.3, 60, 4.0, false);
  const double e0 = undamped.energy.front();
  double worst = 0.0;
  for (const double e : undamped.energy) worst = std::max(worst, std::abs(e - e0) / e0);
  std::printf("  rho_inf = 1: max |E - E0|/E0 = %.3e over %zu steps (%ld iterations)\n", worst,
              undamped.energy.size() - 1, undamped.stats.iterations);
  EXPECT_LT(worst, 0.02);

  const VibrationRun damped = freeVibration(8, 2, 0.6, 0.1, 0.3, 60, 4.0, true);
  // Generalized-alpha dissipates the physical energy T + V on average but not monotonically step
  // by step (its energy-like invariant is a modified norm), so the check is against the initial
  // energy and period by period; the step-to-step fluctuation is printed.
  const double d0 = damped.energy.front();
  double peak = 0.0;
  double worstRise = 0.0;
  for (std::size_t i = 1; i < damped.energy.size(); ++i) {
    peak = std::max(peak, damped.energy[i] / d0 - 1.0);
    worstRise = std::max(worstRise, (damped.energy[i] - damped.energy[i - 1]) / d0);
  }
  std::vector<double> perPeriod;
  for (std::size_t i = 0; i + 60 <= damped.energy.size(); i += 60) {
    double mean = 0.0;
    for (std::size_t k = i; k < i + 60; ++k) mean += damped.energy[k] / 60.0;
    perPeriod.push_back(mean);
  }
  std::printf("  rho_inf = 0.6: E_end/E0 = %.4f, max (E_n/E0 - 1) = %.2e, largest step-to-step rise %.2e E0, "
              "period means:",
              damped.energy.back() / d0, peak, worstRise);
  for (const double m : perPeriod) std::printf(" %.5f", m / d0);
  std::printf("\n");
  EXPECT_LT(peak, 1e-9);
  for (std::size_t k = 1; k < perPeriod.size(); ++k) EXPECT_LT(perPeriod[k], perPeriod[k - 1]);
}

// The case the comment above calls unstable for rho_inf = 1 (tip amplitude 0.25 L, EA/EI = 1e6):
// the energy-preserving scheme keeps T + V, so nothing can grow.
TEST(EnergyScheme, CantileverAtLargeAmplitudeStaysBounded) {
  const VibrationRun run = freeVibration(8, 2, 1.0, 0.25, 0.3, 60, 4.0, false, DynamicScheme::EnergyPreserving);
  const double e0 = run.energy.front();
  double worst = 0.0;
  for (const double e : run.energy) worst = std::max(worst, std::abs(e - e0) / e0);
  std::printf("  energy preserving, tip 0.25 L: max |E - E0|/E0 = %.2e over %zu steps (%ld iterations)\n", worst,
              run.energy.size() - 1, run.stats.iterations);
  EXPECT_EQ(run.energy.size(), 241u);
  EXPECT_LT(worst, 1e-6);
}

TEST(ValidationJointDrift, SphericalPendulum) {
  StructuralModel model;
  testing::makeSphericalPendulum(model);  // swinging down while turning about z
  DynamicSolverOptions opt;
  opt.rhoInf = 0.9;
  opt.timeStep = 0.005;
  DynamicSolver solver(model, opt);
  const double e0 = model.kineticEnergy() + model.rigidBodyPotentialEnergy();
  double drift = 0.0;
  double eMax = e0;
  for (int s = 0; s < 2000; ++s) {
    const DynamicStepReport rep = solver.step();
    ASSERT_TRUE(rep.converged) << rep.failure;
    drift = std::max(drift, model.constraintViolation());
    eMax = std::max(eMax, model.kineticEnergy() + model.rigidBodyPotentialEnergy());
  }
  std::printf("  spherical pendulum, 10 s: max constraint violation %.2e m, max energy rise %.2e J, "
              "%ld Newton iterations / %ld steps\n",
              drift, eMax - e0, solver.stats().iterations, solver.stats().steps);
  EXPECT_LT(drift, 1e-10);
}

// Hub driven at Omega by a revolute joint to the ground (the relative rotation prescribed by a time
// function), three rigid uniform blades on flap hinges at offset e R. Blade 0 gets a flap rate.
struct HingedRotor {
  StructuralModel model;
  std::vector<int> blades;
  std::vector<int> hinges;
};

void buildHingedRotor(HingedRotor& r, double omega, double e) {
  const double radius = 1.0;
  const double lb = (1.0 - e) * radius;
  const double mb = 1.0;
  StructuralModel& model = r.model;
  const int hub = model.addNode(Vec3::Zero());
  RigidBody hubBody;
  hubBody.node = hub;
  hubBody.mass = 10.0;
  hubBody.inertia = Vec3(1.0, 1.0, 2.0).asDiagonal();
  model.addRigidBody(hubBody);
  model.addJoint({JointType::Revolute, -1, hub, Vec3::UnitZ(), TimeFunction::constantRate(0.0, omega)});
  for (int k = 0; k < 3; ++k) {
    const double az = 2.0 * kPi * k / 3.0;
    const int b = model.addNode(rotZ(az) * Vec3(e * radius, 0.0, 0.0), rotZ(az));
    RigidBody body;
    body.node = b;
    body.mass = mb;
    body.offset = Vec3(0.5 * lb, 0.0, 0.0);
    body.inertia = Vec3(0.0, mb * lb * lb / 12.0, mb * lb * lb / 12.0).asDiagonal();
    model.addRigidBody(body);
    // Flap hinge axis: the blade's chordwise axis, written in the hub frame.
    r.hinges.push_back(model.addJoint({JointType::Revolute, hub, b, rotZ(az) * Vec3::UnitY(), std::nullopt}));
    r.blades.push_back(b);
  }
  model.finalize();
  const Vec3 w(0.0, 0.0, omega);
  const double flapRate = 0.05 * omega;
  model.velocities()[static_cast<std::size_t>(hub)] << Vec3::Zero(), w;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(r.blades[static_cast<std::size_t>(k)]);
    const Vec3 x = model.state()[i].position;
    const Vec3 axis = model.state()[i].rotation * Vec3::UnitY();
    const double rate = k == 0 ? flapRate : 0.0;
    model.velocities()[i] << w.cross(x), w + rate * axis;
    model.accelerations()[i] << w.cross(w.cross(x)), rate * w.cross(axis);
  }
}

// Node-by-node co-rotation with joints: on the hinged rotor, modified Newton with corotateNodes
// follows full Newton's flap to the tolerances and keeps the constraints. The joints' position
// multipliers (inertial components) turn with their node B: with them left unturned the kept
// matrix went stale (over 3 revolutions: full Newton 864 iterations; node by node 4604 iterations
// and 93 matrices unturned, 1896 and 1 turned). Iteration counts are deterministic, so the test
// bounds them: fewer than 2.5 times full Newton's with at most a few matrices.
// Variant 2 adds the extrapolated predictor in the frame of the hub, which here is a FREE node on
// the driven shaft joint: its frame at t_n+1 is its own prediction (the blades' accelerations turn
// with it); with the frame taken at t_n, as before session 6, the predictor gained nothing on the
// shipped BO105 (3.14 against 3.13 iterations a step; with the frame predicted 2.30) and 2.5% here.
TEST(DynamicSolver, NodeCorotationWithJointsMatchesFullNewton) {
  const double omega = 2.0 * kPi;
  std::vector<double> flap[3];
  long iterations[3] = {0, 0, 0};
  long matrices[3] = {0, 0, 0};
  double drift = 0.0;
  for (int variant = 0; variant < 3; ++variant) {
    HingedRotor r;
    buildHingedRotor(r, omega, 0.1);
    DynamicSolverOptions opt;
    opt.rhoInf = 0.9;
    opt.timeStep = 1.0 / 144.0;
    opt.residualTolerance = 1e-10;
    opt.incrementTolerance = 1e-10;
    opt.modifiedNewton = variant >= 1;
    opt.corotateNodes = variant >= 1;
    if (variant == 2) {
      opt.predictor = DynamicPredictor::Extrapolated;
      opt.corotationNode = 0;  // the hub (free, on the driven shaft joint)
    }
    DynamicSolver solver(r.model, opt);
    for (int s = 0; s < 3 * 144; ++s) {
      const DynamicStepReport rep = solver.step();
      ASSERT_TRUE(rep.converged) << "variant " << variant << ": " << rep.failure;
      flap[variant].push_back(r.model.jointAngle(r.hinges[0]));
      if (variant >= 1) drift = std::max(drift, r.model.constraintViolation());
    }
    iterations[variant] = solver.stats().iterations;
    matrices[variant] = solver.stats().jacobianEvaluations;
  }
  double worst = 0.0;
  double worstExtrapolated = 0.0;
  double amplitude = 0.0;
  for (std::size_t i = 0; i < flap[0].size(); ++i) {
    worst = std::max(worst, std::abs(flap[1][i] - flap[0][i]));
    worstExtrapolated = std::max(worstExtrapolated, std::abs(flap[2][i] - flap[0][i]));
    amplitude = std::max(amplitude, std::abs(flap[0][i]));
  }
  std::printf("  hinged rotor, 3 revolutions: flap amplitude %.4f rad, node-co-rotated vs full Newton %.2e rad "
              "(extrapolated in the hub's frame %.2e); iterations %ld / %ld / %ld, matrices %ld / %ld / %ld; "
              "constraint violation %.2e\n",
              amplitude, worst, worstExtrapolated, iterations[0], iterations[1], iterations[2], matrices[0],
              matrices[1], matrices[2], drift);
  EXPECT_GT(amplitude, 1e-3);  // the blade does flap
  EXPECT_LT(worst, 1e-8);
  EXPECT_LT(worstExtrapolated, 1e-8);
  EXPECT_LT(drift, 1e-10);
  EXPECT_LT(iterations[1], 5 * iterations[0] / 2) << "the kept matrix goes stale with the joints";
  EXPECT_LE(matrices[1], 5);
  EXPECT_LE(matrices[2], 5);
  // 1559 against 1896; with the hub's frame taken at t_n, 1850 (deterministic counts).
  EXPECT_LT(10 * iterations[2], 9 * iterations[1]) << "the extrapolated predictor must turn with the free hub";
}

// Flap of a uniform rigid blade: nu^2 = 1 + 3 e / (2 (1 - e)) per rev^2.
TEST(ValidationFlapHinge, SpinningHubDriftAndFlapFrequency) {
  const double omega = 2.0 * kPi;  // 1 rev/s
  const double e = 0.1;
  HingedRotor r;
  buildHingedRotor(r, omega, e);
  StructuralModel& model = r.model;
  const std::vector<int>& hinges = r.hinges;
  DynamicSolverOptions opt;
  // rho_inf = 1 is not used: on the index-3 constrained equations the undamped scheme lets the
  // hinge flap grow after a few revolutions (seen here); slight damping of the highest modes
  // suppresses it, as Arnold & Bruls recommend.
  opt.rhoInf = 0.9;
  opt.timeStep = 1.0 / 144.0;  // 2.5 degrees of azimuth
  DynamicSolver solver(model, opt);
  std::vector<double> t{0.0};
  std::vector<double> beta{0.0};
  double drift = 0.0;
  const int revolutions = 100;
  for (int s = 0; s < 144 * revolutions; ++s) {
    const DynamicStepReport rep = solver.step();
    ASSERT_TRUE(rep.converged) << rep.failure;
    drift = std::max(drift, model.constraintViolation());
    t.push_back(solver.time());
    beta.push_back(model.jointAngle(hinges[0]));
  }
  const auto zc = zeroCrossings(t, beta);
  ASSERT_GE(zc.size(), 10u);
  const double period = 2.0 * (zc.back() - zc.front()) / static_cast<double>(zc.size() - 1);
  const double nu = 2.0 * kPi / period / omega;
  const double nu2Ref = 1.0 + 3.0 * e / (2.0 * (1.0 - e));
  const double rel = std::abs(nu * nu - nu2Ref) / nu2Ref;
  std::printf("  %d revolutions: max constraint violation %.2e; flap nu^2 = %.5f /rev^2 vs %.5f "
              "(rel. error %.2e); hub angle %.4f rad vs %.4f; %ld iterations / %ld steps\n",
              revolutions, drift, nu * nu, nu2Ref, rel, model.jointAngle(0), omega * solver.time(),
              solver.stats().iterations, solver.stats().steps);
  EXPECT_LT(drift, 1e-10);
  EXPECT_LT(rel, 5e-3);
  EXPECT_NEAR(model.jointAngle(0), omega * solver.time(), 1e-9);
}

}  // namespace
}  // namespace swashplate::structure
