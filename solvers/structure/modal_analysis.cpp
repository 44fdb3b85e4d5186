#include "solvers/structure/modal_analysis.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace swashplate::structure {

ModalResult modalAnalysis(const StructuralModel& model, double loadFactor) {
  if (model.multiplierCount() > 0) {
    throw std::invalid_argument("modalAnalysis: joints (Lagrange multipliers) are not supported here; use "
                                "complexModalAnalysis");
  }
  Eigen::VectorXd residual;
  CscMatrix jac = model.jacobianPattern();
  model.assemble(loadFactor, residual, jac);
  const Eigen::MatrixXd kd = jac.toDense();
  const Eigen::MatrixXd k = 0.5 * (kd + kd.transpose());
  const Eigen::MatrixXd m = model.assembleDenseMass();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(k, m, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (eig.info() != Eigen::Success) {
    throw std::runtime_error("modalAnalysis: eigensolver failed (mass matrix not positive definite?)");
  }
  ModalResult out;
  out.frequencies = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  out.modes = eig.eigenvectors();
  return out;
}

ComplexModalResult complexModes(const LinearizedSystem& system) {
  const Eigen::MatrixXd& n = system.basis;
  const Eigen::Index p = n.cols();
  if (p == 0) throw std::invalid_argument("complexModes: the constraints leave no free coordinate");
  Eigen::MatrixXd mr = n.transpose() * system.mass * n;
  mr = 0.5 * (mr + mr.transpose());
  const Eigen::MatrixXd gr = n.transpose() * system.damping * n;
  const Eigen::MatrixXd kr = n.transpose() * system.stiffness * n;
  // A coordinate without inertia would give an infinite eigenvalue (or a Cholesky of round-off):
  // refuse it by name instead.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> mEig(mr, Eigen::EigenvaluesOnly);
  const double mMax = mEig.eigenvalues().cwiseAbs().maxCoeff();
  if (mEig.info() != Eigen::Success || !(mEig.eigenvalues()(0) > 1e-12 * mMax)) {
    std::ostringstream os;
    os << "complexModes: the mass matrix is not positive definite on the " << p
       << " coordinates the constraints leave free (smallest eigenvalue " << mEig.eigenvalues()(0) << ", largest "
       << mMax << "): every free motion needs inertia (beam sections: rotary inertia; rigid bodies: a full "
          "inertia tensor)";
    throw std::invalid_argument(os.str());
  }
  // Shifted inverse form: lambda = sigma + 1/mu with Ks = K + sigma G + sigma^2 M, Gs = G + 2 sigma M,
  // mu the eigenvalues of [0 I; -Ks^-1 M  -Ks^-1 Gs]. The direct form x' = [0 I; -M^-1 K ...] x
  // has a backward error eps |M^-1 K| set by the stiffest modes (axial, torsion), which swamps
  // the damping of the low modes; here the low modes dominate the matrix and keep full
  // precision. sigma = -c, c well below the modes (a real negative sigma is never an
  // oscillating mode; if it hits an overdamped root, Ks is singular and c is moved).
  const double kNorm = kr.lpNorm<Eigen::Infinity>();
  double c = kNorm > 0.0 ? 1e-3 * std::sqrt(kNorm / mMax) : 1.0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * p, 2 * p);
  for (int attempt = 0;; ++attempt) {
    const Eigen::MatrixXd ks = kr - c * gr + c * c * mr;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(ks);
    const Eigen::MatrixXd inv = lu.inverse();
    const double rcond = 1.0 / (ks.lpNorm<1>() * inv.lpNorm<1>());
    if (inv.allFinite() && rcond > 1e-13) {
      a.topRightCorner(p, p).setIdentity();
      a.bottomLeftCorner(p, p) = -inv * mr;
      a.bottomRightCorner(p, p) = -inv * (gr - 2.0 * c * mr);
      break;
    }
    if (attempt == 5) throw std::runtime_error("complexModes: no regular shift found for the shifted inverse form");
    c *= 1.618;
  }
  if (!a.allFinite()) throw std::runtime_error("complexModes: non-finite state matrix");
  const Eigen::EigenSolver<Eigen::MatrixXd> es(a, true);
  if (es.info() != Eigen::Success) throw std::runtime_error("complexModes: eigensolver failed");
  ComplexModalResult out;
  out.coordinates = static_cast<int>(p);
  out.constraintRank = system.constraintRank;
  out.equilibriumResidual = system.equilibriumResidual;
  const Eigen::MatrixXcd basis = n.cast<std::complex<double>>();
  for (Eigen::Index k = 0; k < 2 * p; ++k) {
    const std::complex<double> mu = es.eigenvalues()(k);
    // Im lambda = -Im mu / |mu|^2: keep Im mu <= 0 for Im lambda >= 0. mu = 0 cannot occur
    // (M is positive definite).
    if (mu.imag() > 0.0) continue;  // the conjugate of a reported pair
    std::complex<double> lam = -c + 1.0 / mu;
    if (mu.imag() == 0.0) lam.imag(0.0);
    ComplexMode m;
    m.eigenvalue = lam;
    m.frequency = std::abs(lam.imag());
    m.naturalFrequency = std::abs(lam);
    m.dampingRatio = m.naturalFrequency > 0.0 ? -lam.real() / m.naturalFrequency : 0.0;
    m.shape = basis * es.eigenvectors().col(k).head(p);
    Eigen::Index big = 0;
    m.shape.cwiseAbs().maxCoeff(&big);
    if (std::abs(m.shape(big)) > 0.0) m.shape /= m.shape(big);
    out.modes.push_back(std::move(m));
  }
  std::sort(out.modes.begin(), out.modes.end(), [](const ComplexMode& x, const ComplexMode& y) {
    if (x.frequency != y.frequency) return x.frequency < y.frequency;
    return x.eigenvalue.real() < y.eigenvalue.real();
  });
  return out;
}

