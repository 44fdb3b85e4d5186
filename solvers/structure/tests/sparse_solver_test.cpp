#include "solvers/structure/sparse_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

namespace swashplate::structure {
namespace {

// Tridiagonal n x n with duplicates (entries added twice) to exercise the slot merge.
struct Tridiagonal {
  CscMatrix a;
  std::vector<int> slots;
  std::vector<int> diag;
  explicit Tridiagonal(int n) {
    SparsePatternBuilder b(n);
    for (int i = 0; i < n; ++i) {
      diag.push_back(b.add(i, i));
      b.add(i, i);
      if (i > 0) b.add(i, i - 1);
      if (i + 1 < n) b.add(i, i + 1);
    }
    a = b.finalize(slots);
  }
  void fill(double d) {
    a.setZero();
    const int n = a.n;
    int id = 0;
    for (int i = 0; i < n; ++i) {
      a.values[static_cast<std::size_t>(slots[static_cast<std::size_t>(id++)])] += 0.5 * d;
      a.values[static_cast<std::size_t>(slots[static_cast<std::size_t>(id++)])] += 0.5 * d;
      if (i > 0) a.values[static_cast<std::size_t>(slots[static_cast<std::size_t>(id++)])] += -1.0;
      if (i + 1 < n) a.values[static_cast<std::size_t>(slots[static_cast<std::size_t>(id++)])] += -1.3;
    }
  }
};

TEST(SparsePattern, MergesDuplicatesAndSortsRows) {
  Tridiagonal t(5);
  EXPECT_EQ(t.a.nnz(), 5 + 2 * 4);
  EXPECT_EQ(t.slots[0], t.slots[1]);
  for (int c = 0; c < t.a.n; ++c) {
    for (int k = t.a.colPtr[static_cast<std::size_t>(c)] + 1; k < t.a.colPtr[static_cast<std::size_t>(c) + 1]; ++k) {
      EXPECT_LT(t.a.rowIdx[static_cast<std::size_t>(k - 1)], t.a.rowIdx[static_cast<std::size_t>(k)]);
    }
  }
  EXPECT_EQ(t.a.slot(2, 3), t.slots[static_cast<std::size_t>(t.diag[2] + 3)]);
  EXPECT_EQ(t.a.slot(0, 4), -1);
  EXPECT_THROW(SparsePatternBuilder(3).add(3, 0), SparseSolverError);
}

TEST(SparseLuSolver, SolvesAndRefactorsWithFixedPattern) {
  Tridiagonal t(50);
  SparseLuSolver solver;
  solver.analyze(t.a);
  for (double d : {4.0, 3.0, 5.0}) {
    t.fill(d);
    solver.factor(t.a);
    EXPECT_EQ(solver.backend(), LuBackend::Klu);
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(50, -1.0, 2.0);
    Eigen::VectorXd b = t.a.multiply(x);
    solver.solve(b);
    EXPECT_LT((b - x).norm(), 1e-12);
  }
  EXPECT_EQ(solver.stats().analyses, 1);
  EXPECT_EQ(solver.stats().factorizations, 1);
  EXPECT_EQ(solver.stats().refactorizations, 2);
  EXPECT_EQ(solver.stats().solves, 3);
}

TEST(SparseLuSolver, RepivotsWhenReusedPivotsBecomeZero) {
  // [[e, 1], [1, 1]]: first factor with e = 1 pivots on (0,0); refactor with e = 0 would divide by
  // zero with the old pivot order, so the solver must fall back to a fresh factorization.
  SparsePatternBuilder b(2);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) b.add(i, j);
  std::vector<int> slots;
  CscMatrix a = b.finalize(slots);
  auto set = [&](double e) {
    a.values[static_cast<std::size_t>(a.slot(0, 0))] = e;
    a.values[static_cast<std::size_t>(a.slot(0, 1))] = 1.0;
    a.values[static_cast<std::size_t>(a.slot(1, 0))] = 1.0;
    a.values[static_cast<std::size_t>(a.slot(1, 1))] = 2.0;
  };
  SparseLuSolver solver;
  solver.analyze(a);
  set(1.0);
  solver.factor(a);
  set(0.0);
  solver.factor(a);
  Eigen::VectorXd rhs(2);
  rhs << 1.0, 2.0;  // solution (0, 1)
  solver.solve(rhs);
  EXPECT_NEAR(rhs(0), 0.0, 1e-14);
  EXPECT_NEAR(rhs(1), 1.0, 1e-14);
  EXPECT_EQ(solver.stats().factorizations, 2);
}

TEST(SparseLuSolver, SingularMatrixNamesTheColumn) {
  // 4x4 diagonal with column 2 empty of value: a DOF without stiffness.
  SparsePatternBuilder b(4);
  for (int i = 0; i < 4; ++i) b.add(i, i);
  b.add(0, 1);
  std::vector<int> slots;
  CscMatrix a = b.finalize(slots);
  a.values[static_cast<std::size_t>(a.slot(0, 0))] = 2.0;
  a.values[static_cast<std::size_t>(a.slot(1, 1))] = 3.0;
  a.values[static_cast<std::size_t>(a.slot(3, 3))] = 1.0;
  a.values[static_cast<std::size_t>(a.slot(0, 1))] = 1.0;
  SparseLuSolver solver;
  solver.analyze(a);
  try {
    solver.factor(a);
    FAIL() << "expected SingularMatrixError";
  } catch (const SingularMatrixError& e) {
    EXPECT_EQ(e.column(), 2);
    EXPECT_NE(std::string(e.what()).find("column 2"), std::string::npos) << e.what();
  }
  Eigen::VectorXd ones = Eigen::VectorXd::Ones(4);
  EXPECT_THROW(solver.solve(ones), SparseSolverError);
}

TEST(SparseLuSolver, FallsBackToUmfpackOnPoorKluRcond) {
  // [[1, 1], [1, 1 + 1e-6]]: rcond ~1e-6 whatever the row scaling. With the KLU threshold raised
  // to 1e-3, KLU is distrusted and UMFPACK (threshold 1e-12) must take over and solve.
  SparsePatternBuilder b(2);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) b.add(i, j);
  std::vector<int> slots;
  CscMatrix a = b.finalize(slots);
  a.values[static_cast<std::size_t>(a.slot(0, 0))] = 1.0;
  a.values[static_cast<std::size_t>(a.slot(0, 1))] = 1.0;
  a.values[static_cast<std::size_t>(a.slot(1, 0))] = 1.0;
  a.values[static_cast<std::size_t>(a.slot(1, 1))] = 1.0 + 1e-6;
  SparseSolverOptions opt;
  opt.kluRcondThreshold = 1e-3;
  opt.minimumRcond = 1e-12;
  SparseLuSolver solver(opt);
  solver.analyze(a);
  solver.factor(a);
  EXPECT_EQ(solver.backend(), LuBackend::Umfpack);
  EXPECT_EQ(solver.stats().umfpackFallbacks, 1);
  EXPECT_LT(solver.rcond(), 1e-5);
  Eigen::VectorXd rhs(2);
  rhs << 2.0, 2.0 + 1e-6;  // solution (1, 1)
  solver.solve(rhs);
  EXPECT_NEAR(rhs(0), 1.0, 1e-8);
  EXPECT_NEAR(rhs(1), 1.0, 1e-8);

