// Distributed beam loads (distributed_load.hpp): nodal integration, follower tangent, input checks
// (unit tests), and the validations against closed forms (ValidationDistributedLoad*, registered
// as structure_distributed_* tests labelled `validation`).
#include "solvers/structure/distributed_load.hpp"
#include "solvers/structure/sparse_solver.hpp"
#include "solvers/structure/static_solver.hpp"
#include "solvers/structure/structural_model.hpp"
#include "solvers/structure/tests/beam_models.hpp"
#include "solvers/structure/tests/tangent_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace swashplate::structure {
namespace {

using testing::makeCantilever;

// A random rotation exp(psi), |psi| up to `amplitude`.
Mat3 randomRotation(std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return expMap(amplitude * Vec3(u(rng), u(rng), u(rng)) / std::sqrt(3.0));
}

Vec3 randomVec(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {u(rng), u(rng), u(rng)};
}

// Gauss-Legendre nodes and weights on [-1, 1], 6 points (exact to degree 11): an integration
// independent of the element's own rule.
constexpr std::array<double, 6> kXi = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                       0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
constexpr std::array<double, 6> kW = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                      0.4679139345726910, 0.3607615730481386, 0.1713244923791704};

// Total force and total moment about an arbitrary point of the nodal loads of a dead, linearly
// varying load equal those of the load itself, to round-off, at a strongly deformed state
// (the positions enter the moment: x(s) = sum N_i x_i at the deformed state). Straight reference
// elements (middle node centred) of length L, so ds = (L/2) dxi.
template <int N>
void checkTotals(std::uint32_t seed) {
  std::mt19937 rng(seed);
  const double length = 1.7;
  typename BeamElement<N>::States ref;
  for (int i = 0; i < N; ++i) {
    ref[static_cast<std::size_t>(i)].position = Vec3(length * i / (N - 1), 0.0, 0.0);
  }
  std::array<int, N> nodes{};
  for (int i = 0; i < N; ++i) nodes[static_cast<std::size_t>(i)] = i;
  const BeamElement<N> beam(nodes, diagonalSection(1.0, 1.0, 1.0, 1.0, 1.0, 1.0), ref);
  auto s = ref;
  for (auto& n : s) {
    n.position += 0.4 * randomVec(rng);
    n.rotation = randomRotation(rng, 1.5);
  }
  const DistributedLoad load{N == 3, 0, randomVec(rng), randomVec(rng), randomVec(rng), randomVec(rng), false};
  typename BeamElement<N>::VecE f;
  distributedLoadForces<N>(beam, s, load, 1.3, f, nullptr);
  const Vec3 p = randomVec(rng);
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
  for (int i = 0; i < N; ++i) {
    const Vec3 fi = f.template segment<3>(6 * i);
    force += fi;
    moment += (s[static_cast<std::size_t>(i)].position - p).cross(fi) + f.template segment<3>(6 * i + 3);
  }
  Vec3 force0 = Vec3::Zero();
  Vec3 moment0 = Vec3::Zero();
  for (std::size_t q = 0; q < kXi.size(); ++q) {
    const double xi = kXi[q];
    const double a = 0.5 * (1.0 - xi);
    std::array<double, N> shape{};
    if constexpr (N == 2) {
      shape = {0.5 * (1.0 - xi), 0.5 * (1.0 + xi)};
    } else {
      shape = {0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)};
    }
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < N; ++i) x += shape[static_cast<std::size_t>(i)] * s[static_cast<std::size_t>(i)].position;
    const Vec3 fq = 1.3 * (a * load.forceStart + (1.0 - a) * load.forceEnd);
    const Vec3 mq = 1.3 * (a * load.momentStart + (1.0 - a) * load.momentEnd);
    const double w = kW[q] * 0.5 * length;
    force0 += w * fq;
    moment0 += w * ((x - p).cross(fq) + mq);
  }
  std::printf("  %d nodes: |dF| %.2e of %.3f, |dM| %.2e of %.3f\n", N, (force - force0).norm(), force0.norm(),
              (moment - moment0).norm(), moment0.norm());
  EXPECT_LT((force - force0).norm(), 1e-14 * (1.0 + force0.norm()));
  EXPECT_LT((moment - moment0).norm(), 1e-14 * (1.0 + moment0.norm()));
  // Uniform load on the reference: the familiar consistent loads (2 nodes: qL/2 each; 3 nodes:
  // qL/6, 2qL/3, qL/6).
  const DistributedLoad uniform = DistributedLoad::uniform(N == 3, 0, Vec3(0.0, 1.0, 0.0), Vec3::Zero(), false);
  distributedLoadForces<N>(beam, ref, uniform, 1.0, f, nullptr);
  if constexpr (N == 2) {
    EXPECT_NEAR(f(1), 0.5 * length, 1e-15);
    EXPECT_NEAR(f(7), 0.5 * length, 1e-15);
  } else {
    EXPECT_NEAR(f(1), length / 6.0, 1e-15);
    EXPECT_NEAR(f(7), 2.0 * length / 3.0, 1e-15);
    EXPECT_NEAR(f(13), length / 6.0, 1e-15);
  }
}