ComplexModalResult complexModalAnalysis(const StructuralModel& model, const LinearizationOptions& options) {
  return complexModes(linearize(model, options));
}

double modalAssurance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  const double den = a.squaredNorm() * b.squaredNorm();
  return den > 0.0 ? std::norm(a.dot(b)) / den : 0.0;
}

namespace {

struct LowestEigen {
  bool ok = false;
  double value = 0.0;
  Eigen::VectorXd vector;
  std::string failure;
};

LowestEigen lowestTangentEigenvalue(StructuralModel& model, double loadFactor, const StaticSolverOptions& options) {
  LowestEigen out;
  model.resetToReference();
  StaticSolver solver(model, options);
  const StaticResult r = solver.solve(loadFactor);
  if (!r.converged) {
    std::ostringstream os;
    os << "static equilibrium at load factor " << loadFactor << " failed: " << r.failure;
    out.failure = os.str();
    return out;
  }
  Eigen::MatrixXd kd;
  Eigen::MatrixXd basis;  // joints: the tangent on the null space of the constraint Jacobian
  if (model.multiplierCount() > 0) {
    LinearizationOptions lo;
    lo.loadFactor = loadFactor;
    const LinearizedSystem s = linearize(model, lo);  // at rest: K is the static tangent with the multipliers' terms
    basis = s.basis;
    kd = basis.transpose() * s.stiffness * basis;
  } else {
    Eigen::VectorXd residual;
    CscMatrix jac = model.jacobianPattern();
    model.assemble(loadFactor, residual, jac);
    kd = jac.toDense();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (kd + kd.transpose()));
  if (eig.info() != Eigen::Success) {
    out.failure = "eigensolver failed";
    return out;
  }
  out.ok = true;
  out.value = eig.eigenvalues()(0);
  out.vector = basis.size() > 0 ? Eigen::VectorXd(basis * eig.eigenvectors().col(0)) : Eigen::VectorXd(eig.eigenvectors().col(0));
  return out;
}

}  // namespace

BucklingResult bucklingLoadFactor(StructuralModel& model, const BucklingOptions& options) {
  if (!(options.upperLoadFactor > options.lowerLoadFactor)) {
    throw std::invalid_argument("bucklingLoadFactor: upperLoadFactor must exceed lowerLoadFactor");
  }
  BucklingResult out;
  double a = options.lowerLoadFactor;
  double b = options.upperLoadFactor;
  LowestEigen ea = lowestTangentEigenvalue(model, a, options.staticSolver);
  LowestEigen eb = lowestTangentEigenvalue(model, b, options.staticSolver);
  out.evaluations = 2;
  if (!ea.ok || !eb.ok) {
    out.failure = !ea.ok ? ea.failure : eb.failure;
    return out;
  }
  if (!(ea.value > 0.0) || !(eb.value < 0.0)) {
    std::ostringstream os;
    os << "no stability loss bracketed: lowest tangent eigenvalue " << ea.value << " at load factor " << a
       << " (expected > 0) and " << eb.value << " at " << b << " (expected < 0)";
    out.failure = os.str();
    return out;
  }
  double fa = ea.value;
  double fb = eb.value;
  int side = 0;  // Illinois: halve the stale end's value when the same end is kept twice
  for (int it = 0; it < options.maxIterations; ++it) {
    const double c = (a * fb - b * fa) / (fb - fa);
    const LowestEigen ec = lowestTangentEigenvalue(model, c, options.staticSolver);
    ++out.evaluations;
    if (!ec.ok) {
      out.failure = ec.failure;
      return out;
    }
    out.loadFactor = c;
    out.mode = ec.vector;
    if (ec.value > 0.0) {
      a = c;
      fa = ec.value;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = c;
      fb = ec.value;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
    if (ec.value == 0.0 || b - a <= options.tolerance * std::abs(c)) {
      out.converged = true;
      return out;
    }
  }
  std::ostringstream os;
  os << "bracket [" << a << ", " << b << "] not reduced to the tolerance in " << options.maxIterations
     << " iterations";
  out.failure = os.str();
  return out;
}

}  // namespace swashplate::structure
