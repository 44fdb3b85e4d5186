#include "solvers/structure/static_solver.hpp"

#include "solvers/structure/tests/beam_models.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace swashplate::structure {
namespace {

using testing::makeCantilever;

TEST(StructuralModel, PatternEliminatesClampedDofs) {
  auto c = makeCantilever(3, 3, 1.0, diagonalSection(1, 1, 1, 1, 1, 1));
  c.model.finalize();
  EXPECT_EQ(c.model.freeDofCount(), 6 * 6);
  EXPECT_EQ(c.model.dof(0, 0), -1);
  EXPECT_EQ(c.model.dof(1, 0), 0);
  // Three-node elements couple 3 nodes: block-banded pattern.
  EXPECT_EQ(c.model.jacobianPattern().nnz(), 36 * (4 + 9 + 9 - 2));
}

TEST(StaticSolver, LinearProblemConvergesInOneStepFewIterations) {
  // Small tip force, nearly linear: Newton must converge in 2-3 iterations per step.
  auto c = makeCantilever(4, 2, 1.0, diagonalSection(1e4, 1e4, 1e4, 1.0, 1.0, 1.0));
  c.model.addPointLoad({c.tip, Vec3(0.0, 1e-6, 0.0), Vec3::Zero(), false});
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 1;
  StaticSolver solver(c.model, opt);
  const StaticResult r = solver.solve();
  ASSERT_TRUE(r.converged) << r.failure;
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_LE(r.steps[0].iterations, 3);
  EXPECT_EQ(solver.linearSolver().stats().analyses, 1);
}

TEST(StaticSolver, FollowerForceStaysNormalToTheTip) {
  // A follower force of fixed material direction bends the cantilever; at the solution the spatial
  // force is R_tip * F and equilibrium holds with that rotated load (residual ~ 0).
  auto c = makeCantilever(8, 3, 1.0, diagonalSection(1e3, 1e3, 1e3, 1.0, 1.0, 1.0));
  c.model.addPointLoad({c.tip, Vec3(0.0, 3.0, 0.0), Vec3::Zero(), true});
  c.model.finalize();
  StaticSolver solver(c.model);
  const StaticResult r = solver.solve();
  ASSERT_TRUE(r.converged) << r.failure;
  const NodeState& tip = c.model.state()[static_cast<std::size_t>(c.tip)];
  EXPECT_GT(tip.position.y(), 0.3);
  Eigen::VectorXd res;
  c.model.assembleResidual(1.0, res);
  EXPECT_LT(res.lpNorm<Eigen::Infinity>(), 1e-8);
  for (const auto& s : r.steps) EXPECT_LE(s.iterations, 8);
}

TEST(StaticSolver, UnsupportedStructureReportsSingularColumnAndFails) {
  // No clamp at all: six rigid-body modes, the tangent is singular.
  StructuralModel free;
  for (int i = 0; i < 3; ++i) free.addNode(Vec3(0.5 * i, 0.0, 0.0));
  free.addBeam2({0, 1}, diagonalSection(1, 1, 1, 1, 1, 1));
  free.addBeam2({1, 2}, diagonalSection(1, 1, 1, 1, 1, 1));
  free.addPointLoad({2, Vec3(0.0, 1.0, 0.0), Vec3::Zero(), false});
  free.finalize();
  StaticSolverOptions opt;
  opt.maxStepCuts = 2;
  StaticSolver solver(free, opt);
  const StaticResult r = solver.solve();
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.stepCuts, 2);
  EXPECT_EQ(r.loadFactor, 0.0);
  EXPECT_NE(r.failure.find("singular"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("step cuts"), std::string::npos) << r.failure;
}

TEST(StaticSolver, CutsTheLoadStepWhenNewtonFails) {
  // Large dead tip force P L^2 / EI = 10 in one step with a small iteration budget fails; the cut
  // steps must succeed. Elastica reference (Mattiasson): u/L = 0.55500, v/L = 0.81061.
  auto c = makeCantilever(10, 3, 1.0, diagonalSection(1e5, 1e5, 1e5, 1.0, 1.0, 1.0));
  c.model.addPointLoad({c.tip, Vec3(0.0, 10.0, 0.0), Vec3::Zero(), false});
  c.model.finalize();
  StaticSolverOptions opt;
  opt.loadSteps = 1;
  opt.maxIterations = 6;
  StaticSolver solver(c.model, opt);
  const StaticResult r = solver.solve();
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_GT(r.stepCuts, 0);
  EXPECT_FALSE(r.steps.front().converged);
  EXPECT_FALSE(r.steps.front().failure.empty());
  const Vec3 tip = c.model.state()[static_cast<std::size_t>(c.tip)].position;
  EXPECT_NEAR(1.0 - tip.x(), 0.55500, 2e-3);
  EXPECT_NEAR(tip.y(), 0.81061, 2e-3);
}

}  // namespace
}  // namespace swashplate::structure
