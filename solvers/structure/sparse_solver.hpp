#pragma once
// Sparse direct solver for the structural Newton iterations.
//
// The Jacobian of a finite-element assembly has a pattern fixed by the mesh, so the pattern is
// built ONCE (SparsePatternBuilder -> CscMatrix + slot map) and only values change per iteration.
// SparseLuSolver analyzes that pattern once with KLU (BTF + AMD ordering), then per iteration does
// klu_refactor (same pivots, no allocation) and falls back to a fresh klu_factor when the reused
// pivots become poor, and to UMFPACK when KLU reports a singular or ill-conditioned matrix.
// Failures are typed so callers (load-step cutting, time-step control) can react to the cause.
#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::structure {

// Compressed sparse column, 0-based, int32 indices as KLU/UMFPACK 'di' expect.
struct CscMatrix {
  int n = 0;
  std::vector<int> colPtr;    // size n + 1
  std::vector<int> rowIdx;    // size nnz, sorted within each column
  std::vector<double> values; // size nnz

  int nnz() const { return static_cast<int>(rowIdx.size()); }
  void setZero();
  // Index into values of entry (row, col); -1 when outside the pattern. Binary search: for
  // setup and tests, not the assembly loop (which uses precomputed slots).
  int slot(int row, int col) const;
  Eigen::MatrixXd toDense() const;
  // y = A x
  Eigen::VectorXd multiply(const Eigen::VectorXd& x) const;
};

// Collects (row, col) entries, duplicates allowed; finalize() merges them into a CscMatrix and
// returns, for every add() call in order, the slot in CscMatrix::values it accumulates into.
class SparsePatternBuilder {
 public:
  explicit SparsePatternBuilder(int n);
  // Returns the entry id (0, 1, 2, ...) used to index the slot map.
  int add(int row, int col);
  CscMatrix finalize(std::vector<int>& slotOfEntry) const;
  int entryCount() const { return static_cast<int>(rows_.size()); }

 private:
  int n_;
  std::vector<int> rows_;
  std::vector<int> cols_;
};

class SparseSolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Zero pivot: `column()` is the column of the ORIGINAL matrix (the DOF index) that KLU found
// without a usable pivot, which usually names the unconstrained DOF directly.
class SingularMatrixError : public SparseSolverError {
 public:
  SingularMatrixError(int column, const std::string& what) : SparseSolverError(what), column_(column) {}
  int column() const { return column_; }

 private:
  int column_;
};

// Both KLU and UMFPACK factor the matrix but the reciprocal condition estimate is below
// SparseSolverOptions::minimumRcond: the solution would be dominated by round-off.
class IllConditionedMatrixError : public SparseSolverError {
 public:
  IllConditionedMatrixError(double rcond, const std::string& what)
      : SparseSolverError(what), rcond_(rcond) {}
  double rcond() const { return rcond_; }

 private:
  double rcond_;
};

struct SparseSolverOptions {
  // Below this crude KLU rcond (min|U_ii| / max|U_ii|) the KLU factors are not trusted: first a
  // re-pivoting klu_factor, then UMFPACK.
  double kluRcondThreshold = 1e-12;
  // Below this (UMFPACK's estimate) the matrix is reported as ill-conditioned.
  double minimumRcond = 1e-16;
  bool allowUmfpackFallback = true;
};

enum class LuBackend { None, Klu, Umfpack };

struct SparseSolverStats {
  int analyses = 0;
  int factorizations = 0;    // full klu_factor
  int refactorizations = 0;  // klu_refactor that were accepted
  int umfpackFallbacks = 0;
  int solves = 0;
};

class SparseLuSolver {
 public:
  explicit SparseLuSolver(SparseSolverOptions options = {});
  ~SparseLuSolver();
  SparseLuSolver(SparseLuSolver&&) noexcept;
  SparseLuSolver& operator=(SparseLuSolver&&) noexcept;
  SparseLuSolver(const SparseLuSolver&) = delete;
  SparseLuSolver& operator=(const SparseLuSolver&) = delete;

  // Symbolic analysis of the pattern (values ignored). Call again only when the pattern changes.
  void analyze(const CscMatrix& a);
  // Numeric factorization of a matrix with the analyzed pattern. Throws SingularMatrixError,
  // IllConditionedMatrixError or SparseSolverError.
  void factor(const CscMatrix& a);
  // Forgets the numeric factorization (and its pivot sequence): the next factor() is a fresh
  // klu_factor, as after analyze(). Checkpoint/restore uses it so that a restored solver and the
  // one it was saved from refactor identically (sparse_solver.cpp).
  void discardFactorization();
  // In-place solve A x = b with the last successful factorization.
  void solve(Eigen::Ref<Eigen::VectorXd> rhsInSolutionOut);

  LuBackend backend() const { return backend_; }
  double rcond() const { return rcond_; }
  const SparseSolverStats& stats() const { return stats_; }

 private:
  struct Impl;
  SparseSolverOptions options_;
  std::unique_ptr<Impl> impl_;
  LuBackend backend_ = LuBackend::None;
  double rcond_ = 0.0;
  SparseSolverStats stats_;
};

}  // namespace swashplate::structure
