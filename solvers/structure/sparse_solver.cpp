#include "solvers/structure/sparse_solver.hpp"

#include <suitesparse/klu.h>
#include <suitesparse/umfpack.h>

#include <algorithm>
#include <numeric>
#include <sstream>

namespace swashplate::structure {

// ---------------------------------------------------------------------------------------------
// CscMatrix / SparsePatternBuilder

void CscMatrix::setZero() { std::fill(values.begin(), values.end(), 0.0); }

int CscMatrix::slot(int row, int col) const {
  if (col < 0 || col >= n) return -1;
  const auto first = rowIdx.begin() + colPtr[static_cast<std::size_t>(col)];
  const auto last = rowIdx.begin() + colPtr[static_cast<std::size_t>(col) + 1];
  const auto it = std::lower_bound(first, last, row);
  if (it == last || *it != row) return -1;
  return static_cast<int>(it - rowIdx.begin());
}

Eigen::MatrixXd CscMatrix::toDense() const {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c) {
    for (int k = colPtr[static_cast<std::size_t>(c)]; k < colPtr[static_cast<std::size_t>(c) + 1]; ++k) {
      d(rowIdx[static_cast<std::size_t>(k)], c) += values[static_cast<std::size_t>(k)];
    }
  }
  return d;
}

Eigen::VectorXd CscMatrix::multiply(const Eigen::VectorXd& x) const {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  for (int c = 0; c < n; ++c) {
    for (int k = colPtr[static_cast<std::size_t>(c)]; k < colPtr[static_cast<std::size_t>(c) + 1]; ++k) {
      y(rowIdx[static_cast<std::size_t>(k)]) += values[static_cast<std::size_t>(k)] * x(c);
    }
  }
  return y;
}

SparsePatternBuilder::SparsePatternBuilder(int n) : n_(n) {
  if (n < 0) throw SparseSolverError("SparsePatternBuilder: negative dimension");
}

int SparsePatternBuilder::add(int row, int col) {
  if (row < 0 || row >= n_ || col < 0 || col >= n_) {
    std::ostringstream msg;
    msg << "SparsePatternBuilder: entry (" << row << ", " << col << ") outside " << n_ << "x" << n_;
    throw SparseSolverError(msg.str());
  }
  rows_.push_back(row);
  cols_.push_back(col);
  return static_cast<int>(rows_.size()) - 1;
}

CscMatrix SparsePatternBuilder::finalize(std::vector<int>& slotOfEntry) const {
  const std::size_t m = rows_.size();
  // Sort entry ids by (col, row); a single pass then merges duplicates.
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const auto ua = static_cast<std::size_t>(a);
    const auto ub = static_cast<std::size_t>(b);
    return cols_[ua] != cols_[ub] ? cols_[ua] < cols_[ub] : rows_[ua] < rows_[ub];
  });
  CscMatrix a;
  a.n = n_;
  a.colPtr.assign(static_cast<std::size_t>(n_) + 1, 0);
  slotOfEntry.assign(m, -1);
  int lastRow = -1;
  int lastCol = -1;
  for (const int id : order) {
    const auto u = static_cast<std::size_t>(id);
    if (rows_[u] != lastRow || cols_[u] != lastCol) {
      a.rowIdx.push_back(rows_[u]);
      ++a.colPtr[static_cast<std::size_t>(cols_[u]) + 1];
      lastRow = rows_[u];
      lastCol = cols_[u];
    }
    slotOfEntry[u] = static_cast<int>(a.rowIdx.size()) - 1;
  }
  for (std::size_t c = 0; c < static_cast<std::size_t>(n_); ++c) a.colPtr[c + 1] += a.colPtr[c];
  a.values.assign(a.rowIdx.size(), 0.0);
  return a;
}

// ---------------------------------------------------------------------------------------------
// RAII handles. KLU frees through its klu_common, so the common lives on the heap (stable address
// across moves of the solver) and every deleter keeps a pointer to it.

namespace {

struct KluSymbolicDeleter {
  klu_common* common = nullptr;
  void operator()(klu_symbolic* s) const { klu_free_symbolic(&s, common); }
};
struct KluNumericDeleter {
  klu_common* common = nullptr;
  void operator()(klu_numeric* s) const { klu_free_numeric(&s, common); }
};
struct UmfSymbolicDeleter {
  void operator()(void* s) const { umfpack_di_free_symbolic(&s); }
};
struct UmfNumericDeleter {
  void operator()(void* s) const { umfpack_di_free_numeric(&s); }
};

}  // namespace