TEST(DistributedLoad, DeadLoadPreservesTotalForceAndMoment) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    checkTotals<2>(seed);
    checkTotals<3>(seed);
  }
}

// A curved, pretwisted two-element model (one 2-node, one 3-node beam) at a strongly deformed
// state under follower loads with moments: the assembled Jacobian (beam + load stiffness) equals
// central differences of the residual.
TEST(DistributedLoad, FollowerTangentMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  StructuralModel model;
  for (int i = 0; i < 4; ++i) {
    const double a = 0.3 * i;
    model.addNode(Vec3(std::sin(a), 1.0 - std::cos(a), 0.1 * i), expMap(Vec3(0.1 * i, 0.05, a)));
  }
  const BeamSection section = diagonalSection(50.0, 30.0, 35.0, 2.0, 3.0, 4.0);
  model.addBeam2({0, 1}, section);
  model.addBeam3({1, 2, 3}, section);
  model.clampNode(0);
  const auto big = [&] { return Vec3(20.0 * randomVec(rng)); };
  model.addDistributedLoad({false, 0, big(), big(), big(), big(), true});
  model.addDistributedLoad({true, 0, big(), big(), big(), big(), true});
  model.addDistributedLoad({true, 0, big(), big(), Vec3::Zero(), Vec3::Zero(), false});
  model.finalize();
  auto& st = model.mutableState();
  for (int i = 1; i < 4; ++i) {
    st[static_cast<std::size_t>(i)].position += 0.2 * randomVec(rng);
    st[static_cast<std::size_t>(i)].rotation = randomRotation(rng, 1.2) * st[static_cast<std::size_t>(i)].rotation;
  }
  AssemblyOptions opt;
  opt.loadFactor = 0.8;
  Eigen::VectorXd r;
  CscMatrix k = model.jacobianPattern();
  model.assembleSystem(opt, r, &k);
  const Eigen::MatrixXd analytic = k.toDense();
  const Eigen::MatrixXd fd = testing::finiteDifferenceTangent(model, opt);
  const double err = (analytic - fd).lpNorm<Eigen::Infinity>() / fd.lpNorm<Eigen::Infinity>();
  // A dynamic step maps each node's rotational unknown by T(dU) (AssemblyOptions::rotationMaps):
  // every configuration term's rotational columns, the follower load stiffness's included, are
  // the static ones times that node's T. TOLERANCE 1e-13 relative (round-off of the products).
  std::vector<Mat3> maps;
  for (int i = 0; i < model.nodeCount(); ++i) maps.push_back(tangentOperator(0.4 * randomVec(rng)));
  AssemblyOptions mapped = opt;
  mapped.rotationMaps = &maps;
  CscMatrix km = model.jacobianPattern();
  model.assembleSystem(mapped, r, &km);
  Eigen::MatrixXd expected = analytic;
  for (int i = 0; i < model.nodeCount(); ++i) {
    const int d = model.dof(i, 3);
    if (d >= 0) expected.middleCols<3>(d) = analytic.middleCols<3>(d) * maps[static_cast<std::size_t>(i)];
  }
  const double mapErr = (km.toDense() - expected).lpNorm<Eigen::Infinity>() / expected.lpNorm<Eigen::Infinity>();
  std::printf("  with T(dU) maps: %.2e relative to the mapped static tangent\n", mapErr);
  EXPECT_LT(mapErr, 1e-13);
  // The follower load stiffness alone: the check could not pass without it.
  model.clearDistributedLoads();
  CscMatrix kBeams = model.jacobianPattern();
  model.assembleSystem(opt, r, &kBeams);
  const double loadPart = (analytic - kBeams.toDense()).lpNorm<Eigen::Infinity>() / fd.lpNorm<Eigen::Infinity>();
  std::printf("  follower load stiffness: %.2e of the tangent\n", loadPart);
  EXPECT_GT(loadPart, 1e-3);
  std::printf("  analytic vs central differences: %.2e relative (inf norm)\n", err);
  EXPECT_LT(err, 1e-7);
}

