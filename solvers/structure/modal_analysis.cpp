#include "solvers/structure/modal_analysis.hpp"

#include <Eigen/Eigenvalues>

#include <stdexcept>

namespace swashplate::structure {

ModalResult modalAnalysis(const StructuralModel& model, double loadFactor) {
  if (model.multiplierCount() > 0) {
    throw std::invalid_argument("modalAnalysis: joints (Lagrange multipliers) are not supported yet");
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

}  // namespace swashplate::structure