struct SparseLuSolver::Impl {
  std::unique_ptr<klu_common> common = std::make_unique<klu_common>();
  std::unique_ptr<klu_symbolic, KluSymbolicDeleter> symbolic{nullptr, KluSymbolicDeleter{}};
  std::unique_ptr<klu_numeric, KluNumericDeleter> numeric{nullptr, KluNumericDeleter{}};
  std::unique_ptr<void, UmfSymbolicDeleter> umfSymbolic{nullptr};
  std::unique_ptr<void, UmfNumericDeleter> umfNumeric{nullptr};
  // Private copy of the pattern: the C APIs take non-const pointers, and keeping our own copy
  // lets factor() verify the caller did not change the pattern behind our back.
  std::vector<int> colPtr;
  std::vector<int> rowIdx;
  std::vector<double> scratch;    // UMFPACK solve needs separate x and b
  std::vector<double> umfValues;  // values UMFPACK factored, kept for its iterative refinement
  int n = 0;

  Impl() {
    klu_defaults(common.get());
    symbolic = std::unique_ptr<klu_symbolic, KluSymbolicDeleter>(nullptr, KluSymbolicDeleter{common.get()});
    numeric = std::unique_ptr<klu_numeric, KluNumericDeleter>(nullptr, KluNumericDeleter{common.get()});
  }
  ~Impl() {
    // Numeric before symbolic before common (members destroy in reverse order anyway; explicit
    // for clarity since the deleters dereference `common`).
    numeric.reset();
    symbolic.reset();
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  Impl(Impl&&) = delete;
  Impl& operator=(Impl&&) = delete;
};

SparseLuSolver::SparseLuSolver(SparseSolverOptions options)
    : options_(options), impl_(std::make_unique<Impl>()) {}
SparseLuSolver::~SparseLuSolver() = default;
SparseLuSolver::SparseLuSolver(SparseLuSolver&&) noexcept = default;
SparseLuSolver& SparseLuSolver::operator=(SparseLuSolver&&) noexcept = default;

void SparseLuSolver::analyze(const CscMatrix& a) {
  if (a.n <= 0 || a.colPtr.size() != static_cast<std::size_t>(a.n) + 1) {
    throw SparseSolverError("SparseLuSolver::analyze: malformed CSC matrix");
  }
  Impl& im = *impl_;
  im.numeric.reset();
  im.symbolic.reset();
  im.umfNumeric.reset();
  im.umfSymbolic.reset();
  backend_ = LuBackend::None;
  im.n = a.n;
  im.colPtr = a.colPtr;
  im.rowIdx = a.rowIdx;
  im.scratch.assign(static_cast<std::size_t>(a.n), 0.0);
  im.symbolic.reset(klu_analyze(im.n, im.colPtr.data(), im.rowIdx.data(), im.common.get()));
  if (!im.symbolic) {
    std::ostringstream msg;
    msg << "klu_analyze failed (status " << im.common->status << ") for n = " << a.n
        << ", nnz = " << a.nnz();
    throw SparseSolverError(msg.str());
  }
  ++stats_.analyses;
}

void SparseLuSolver::discardFactorization() {
  impl_->numeric.reset();
  impl_->umfNumeric.reset();
  backend_ = LuBackend::None;
}

void SparseLuSolver::factor(const CscMatrix& a) {
  Impl& im = *impl_;
  if (!im.symbolic) throw SparseSolverError("SparseLuSolver::factor called before analyze");
  if (a.n != im.n || a.colPtr != im.colPtr || a.nnz() != static_cast<int>(im.rowIdx.size())) {
    throw SparseSolverError("SparseLuSolver::factor: pattern differs from the analyzed one");
  }
  // KLU and UMFPACK document Ax as input-only; the const_cast only adapts their C signatures.
  double* ax = const_cast<double*>(a.values.data());
  klu_common* common = im.common.get();

  // 1. Cheap path: same pivot sequence as the previous factorization.
  if (backend_ == LuBackend::Klu && im.numeric) {
    if (klu_refactor(im.colPtr.data(), im.rowIdx.data(), ax, im.symbolic.get(), im.numeric.get(),
                     common) != 0 &&
        klu_rcond(im.symbolic.get(), im.numeric.get(), common) != 0 &&
        common->rcond >= options_.kluRcondThreshold) {
      rcond_ = common->rcond;
      ++stats_.refactorizations;
      return;
    }
  }
  // 2. Full KLU factorization with fresh partial pivoting.
  im.numeric.reset();
  im.umfNumeric.reset();
  backend_ = LuBackend::None;
  im.numeric.reset(klu_factor(im.colPtr.data(), im.rowIdx.data(), ax, im.symbolic.get(), common));
  ++stats_.factorizations;
  int singularColumn = -1;
  double kluRcond = 0.0;
  if (im.numeric) {
    if (klu_rcond(im.symbolic.get(), im.numeric.get(), common) != 0) kluRcond = common->rcond;
    if (kluRcond >= options_.kluRcondThreshold) {
      backend_ = LuBackend::Klu;
      rcond_ = kluRcond;
      return;
    }
  } else if (common->status == KLU_SINGULAR) {
    singularColumn = common->singular_col;
  } else {
    std::ostringstream msg;
    msg << "klu_factor failed with status " << common->status;
    throw SparseSolverError(msg.str());
  }
  im.numeric.reset();

  // 3. UMFPACK: threshold pivoting over the whole matrix, more robust than KLU's block pivoting.
  auto singular = [&](const char* who) {
    std::ostringstream msg;
    msg << "singular matrix (" << who << "): no usable pivot in column " << singularColumn
        << " of " << im.n;
    return SingularMatrixError(singularColumn, msg.str());
  };
  if (!options_.allowUmfpackFallback) {
    if (singularColumn >= 0) throw singular("KLU");
    std::ostringstream msg;
    msg << "ill-conditioned matrix: KLU rcond " << kluRcond << " < " << options_.kluRcondThreshold;
    throw IllConditionedMatrixError(kluRcond, msg.str());
  }
  ++stats_.umfpackFallbacks;
  double control[UMFPACK_CONTROL];
  double info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  if (!im.umfSymbolic) {
    void* sym = nullptr;
    const int status = umfpack_di_symbolic(im.n, im.n, im.colPtr.data(), im.rowIdx.data(), ax, &sym,
                                           control, info);
    im.umfSymbolic.reset(sym);
    if (status != UMFPACK_OK) {
      std::ostringstream msg;
      msg << "umfpack_di_symbolic failed with status " << status;
      throw SparseSolverError(msg.str());
    }
  }
  void* num = nullptr;
  const int status = umfpack_di_numeric(im.colPtr.data(), im.rowIdx.data(), ax, im.umfSymbolic.get(),
                                        &num, control, info);
  im.umfNumeric.reset(num);
  if (status == UMFPACK_WARNING_singular_matrix) {
    im.umfNumeric.reset();
    throw singular("KLU and UMFPACK");
  }
  if (status != UMFPACK_OK) {
    im.umfNumeric.reset();
    std::ostringstream msg;
    msg << "umfpack_di_numeric failed with status " << status;
    throw SparseSolverError(msg.str());
  }
  const double umfRcond = info[UMFPACK_RCOND];
  if (!(umfRcond >= options_.minimumRcond)) {
    im.umfNumeric.reset();
    std::ostringstream msg;
    msg << "ill-conditioned matrix: rcond " << umfRcond << " (KLU " << kluRcond << ") < "
        << options_.minimumRcond;
    throw IllConditionedMatrixError(umfRcond, msg.str());
  }
  im.umfValues = a.values;  // rare path: the copy is acceptable here
  backend_ = LuBackend::Umfpack;
  rcond_ = umfRcond;
}

void SparseLuSolver::solve(Eigen::Ref<Eigen::VectorXd> rhs) {
  Impl& im = *impl_;
  if (rhs.size() != im.n) throw SparseSolverError("SparseLuSolver::solve: size mismatch");
  if (backend_ == LuBackend::Klu) {
    if (klu_solve(im.symbolic.get(), im.numeric.get(), im.n, 1, rhs.data(), im.common.get()) == 0) {
      throw SparseSolverError("klu_solve failed");
    }
  } else if (backend_ == LuBackend::Umfpack) {
    std::copy(rhs.data(), rhs.data() + im.n, im.scratch.begin());
    double info[UMFPACK_INFO];
    const int status = umfpack_di_solve(UMFPACK_A, im.colPtr.data(), im.rowIdx.data(),
                                        im.umfValues.data(), rhs.data(), im.scratch.data(), im.umfNumeric.get(), nullptr,
                                        info);
    if (status != UMFPACK_OK) {
      std::ostringstream msg;
      msg << "umfpack_di_solve failed with status " << status;
      throw SparseSolverError(msg.str());
    }
  } else {
    throw SparseSolverError("SparseLuSolver::solve called without a valid factorization");
  }
  ++stats_.solves;
}

}  // namespace swashplate::structure