TEST(DistributedLoad, BadInputIsRefusedByName) {
  auto c = makeCantilever(2, 2, 1.0, diagonalSection(1, 1, 1, 1, 1, 1));
  try {
    c.model.addDistributedLoad(DistributedLoad::uniform(true, 0, Vec3::UnitY(), Vec3::Zero(), false));
    ADD_FAILURE() << "a three-node beam that does not exist was accepted";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("three-node beam of the model (0..-1)"), std::string::npos) << e.what();
  }
  try {
    c.model.addDistributedLoad(DistributedLoad::uniform(false, 2, Vec3::UnitY(), Vec3::Zero(), false));
    ADD_FAILURE() << "beam 2 of 2 was accepted";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("beam 2 is not a two-node beam of the model (0..1)"), std::string::npos) << e.what();
  }
  DistributedLoad bad = DistributedLoad::uniform(false, 1, Vec3::UnitY(), Vec3::Zero(), true);
  bad.momentEnd.y() = std::nan("");
  try {
    c.model.addDistributedLoad(bad);
    ADD_FAILURE() << "a NaN moment was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("momentEnd = (0, nan, 0): expected finite"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(c.model.distributedLoads().empty());
}

// Cantilever along x under a large follower transverse load (tip rotation ~1 rad): Newton from
// the equilibrium at 90% of the load. With the consistent tangent (beam + follower load stiffness)
// the increments fall quadratically, |d_k+1| <= C |d_k|^2 (measured C = 0.23, 17.5, 0.21; checked
// C < 30 while |d_k| > 1e-8, above round-off), below 1e-12 within 6 iterations; with the beam tangent alone (the follower load
// stiffness left out) the same iteration is only linear and still above 1e-8 after 6 iterations.
std::vector<double> newtonIncrements(bool loadStiffness) {
  auto c = makeCantilever(10, 3, 1.0, diagonalSection(1e2, 1e2, 1e2, 1.0, 1.0, 1.0));
  for (int e = 0; e < 10; ++e) {
    c.model.addDistributedLoad(DistributedLoad::uniform(true, e, Vec3(0.0, 6.5, 0.0), Vec3::Zero(), true));
  }
  c.model.finalize();
  StaticSolverOptions so;
  so.loadSteps = 8;
  StaticSolver pre(c.model, so);
  EXPECT_TRUE(pre.solve(0.9).converged);
  const auto loads = c.model.distributedLoads();
  SparseLuSolver lu;
  CscMatrix k = c.model.jacobianPattern();
  lu.analyze(k);
  Eigen::VectorXd r;
  Eigen::VectorXd unused;
  std::vector<double> d;
  for (int it = 0; it < 6; ++it) {
    c.model.assemble(1.0, r, k);
    if (!loadStiffness) {
      // The same residual, the matrix of the beams alone.
      c.model.clearDistributedLoads();
      c.model.assemble(1.0, unused, k);
      for (const auto& l : loads) c.model.addDistributedLoad(l);
    }
    lu.factor(k);
    Eigen::VectorXd dx = -r;
    lu.solve(dx);
    c.model.applyIncrement(dx);
    d.push_back(dx.lpNorm<Eigen::Infinity>());
    if (d.back() < 1e-13) break;
  }
  EXPECT_GT(logMap(c.model.state()[static_cast<std::size_t>(c.tip)].rotation).z(), 1.0);  // large rotation
  std::printf("  %s: increments", loadStiffness ? "consistent tangent" : "beam tangent only");
  for (double x : d) std::printf(" %.3e", x);
  std::printf("\n");
  return d;
}