  opt.minimumRcond = 1e-4;
  SparseLuSolver strict(opt);
  strict.analyze(a);
  try {
    strict.factor(a);
    FAIL() << "expected IllConditionedMatrixError";
  } catch (const IllConditionedMatrixError& e) {
    EXPECT_LT(e.rcond(), 1e-5);
  }
  opt.allowUmfpackFallback = false;
  SparseLuSolver kluOnly(opt);
  kluOnly.analyze(a);
  EXPECT_THROW(kluOnly.factor(a), IllConditionedMatrixError);
}

TEST(SparseLuSolver, RejectsChangedPatternAndIsMovable) {
  Tridiagonal t(6);
  t.fill(4.0);
  SparseLuSolver solver;
  solver.analyze(t.a);
  Tridiagonal other(7);
  other.fill(4.0);
  EXPECT_THROW(solver.factor(other.a), SparseSolverError);
  SparseLuSolver moved(std::move(solver));
  moved.factor(t.a);
  Eigen::VectorXd rhs = Eigen::VectorXd::Ones(6);
  const Eigen::VectorXd expect = t.a.toDense().lu().solve(rhs);
  moved.solve(rhs);
  EXPECT_LT((rhs - expect).norm(), 1e-13);
}

}  // namespace
}  // namespace swashplate::structure
