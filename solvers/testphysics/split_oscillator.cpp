// TEST PHYSICS: split oscillator. See split_oscillator.hpp.
#include "solvers/testphysics/split_oscillator.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace swashplate::testphysics {
namespace {

std::string formatExact(double value) {
  // 17 significant digits round-trip a double, so a message shows exactly which values disagreed.
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

void validate(const MassParams& p, const char* who) {
  const auto fail = [who](const std::string& what) {
    throw std::invalid_argument(std::string("testphysics: ") + who + " mass: " + what);
  };
  if (!(std::isfinite(p.mass) && p.mass > 0.0)) fail("mass must be finite and > 0, got " + formatExact(p.mass));
  if (!(std::isfinite(p.k_wall) && p.k_wall >= 0.0)) {
    fail("k_wall must be finite and >= 0, got " + formatExact(p.k_wall));
  }
  if (!(std::isfinite(p.k_coupling) && p.k_coupling > 0.0)) {
    fail("k_coupling must be finite and > 0, got " + formatExact(p.k_coupling));
  }
  if (!std::isfinite(p.x0)) fail("x0 must be finite, got " + formatExact(p.x0));
  if (!std::isfinite(p.v0)) fail("v0 must be finite, got " + formatExact(p.v0));
  if (p.substeps < 1) fail("substeps must be >= 1");
}

void validateStep(double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw std::invalid_argument("testphysics: dt must be finite and > 0, got " + formatExact(dt));
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// StructureMass

StructureMass::StructureMass(MassParams params) : params_(params), x_(params.x0), v_(params.v0) {
  validate(params_, "structure");
}

double StructureMass::acceleration(double x) const {
  return (-params_.k_wall * x + force_) / params_.mass;
}

MassState StructureMass::state() const { return {x_, v_, acceleration(x_)}; }

void StructureMass::setForce(double force) { force_ = force; }

void StructureMass::advance(double dt) {
  validateStep(dt);
  const double h = dt / static_cast<double>(params_.substeps);
  double x = x_;
  double v = v_;
  for (unsigned i = 0; i < params_.substeps; ++i) {
    // Classical RK4 on (x, v)' = (v, a(x)); the force is constant over the step (zero-order hold).
    const double k1x = v;
    const double k1v = acceleration(x);
    const double k2x = v + 0.5 * h * k1v;
    const double k2v = acceleration(x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v;
    const double k3v = acceleration(x + 0.5 * h * k2x);
    const double k4x = v + h * k3v;
    const double k4v = acceleration(x + h * k3x);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  x_ = x;
  v_ = v;
}

void StructureMass::restore(const Checkpoint& checkpoint) {
  x_ = checkpoint.x;
  v_ = checkpoint.v;
  force_ = checkpoint.force;
}

// ---------------------------------------------------------------------------------------------------
// AeroMass

AeroMass::AeroMass(MassParams params)
    : params_(params), x_(params.x0), v_(params.v0), x_other_(params.x0) {
  validate(params_, "aero");
}

double AeroMass::acceleration(double x, double x_other) const {
  return (-params_.k_wall * x - params_.k_coupling * (x - x_other)) / params_.mass;
}

MassState AeroMass::state(double x_other) const { return {x_, v_, acceleration(x_, x_other)}; }

void AeroMass::advance(double dt, double x_other_begin, double x_other_end) {
  validateStep(dt);
  const unsigned n = params_.substeps;
  const double h = dt / static_cast<double>(n);
  const double slope = x_other_end - x_other_begin;
  // x_other at a fraction of the whole step. Fractions come from integer ratios rather than accumulated
  // times, and a held input (slope exactly 0) stays exactly x_other_begin.
  const auto other = [&](unsigned half_substeps) {
    return x_other_begin + slope * (static_cast<double>(half_substeps) / static_cast<double>(2 * n));
  };
  double x = x_;
  double v = v_;
  for (unsigned i = 0; i < n; ++i) {
    const double o_begin = other(2 * i);
    const double o_mid = other(2 * i + 1);
    const double o_end = other(2 * i + 2);
    const double k1x = v;
    const double k1v = acceleration(x, o_begin);
    const double k2x = v + 0.5 * h * k1v;
    const double k2v = acceleration(x + 0.5 * h * k1x, o_mid);
    const double k3x = v + 0.5 * h * k2v;
    const double k3v = acceleration(x + 0.5 * h * k2x, o_mid);
    const double k4x = v + h * k3v;
    const double k4v = acceleration(x + h * k3x, o_end);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  x_ = x;
  v_ = v;
  x_other_ = x_other_end;
}

double AeroMass::couplingForce(double x_other) const { return params_.k_coupling * (x_ - x_other); }

void AeroMass::restore(const Checkpoint& checkpoint) {
  x_ = checkpoint.x;
  v_ = checkpoint.v;
  x_other_ = checkpoint.x_other;
}

// ---------------------------------------------------------------------------------------------------
// MonolithicOscillator

MonolithicOscillator::MonolithicOscillator(MassParams structure, MassParams aero) {
  validate(structure, "structure");
  validate(aero, "aero");
  const double ks = structure.k_coupling;
  const double ka = aero.k_coupling;
  // Both sides state k2 separately (two case-file entries, two processes); a mismatch means the two
  // halves do not describe one physical system, so there is no reference to compare against.
  if (std::abs(ks - ka) > 1e-12 * std::max(std::abs(ks), std::abs(ka))) {
    throw std::invalid_argument("testphysics: k_coupling disagrees between structure (" + formatExact(ks) +
                                " N/m) and aero (" + formatExact(ka) + " N/m)");
  }
  m1_ = structure.mass;
  m2_ = aero.mass;
  k1_ = structure.k_wall;
  k2_ = aero.k_coupling;
  k3_ = aero.k_wall;

  Eigen::Matrix2d mass_matrix;
  mass_matrix << m1_, 0.0, 0.0, m2_;
  Eigen::Matrix2d stiffness;
  stiffness << k1_ + k2_, -k2_, -k2_, k2_ + k3_;
  // K phi = omega^2 M phi; Eigen returns M-normalised eigenvectors (phi^T M phi = 1), eigenvalues
  // ascending.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver(stiffness, mass_matrix);
  if (solver.info() != Eigen::Success) throw std::runtime_error("testphysics: modal decomposition failed");
  const Eigen::Vector2d x0(structure.x0, aero.x0);
  const Eigen::Vector2d v0(structure.v0, aero.v0);
  for (int j = 0; j < 2; ++j) {
    // A free-free system (k1 = k3 = 0) has a rigid mode whose eigenvalue may come out as -1e-16.
    omega_[static_cast<std::size_t>(j)] = std::sqrt(std::max(solver.eigenvalues()(j), 0.0));
    const Eigen::Vector2d phi = solver.eigenvectors().col(j);
    modes_[0][static_cast<std::size_t>(j)] = phi(0);
    modes_[1][static_cast<std::size_t>(j)] = phi(1);
    // Modal projection q = phi^T M x (M-orthonormal modes).
    q0_[static_cast<std::size_t>(j)] = phi.dot(mass_matrix * x0);
    qd0_[static_cast<std::size_t>(j)] = phi.dot(mass_matrix * v0);
  }
}

MonolithicOscillator::Solution MonolithicOscillator::at(double t) const {
  std::array<double, 2> q{};
  std::array<double, 2> qd{};
  std::array<double, 2> qdd{};
  for (std::size_t j = 0; j < 2; ++j) {
    const double w = omega_[j];
    const double c = std::cos(w * t);
    const double s = std::sin(w * t);
    // sin(w t) / w -> t for the rigid mode.
    const double s_over_w = w > 0.0 ? s / w : t;
    q[j] = q0_[j] * c + qd0_[j] * s_over_w;
    qd[j] = -q0_[j] * w * s + qd0_[j] * c;
    qdd[j] = -w * w * q[j];
  }
  const auto phys = [this](const std::array<double, 2>& modal, std::size_t row) {
    return modes_[row][0] * modal[0] + modes_[row][1] * modal[1];
  };
  return {phys(q, 0), phys(qd, 0), phys(qdd, 0), phys(q, 1), phys(qd, 1), phys(qdd, 1)};
}

double MonolithicOscillator::energy(const Solution& s) const {
  const double stretch = s.x2 - s.x1;
  return 0.5 * (m1_ * s.v1 * s.v1 + m2_ * s.v2 * s.v2) +
         0.5 * (k1_ * s.x1 * s.x1 + k2_ * stretch * stretch + k3_ * s.x2 * s.x2);
}

// ---------------------------------------------------------------------------------------------------
// runStaggered

std::vector<Sample> runStaggered(MassParams structure_params, MassParams aero_params, double dt, int steps,
                                 Scheme scheme) {
  validateStep(dt);
  if (steps < 0) throw std::invalid_argument("testphysics: steps must be >= 0, got " + std::to_string(steps));
  StructureMass structure(structure_params);
  AeroMass aero(aero_params);

  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(steps) + 1);
  const auto record = [&](int n) {
    const MassState s1 = structure.state();
    const MassState s2 = aero.state();
    samples.push_back({static_cast<double>(n) * dt, s1.x, s1.v, s2.x, s2.v, structure.force()});
  };

  // Initialize: the structure publishes x1(0); aero answers F(0) from it.
  double x1_published = structure.state().x;
  structure.setForce(aero.couplingForce(x1_published));
  record(0);

  for (int n = 0; n < steps; ++n) {
    const double x1_n = x1_published;
    switch (scheme) {
      case Scheme::Serial: {
        structure.advance(dt);
        x1_published = structure.state().x;
        aero.advance(dt, x1_n, x1_published);
        structure.setForce(aero.couplingForce(x1_published));
        break;
      }
      case Scheme::Parallel: {
        // Both sides step from the data exchanged at t(n); the exchange at t(n+1) happens after.
        structure.advance(dt);
        aero.advance(dt, x1_n, x1_n);
        const double force = aero.couplingForce(x1_n);
        x1_published = structure.state().x;
        structure.setForce(force);
        break;
      }
    }
    record(n + 1);
  }
  return samples;
}

}  // namespace swashplate::testphysics