TEST(DistributedLoad, FollowerNewtonConvergesQuadratically) {
  const std::vector<double> d = newtonIncrements(true);
  EXPECT_LT(d.back(), 1e-12);
  for (std::size_t i = 0; i + 1 < d.size() && d[i] > 1e-8; ++i) {
    std::printf("  |d_%zu| / |d_%zu|^2 = %.3f\n", i + 1, i, d[i + 1] / (d[i] * d[i]));
    EXPECT_LT(d[i + 1], 30.0 * d[i] * d[i]) << "iteration " << i;
  }
  const std::vector<double> linear = newtonIncrements(false);
  EXPECT_EQ(linear.size(), 6u);
  EXPECT_GT(linear.back(), 1e-8);
}

// --- validations ---

// The shear-flexible cantilever of the dead-load validations: along x, L = 2, EI = 3,
// GA = 1e3 EI / L^2 (the shear term visible but small), EA = 1e4 EI, `elements` elements, each
// carrying the linear piece of the dead load q(x) along y between its end values (small loads:
// linear response). Returns the tip after one Newton load step.
constexpr double kLength = 2.0;
constexpr double kEi = 3.0;
constexpr double kGa = 1e3 * kEi / (kLength * kLength);

NodeState deadLoadTip(int nodesPerElement, int elements, const std::function<double(double)>& q) {
  auto c = makeCantilever(elements, nodesPerElement, kLength, diagonalSection(1e4 * kEi, kGa, kGa, kEi, kEi, kEi));
  for (int e = 0; e < elements; ++e) {
    const Vec3 f0(0.0, q(kLength * e / elements), 0.0);
    const Vec3 f1(0.0, q(kLength * (e + 1) / elements), 0.0);
    c.model.addDistributedLoad({nodesPerElement == 3, e, f0, f1, Vec3::Zero(), Vec3::Zero(), false});
  }
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 1;
  StaticSolver solver(c.model, opt);
  const StaticResult res = solver.solve();
  EXPECT_TRUE(res.converged) << res.failure;
  return c.model.state()[static_cast<std::size_t>(c.tip)];
}

// Relative errors of the tip deflection (y) and rotation (z) against w and theta, printed.
void expectTip(const NodeState& tip, double w, double theta, double wTolerance, double thetaTolerance,
               const std::string& what) {
  const double ew = std::abs(tip.position.y() - w) / w;
  const double et = std::abs(logMap(tip.rotation).z() - theta) / theta;
  std::printf("  %s: tip deflection %.8e vs %.8e (%.2e), tip rotation %.8e vs %.8e (%.2e)\n", what.c_str(),
              tip.position.y(), w, ew, logMap(tip.rotation).z(), theta, et);
  EXPECT_LT(ew, wTolerance) << what;
  EXPECT_LT(et, thetaTolerance) << what;
}

// Uniform dead load q: tip deflection q L^4/(8 EI) + q L^2/(2 GA) and tip rotation q L^3/(6 EI)
// (shear does not rotate the sections of a statically determinate beam), 0.1% with 10 elements.
// The two-node element (linear, one stiffness point) has exact nodal deflections here but nodal
// rotations in error by O(h^2) (0.5% at 10 elements, 1/(2 n^2)): 10 elements are held to 0.1% in
// deflection and 0.6% in rotation, 30 elements to 0.1% in both.
void uniformCantilever(int nodesPerElement, int elements, double rotationTolerance) {
  const double q = 1e-6;
  const NodeState tip = deadLoadTip(nodesPerElement, elements, [&](double) { return q; });
  expectTip(tip, q * std::pow(kLength, 4) / (8.0 * kEi) + q * kLength * kLength / (2.0 * kGa),
            q * std::pow(kLength, 3) / (6.0 * kEi), 1e-3, rotationTolerance,
            std::to_string(elements) + " x " + std::to_string(nodesPerElement) + "-node");
}

TEST(ValidationDistributedUniform, TwoNode) {
  uniformCantilever(2, 10, 6e-3);
  uniformCantilever(2, 30, 1e-3);
}
TEST(ValidationDistributedUniform, ThreeNode) { uniformCantilever(3, 10, 1e-3); }

// Triangular dead loads (a linear piece per element):
//   q(x) = q0 (1 - x/L), q0 at the root, 0 at the tip: tip deflection q0 L^4/(30 EI) + q0 L^2/(6 GA),
//     tip rotation q0 L^3/(24 EI);
//   q(x) = q0 x/L, 0 at the root, q0 at the tip: 11 q0 L^4/(120 EI) + q0 L^2/(3 GA), q0 L^3/(8 EI)
//     (the two add up to the uniform load's L^4/8 and L^3/6).
// (Issue brief: "11 q0 L^4/(120 EI) for a load rising from 0 at the tip to q0 at the root" has the
// orientation the wrong way round: 11/120 belongs to the load that is largest at the tip.)
// Three-node: 10 elements, 0.1% in deflection and rotation. Two-node: its nodal deflection and
// rotation errors are O(h^2) under a varying load (0.4% and 1% at 10 elements, q0 at the root), so
// 30 elements, 0.1% in deflection and 0.2% in rotation (1/n^2 = 0.11%).
void triangularCantilever(int nodesPerElement, bool rootHeavy) {
  const double q0 = 1e-6;
  const int elements = nodesPerElement == 3 ? 10 : 30;
  const NodeState tip = deadLoadTip(nodesPerElement, elements, [&](double x) {
    return q0 * (rootHeavy ? 1.0 - x / kLength : x / kLength);
  });
  const double l2 = kLength * kLength;
  const double l3 = l2 * kLength;
  const double w = rootHeavy ? q0 * l2 * l2 / (30.0 * kEi) + q0 * l2 / (6.0 * kGa)
                             : 11.0 * q0 * l2 * l2 / (120.0 * kEi) + q0 * l2 / (3.0 * kGa);
  const double theta = rootHeavy ? q0 * l3 / (24.0 * kEi) : q0 * l3 / (8.0 * kEi);
  expectTip(tip, w, theta, 1e-3, nodesPerElement == 3 ? 1e-3 : 2e-3,
            std::to_string(nodesPerElement) + "-node, " + (rootHeavy ? "q0 at the root" : "q0 at the tip"));
}

TEST(ValidationDistributedTriangular, TwoNode) {
  triangularCantilever(2, true);
  triangularCantilever(2, false);
}
TEST(ValidationDistributedTriangular, ThreeNode) {
  triangularCantilever(3, true);
  triangularCantilever(3, false);
}

// Ring under uniform follower (hydrostatic) pressure p per unit reference length, pointing at the
// centre (material axis 2 of the ring's sections). Exact, also nonlinearly: the section rotations
// keep their 2 pi over the same reference length (kappa = kappa_0, no bending, no shear) and the
// hoop force N = EA eps balances p: N / R = -p, so every point moves in by w = p R^2 / EA.
// Quarter ring in the xy plane, R = 1, its ends on prismatic joints to the ground (sliding along
// their radius, rotation locked: the symmetry conditions), 8 three-node elements, p R / EA = 0.05
// (5% contraction). Radii of all nodes within 1e-4 of R - w; Newton in a single load step.
TEST(ValidationDistributedRing, FollowerPressure) {
  const double radius = 1.0;
  const double ea = 1e4;
  const double p = 0.05 * ea / radius;
  const int elements = 8;
  const int nodes = 2 * elements + 1;
  StructuralModel model;
  for (int i = 0; i < nodes; ++i) {
    const double phi = 0.5 * std::numbers::pi * i / (nodes - 1);
    Mat3 frame;
    frame.col(0) = Vec3(-std::sin(phi), std::cos(phi), 0.0);  // tangent
    frame.col(1) = Vec3(-std::cos(phi), -std::sin(phi), 0.0);  // towards the centre
    frame.col(2) = Vec3::UnitZ();
    model.addNode(radius * Vec3(std::cos(phi), std::sin(phi), 0.0), frame);
  }
  const BeamSection section = diagonalSection(ea, ea, ea, 50.0, 50.0, 50.0);
  for (int e = 0; e < elements; ++e) {
    model.addBeam3({2 * e, 2 * e + 1, 2 * e + 2}, section);
    model.addDistributedLoad(DistributedLoad::uniform(true, e, Vec3(0.0, p, 0.0), Vec3::Zero(), true));
  }
  model.addJoint({JointType::Prismatic, -1, 0, Vec3::UnitX(), std::nullopt});
  model.addJoint({JointType::Prismatic, -1, nodes - 1, Vec3::UnitY(), std::nullopt});
  model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 1;
  opt.residualTolerance = 1e-11;
  StaticSolver solver(model, opt);
  const StaticResult res = solver.solve();
  ASSERT_TRUE(res.converged) << res.failure;
  const double exact = radius - p * radius * radius / ea;
  double worst = 0.0;
  double rotation = 0.0;
  for (int i = 0; i < nodes; ++i) {
    const NodeState& s = model.state()[static_cast<std::size_t>(i)];
    worst = std::max(worst, std::abs(s.position.norm() - exact) / (radius - exact));
    rotation = std::max(rotation, logMap(s.rotation * model.referenceState()[static_cast<std::size_t>(i)].rotation.transpose()).norm());
  }
  std::printf("  radius %.10f vs %.10f: worst relative error of w %.2e, largest section rotation %.1e rad, "
              "%d Newton iterations\n",
              model.state()[static_cast<std::size_t>(elements)].position.norm(), exact, worst, rotation,
              res.totalIterations);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(rotation, 1e-9);
  EXPECT_LE(res.totalIterations, 6);
}

// Planar cantilever along x under a uniform follower distributed moment m about material axis 3
// (= z in the plane). With no force anywhere, N = 0 and M3' = -m: M3(s) = m (L - s), so
// theta(s) = m (L s - s^2 / 2) / EI exactly (large rotation; no shear, no stretch), tip rotation
// m L^2 / (2 EI) = 1.2 rad here, tip position (int cos theta, int sin theta) ds by 60-point Gauss
// quadrature. 10 three-node elements: rotation 1e-4 relative, position 1e-4 L.
TEST(ValidationDistributedMoment, FollowerMomentCantilever) {
  const double length = 1.0;
  const double ei = 2.0;
  const double m = 2.4 * ei / (length * length);
  auto c = makeCantilever(10, 3, length, diagonalSection(1e6, 1e6, 1e6, ei, ei, ei));
  for (int e = 0; e < 10; ++e) {
    c.model.addDistributedLoad(DistributedLoad::uniform(true, e, Vec3::Zero(), Vec3(0.0, 0.0, m), true));
  }
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 4;
  StaticSolver solver(c.model, opt);
  const StaticResult res = solver.solve();
  ASSERT_TRUE(res.converged) << res.failure;
  const auto theta = [&](double s) { return m * (length * s - 0.5 * s * s) / ei; };
  Vec3 tip0 = Vec3::Zero();
  for (int piece = 0; piece < 10; ++piece) {
    for (std::size_t q = 0; q < kXi.size(); ++q) {
      const double s = length * (piece + 0.5 * (1.0 + kXi[q])) / 10.0;
      const double w = kW[q] * 0.5 * length / 10.0;
      tip0 += w * Vec3(std::cos(theta(s)), std::sin(theta(s)), 0.0);
    }
  }
  const NodeState& tip = c.model.state()[static_cast<std::size_t>(c.tip)];
  const double rot = logMap(tip.rotation).z();
  const double er = std::abs(rot - theta(length)) / theta(length);
  const double ex = (tip.position - tip0).norm() / length;
  std::printf("  tip rotation %.8f vs %.8f (%.2e); tip (%.8f, %.8f) vs (%.8f, %.8f): %.2e L\n", rot, theta(length), er,
              tip.position.x(), tip.position.y(), tip0.x(), tip0.y(), ex);
  EXPECT_LT(er, 1e-4);
  EXPECT_LT(ex, 1e-4);
}

// Objectivity of follower loads: the cantilever of FollowerNewtonConvergesQuadratically built with
// all its nodes and frames turned by a rotation Q (a 3-D tilt) and the same material-frame follower
// load deflects into Q times the first solution (1e-9 L); with the dead load of the same
// components it does not (the check can fail: differs by > 0.1 L).
TEST(ValidationDistributedFollower, TurnsWithTheBeam) {
  const Mat3 q = expMap(Vec3(0.4, -0.9, 0.7));
  const auto solve = [&](const Mat3& turn, bool follower) {
    StructuralModel model;
    for (int i = 0; i <= 20; ++i) model.addNode(turn * Vec3(i / 20.0, 0.0, 0.0), turn);
    for (int e = 0; e < 10; ++e) model.addBeam3({2 * e, 2 * e + 1, 2 * e + 2}, diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 1.5));
    model.clampNode(0);
    for (int e = 0; e < 10; ++e) {
      model.addDistributedLoad(DistributedLoad::uniform(true, e, Vec3(0.0, 2.0, 1.0), Vec3(0.3, 0.0, 0.0), follower));
    }
    model.finalize();
    StaticSolverOptions opt;
    opt.residualTolerance = 1e-12;
    opt.incrementTolerance = 1e-12;
    StaticSolver solver(model, opt);
    const StaticResult r = solver.solve();
    EXPECT_TRUE(r.converged) << r.failure;
    return model.state();
  };
  const auto base = solve(Mat3::Identity(), true);
  const auto turned = solve(q, true);
  const auto dead = solve(q, false);
  double follower = 0.0;
  double deadGap = 0.0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    follower = std::max(follower, (turned[i].position - q * base[i].position).norm());
    follower = std::max(follower, (turned[i].rotation - q * base[i].rotation).norm());
    deadGap = std::max(deadGap, (dead[i].position - q * base[i].position).norm());
  }
  std::printf("  follower: |x_Q - Q x| <= %.2e; dead load of the same components: %.3f; tip (%.4f, %.4f, %.4f)\n",
              follower, deadGap, base.back().position.x(), base.back().position.y(), base.back().position.z());
  EXPECT_LT(follower, 1e-9);
  EXPECT_GT(deadGap, 0.1);
}

}  // namespace
}  // namespace swashplate::structure
