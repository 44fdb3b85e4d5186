#include "adapters/structure/structural_analysis.hpp"

#include "solvers/structure/fan_plot.hpp"
#include "solvers/structure/floquet.hpp"
#include "solvers/structure/modal_analysis.hpp"
#include "solvers/structure/rotation.hpp"
#include "solvers/structure/static_solver.hpp"
#include "solvers/structure/steady_rotation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <numbers>

namespace swashplate::adapters {
namespace {

namespace cf = casefile;
using A = cf::MbAnalysis;
using structure::Vec3;

constexpr const char* kDofNames[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
// Modes with |lambda| below this (rad/s) are rigid-body zeros: not reported (their count is).
constexpr double kRigidBodyFrequency = 1e-6;

Vec3 vec(const cf::Vec3& v) { return {v.x(), v.y(), v.z()}; }
std::string text(const Vec3& v) { return fmt::format("({}, {}, {})", v.x(), v.y(), v.z()); }

const cf::MbJoint* findJoint(const cf::Multibody& c, const std::string& name) {
  for (const auto& j : c.joints())
    if (j.name() == name) return &j;
  return nullptr;
}

// The analysis block with its defaults filled in and its rotation resolved.
struct Resolved {
  A::Kind kind = A::KIND_UNSET;
  A::Equilibrium about = A::INITIAL;
  int loadSteps = 10;
  double loadFactor = 1.0;
  std::string rotorJoint;
  double speed = 0.0;               // rad/s
  Vec3 axis = Vec3::Zero();         // unit, or zero when nothing turns
  int modes = 6;
  double speedMin = 0.0, speedMax = 0.0;
  int speedCount = 0;
  double period = 0.0;              // s
  int stepsPerPeriod = 100;
  int eigenvalues = 6;
  int krylov = 12;
  double perturbation = 1e-6;
  double bucklingMax = 10.0;

  bool staticFirst() const {
    return kind == A::STATIC || kind == A::BUCKLING || (kind == A::MODAL && about == A::STATIC_EQUILIBRIUM);
  }
  bool rotating() const {
    return kind == A::STEADY_ROTATION || kind == A::FAN_PLOT || kind == A::FLOQUET ||
           (kind == A::MODAL && about == A::STEADY_ROTATION_EQUILIBRIUM);
  }
};

// Resolves the block and collects its problems (fields relative to "multibody.analysis.").
Resolved resolve(const cf::Multibody& c, std::vector<MultibodyProblem>* problems) {
  const A& a = c.analysis();
  const auto problem = [&](const std::string& field, std::string message) {
    if (problems) problems->push_back({"multibody.analysis." + field, std::move(message)});
  };
  Resolved r;
  r.kind = a.kind();
  r.about = a.about();
  if (r.kind == A::KIND_UNSET || !A::Kind_IsValid(r.kind)) {
    problem("kind", "expected an analysis kind (STATIC, STEADY_ROTATION, MODAL, FAN_PLOT, FLOQUET or BUCKLING), "
                    "found none");
    return r;
  }
  const std::string kind = A::Kind_Name(r.kind);
  const bool modal = r.kind == A::MODAL;
  const bool rotating = r.rotating();
  // A field the kind does not use is refused, so a misplaced value is not silently ignored.
  const auto unused = [&](const char* field, bool set, bool used, const char* users) {
    if (set && !used) problem(field, fmt::format("expected unset: analysis {} does not use it (used by {})", kind, users));
  };
  unused("about", r.about != A::INITIAL, modal, "MODAL");
  unused("load_steps", a.load_steps() != 0, r.staticFirst(), "STATIC, BUCKLING, MODAL about STATIC_EQUILIBRIUM");
  unused("load_factor", a.load_factor() != 0.0, r.kind == A::STATIC || (modal && r.about == A::STATIC_EQUILIBRIUM),
         "STATIC, MODAL about STATIC_EQUILIBRIUM");
  unused("rotor_joint", !a.rotor_joint().empty(), rotating,
         "STEADY_ROTATION, FAN_PLOT, FLOQUET, MODAL about STEADY_ROTATION_EQUILIBRIUM");
  unused("speed", a.speed() != 0.0, rotating && r.kind != A::FAN_PLOT,
         "STEADY_ROTATION, FLOQUET, MODAL about STEADY_ROTATION_EQUILIBRIUM; FAN_PLOT: speed_min, speed_max");
  unused("axis", vec(a.axis()).norm() > 0.0, rotating, "the rotating analyses");
  unused("modes", a.modes() != 0, modal || r.kind == A::FAN_PLOT, "MODAL, FAN_PLOT");
  unused("speed_min", a.speed_min() != 0.0, r.kind == A::FAN_PLOT, "FAN_PLOT");
  unused("speed_max", a.speed_max() != 0.0, r.kind == A::FAN_PLOT, "FAN_PLOT");
  unused("speed_count", a.speed_count() != 0, r.kind == A::FAN_PLOT, "FAN_PLOT");
  unused("period", a.period() != 0.0, r.kind == A::FLOQUET, "FLOQUET");
  unused("steps_per_period", a.steps_per_period() != 0, r.kind == A::FLOQUET, "FLOQUET");
  unused("eigenvalues", a.eigenvalues() != 0, r.kind == A::FLOQUET, "FLOQUET");
  unused("krylov_dimension", a.krylov_dimension() != 0, r.kind == A::FLOQUET, "FLOQUET");
  unused("perturbation", a.perturbation() != 0.0, r.kind == A::FLOQUET, "FLOQUET");
  unused("buckling_max_load_factor", a.buckling_max_load_factor() != 0.0, r.kind == A::BUCKLING, "BUCKLING");
  if (!A::Equilibrium_IsValid(r.about))
    problem("about", fmt::format("expected INITIAL, STATIC_EQUILIBRIUM or STEADY_ROTATION_EQUILIBRIUM, found {}",
                                 static_cast<int>(r.about)));

  if (a.load_steps() != 0) r.loadSteps = static_cast<int>(std::min<uint32_t>(a.load_steps(), 1u << 20));
  if (a.load_steps() > 100000) problem("load_steps", fmt::format("expected at most 100000 load steps, found {}", a.load_steps()));
  if (a.load_factor() != 0.0) r.loadFactor = a.load_factor();
  if (!std::isfinite(a.load_factor())) problem("load_factor", fmt::format("expected a finite load factor, found {}", a.load_factor()));
  if (a.modes() != 0) r.modes = static_cast<int>(std::min<uint32_t>(a.modes(), 1000));
  if (a.modes() > 1000) problem("modes", fmt::format("expected at most 1000 modes, found {}", a.modes()));

  // The rotor joint and the rotation.
  r.rotorJoint = a.rotor_joint();
  const cf::MbJoint* joint = nullptr;
  if (rotating && !r.rotorJoint.empty()) {
    joint = findJoint(c, r.rotorJoint);
    std::string known;
    for (const auto& j : c.joints()) known += (known.empty() ? "'" : ", '") + j.name() + "'";
    if (!joint) {
      problem("rotor_joint", fmt::format("expected the name of a joint of the model ({}), found '{}'",
                                         known.empty() ? "none" : known, r.rotorJoint));
    } else if (joint->type() != cf::MbJoint::REVOLUTE || !joint->has_driver()) {
      problem("rotor_joint", fmt::format("expected a REVOLUTE joint with a driver (the analysis sets the driver's rate "
                                         "to the rotor speed), found '{}' of type {}{}",
                                         r.rotorJoint, cf::MbJoint::Type_Name(joint->type()),
                                         joint->has_driver() ? "" : " without a driver"));
      joint = nullptr;
    } else if (!joint->driver().actuator().empty()) {
      problem("rotor_joint", fmt::format("expected a time-function driver on joint '{}' (the analysis sets its rate), "
                                         "found the actuator '{}'",
                                         r.rotorJoint, joint->driver().actuator()));
      joint = nullptr;
    } else if (const auto& f = joint->driver().function(); f.amplitude() != 0.0 || f.step() != 0.0) {
      problem("rotor_joint", fmt::format("expected a constant-rate driver on joint '{}' (amplitude 0, step 0: a steady "
                                         "rotation), found amplitude {} rad and step {} rad",
                                         r.rotorJoint, f.amplitude(), f.step()));
      joint = nullptr;
    }
  } else if (r.kind == A::FAN_PLOT) {
    problem("rotor_joint", "expected the driven REVOLUTE joint that spins the rotor (FAN_PLOT sets its rate at every "
                           "speed), found none");
  }
  r.speed = a.speed();
  if (!std::isfinite(r.speed)) problem("speed", fmt::format("expected a finite rotor speed in rad/s, found {}", r.speed));
  if (r.speed == 0.0 && joint && r.kind != A::FAN_PLOT) r.speed = joint->driver().function().rate();
  if ((r.kind == A::STEADY_ROTATION || (modal && r.about == A::STEADY_ROTATION_EQUILIBRIUM)) && r.speed == 0.0)
    problem("speed", fmt::format("expected a non-zero rotor speed in rad/s ({}), found 0 (for a structure at rest use "
                                 "STATIC or MODAL about STATIC_EQUILIBRIUM)",
                                 joint ? "the rotor joint's driver rate is 0 too" : "no rotor_joint gives one"));
  const Vec3 given = vec(a.axis());
  if (rotating) {
    const bool grounded = joint && joint->node_a().empty();
    const Vec3 jointAxis = grounded ? vec(joint->axis()) : Vec3::Zero();
    if (given.norm() > 0.0) {
      r.axis = given.normalized();
      if (grounded && jointAxis.norm() > 0.0 && r.axis.cross(jointAxis.normalized()).norm() > 1e-9)
        problem("axis", fmt::format("expected the rotor joint '{}''s axis {} (the joint turns the rotor about it), found {}",
                                    r.rotorJoint, text(jointAxis.normalized()), text(given)));
    } else if (grounded && jointAxis.norm() > 0.0) {
      r.axis = jointAxis.normalized();
    } else if (r.speed != 0.0 || r.kind == A::FAN_PLOT) {
      problem("axis", fmt::format("expected the rotation axis (model frame), found (0, 0, 0) and {}",
                                  joint ? "a rotor joint not on the ground to take it from" : "no rotor_joint"));
    }
    // The steady rotation turns about the origin: a grounded rotor joint must sit on that axis.
    if (grounded && r.axis.norm() > 0.0) {
      for (const auto& n : c.nodes())
        if (n.name() == joint->node_b()) {
          const Vec3 x = vec(n.position());
          if (x.cross(r.axis).norm() > 1e-9 * std::max(1.0, x.norm()))
            problem("rotor_joint", fmt::format("expected the rotor joint's node '{}' on the rotation axis through the "
                                               "origin (the steady rotation turns about the origin), found it at {}",
                                               n.name(), text(x)));
        }
    }
  }

  if (r.kind == A::FAN_PLOT) {
    r.speedMin = a.speed_min();
    r.speedMax = a.speed_max();
    r.speedCount = static_cast<int>(std::min<uint32_t>(a.speed_count(), 100000));
    if (!(r.speedMin >= 0.0) || !std::isfinite(r.speedMin))
      problem("speed_min", fmt::format("expected a first speed >= 0 rad/s, found {}", r.speedMin));
    if (!(r.speedMax > r.speedMin) || !std::isfinite(r.speedMax))
      problem("speed_max", fmt::format("expected a last speed > speed_min ({} rad/s), found {} rad/s", r.speedMin, r.speedMax));
    if (a.speed_count() < 2 || a.speed_count() > 1000)
      problem("speed_count", fmt::format("expected 2..1000 speeds, found {}", a.speed_count()));
  }
  if (r.kind == A::FLOQUET) {
    r.period = a.period();
    if (!(r.period >= 0.0) || !std::isfinite(r.period))
      problem("period", fmt::format("expected a period >= 0 s (0: one revolution), found {}", r.period));
    else if (r.period == 0.0 && r.speed != 0.0)
      r.period = 2.0 * std::numbers::pi / std::abs(r.speed);
    else if (r.period == 0.0)
      problem("period", "expected a period > 0 s, or a rotor speed (one revolution), found 0 and no speed");
    if (a.steps_per_period() != 0) r.stepsPerPeriod = static_cast<int>(std::min<uint32_t>(a.steps_per_period(), 1u << 20));
    if (a.steps_per_period() != 0 && (a.steps_per_period() < 8 || a.steps_per_period() > 100000))
      problem("steps_per_period", fmt::format("expected 8..100000 steps per period (0: 100), found {}", a.steps_per_period()));
    if (a.eigenvalues() != 0) r.eigenvalues = static_cast<int>(std::min<uint32_t>(a.eigenvalues(), 1000));
    if (a.eigenvalues() > 1000) problem("eigenvalues", fmt::format("expected at most 1000 eigenvalues, found {}", a.eigenvalues()));
    r.krylov = a.krylov_dimension() != 0 ? static_cast<int>(std::min<uint32_t>(a.krylov_dimension(), 1000)) : 2 * r.eigenvalues;
    if (a.krylov_dimension() != 0 && (a.krylov_dimension() < static_cast<uint32_t>(r.eigenvalues) || a.krylov_dimension() > 1000))
      problem("krylov_dimension", fmt::format("expected a Krylov dimension from eigenvalues ({}) to 1000 (0: twice the "
                                              "eigenvalues), found {}",
                                              r.eigenvalues, a.krylov_dimension()));
    if (a.perturbation() != 0.0) r.perturbation = a.perturbation();
    if (!(a.perturbation() >= 0.0 && a.perturbation() < 1e-2))
      problem("perturbation", fmt::format("expected a perturbation in [0, 0.01) m or rad (0: 1e-6; the perturbed "
                                          "integrations must stay linear), found {}",
                                          a.perturbation()));
  }
  if (r.kind == A::BUCKLING) {
    if (a.buckling_max_load_factor() != 0.0) r.bucklingMax = a.buckling_max_load_factor();
    if (!(a.buckling_max_load_factor() >= 0.0) || !std::isfinite(a.buckling_max_load_factor()))
      problem("buckling_max_load_factor",
              fmt::format("expected a load factor > 0 (0: 10) at which the structure is unstable, found {}",
                          a.buckling_max_load_factor()));
    if (c.loads_size() == 0)
      problem("kind", "expected constant loads (multibody.loads) for BUCKLING: the critical factor multiplies them, "
                      "found none");
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Output helpers.

class Output {
 public:
  explicit Output(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::ofstream open(const std::string& name) {
    std::ofstream f(dir_ / name);
    if (!f) throw AnalysisError(fmt::format("cannot write {}", (dir_ / name).string()));
    f.precision(12);
    report.files.push_back(name);
    return f;
  }
  AnalysisReport report;

 private:
  std::filesystem::path dir_;
};

std::string perRev(double frequencyRadS, double speed) {
  return speed != 0.0 ? fmt::format("{:.12g}", frequencyRadS / std::abs(speed)) : std::string();
}

// Free DOF index -> (node, local DOF).
std::vector<std::pair<int, int>> dofOwners(const structure::StructuralModel& m) {
  std::vector<std::pair<int, int>> owners(static_cast<std::size_t>(m.freeDofCount()), {-1, -1});
  for (int n = 0; n < m.nodeCount(); ++n)
    for (int k = 0; k < 6; ++k)
      if (const int d = m.dof(n, k); d >= 0 && d < m.freeDofCount()) owners[static_cast<std::size_t>(d)] = {n, k};
  return owners;
}

// Node positions and rotations (model frame): x, x - x0, and the rotation vector log(R R0^T).
void writeNodes(Output& out, const MultibodyModel& built, const std::string& name) {
  const auto& m = *built.model;
  std::ofstream f = out.open(name);
  f << "node,x_m,y_m,z_m,ux_m,uy_m,uz_m,rx_rad,ry_rad,rz_rad\n";
  for (int n = 0; n < m.nodeCount(); ++n) {
    const auto& s = m.state()[static_cast<std::size_t>(n)];
    const auto& s0 = m.referenceState()[static_cast<std::size_t>(n)];
    const Vec3 u = s.position - s0.position;
    const Vec3 r = structure::logMap(s.rotation * s0.rotation.transpose());
    f << built.node_names[static_cast<std::size_t>(n)] << ',' << s.position.x() << ',' << s.position.y() << ','
      << s.position.z() << ',' << u.x() << ',' << u.y() << ',' << u.z() << ',' << r.x() << ',' << r.y() << ',' << r.z()
      << '\n';
  }
}

// The force and moment (about node_b) each joint applies to its node_b, model frame.
void writeJointReactions(Output& out, const MultibodyModel& built, const std::string& name) {
  std::ofstream f = out.open(name);
  f << "joint,type,fx_N,fy_N,fz_N,mx_N_m,my_N_m,mz_N_m\n";
  for (const auto& j : built.joints) {
    const structure::Vec6 w = built.model->jointForceOnB(j.id);
    f << j.name << ',' << cf::MbJoint::Type_Name(j.type);
    for (int k = 0; k < 6; ++k) f << ',' << w(k);
    f << '\n';
  }
}

// One complex shape over the free DOFs, per node (prescribed DOFs 0).
void writeShape(Output& out, const MultibodyModel& built, const Eigen::VectorXcd& shape, const std::string& name) {
  const auto& m = *built.model;
  std::ofstream f = out.open(name);
  f << "node";
  for (const char* d : kDofNames) f << ',' << d << "_re," << d << "_im";
  f << "  # m for u, rad for r; largest component 1\n";
  for (int n = 0; n < m.nodeCount(); ++n) {
    f << built.node_names[static_cast<std::size_t>(n)];
    for (int k = 0; k < 6; ++k) {
      const int d = m.dof(n, k);
      const std::complex<double> c = d >= 0 && d < shape.size() ? shape(d) : std::complex<double>();
      f << ',' << c.real() << ',' << c.imag();
    }
    f << '\n';
  }
}

// Dominant DOF and the share of each DOF kind in |shape|^2 (metres and radians as the solver's
// coordinates are: with lengths of order 1 m they compare).
struct Participation {
  std::string node, dof;
  double share[6] = {0, 0, 0, 0, 0, 0};
};
Participation participation(const MultibodyModel& built, const std::vector<std::pair<int, int>>& owners,
                            const Eigen::VectorXcd& shape) {
  Participation p;
  const double total = shape.squaredNorm();
  Eigen::Index big = 0;
  if (shape.size() == 0 || !(total > 0.0)) return p;
  shape.cwiseAbs().maxCoeff(&big);
  for (Eigen::Index i = 0; i < shape.size() && i < static_cast<Eigen::Index>(owners.size()); ++i)
    if (owners[static_cast<std::size_t>(i)].second >= 0) p.share[owners[static_cast<std::size_t>(i)].second] += std::norm(shape(i)) / total;
  if (big < static_cast<Eigen::Index>(owners.size()) && owners[static_cast<std::size_t>(big)].first >= 0) {
    p.node = built.node_names[static_cast<std::size_t>(owners[static_cast<std::size_t>(big)].first)];
    p.dof = kDofNames[owners[static_cast<std::size_t>(big)].second];
  }
  return p;
}

// The model of the block, with the rotor joint's driver at `speed` (value + speed t) and the
// constant loads applied.
MultibodyModel buildAt(const cf::Multibody& config, const Resolved& r, double speed) {
  cf::Multibody c = config;
  if (!r.rotorJoint.empty())
    for (auto& j : *c.mutable_joints())
      if (j.name() == r.rotorJoint) j.mutable_driver()->mutable_function()->set_rate(speed);
  MultibodyModel built = buildMultibody(c);
  built.model->clearLoads();
  for (const auto& l : built.loads) built.model->addPointLoad(l);
  return built;
}

void staticEquilibrium(MultibodyModel& built, const Resolved& r, std::string& summary) {
  structure::StaticSolverOptions so;
  so.loadSteps = r.loadSteps;
  structure::StaticSolver solver(*built.model, so);
  const structure::StaticResult res = solver.solve(r.loadFactor);
  if (!res.converged)
    throw AnalysisError(fmt::format("static equilibrium at load factor {}: not converged (last converged factor {}): {}",
                                    r.loadFactor, res.loadFactor, res.failure));
  summary += fmt::format("static equilibrium: load factor {}, {} load steps, {} Newton iterations, {} step cuts\n",
                         r.loadFactor, res.steps.size(), res.totalIterations, res.stepCuts);
}

void steadyRotation(MultibodyModel& built, double speed, const Vec3& axis, std::string& summary) {
  structure::SteadyRotationOptions so;
  so.angularVelocity = speed * axis;
  structure::SteadyRotationResult res;
  try {
    res = structure::solveSteadyRotation(*built.model, so);
  } catch (const std::invalid_argument& e) {
    throw AnalysisError(fmt::format("steady rotation at {} rad/s: {}", speed, e.what()));
  }
  if (!res.converged) throw AnalysisError(fmt::format("steady rotation at {} rad/s: not converged: {}", speed, res.failure));
  summary += fmt::format("steady rotation: {} rad/s ({:.6g} rpm) about {}, {} Newton iterations, scaled residual {:.2e}\n",
                         speed, speed * 30.0 / std::numbers::pi, text(axis), res.iterations, res.scaledResidual);
}

// The node with the largest displacement, for the summary.
std::string largestDisplacement(const MultibodyModel& built) {
  const auto& m = *built.model;
  double best = -1.0;
  int at = 0;
  for (int n = 0; n < m.nodeCount(); ++n) {
    const double d = (m.state()[static_cast<std::size_t>(n)].position - m.referenceState()[static_cast<std::size_t>(n)].position).norm();
    if (d > best) best = d, at = n;
  }
  const Vec3 u = m.state()[static_cast<std::size_t>(at)].position - m.referenceState()[static_cast<std::size_t>(at)].position;
  return fmt::format("largest displacement: node '{}' by {:.6g} m {}\n", built.node_names[static_cast<std::size_t>(at)],
                     best, text(u));
}

void writeModes(Output& out, const MultibodyModel& built, const structure::ComplexModalResult& modal, int count,
                double speed) {
  const auto owners = dofOwners(*built.model);
  std::vector<const structure::ComplexMode*> modes;
  int rigid = 0;
  for (const auto& m : modal.modes) {
    if (m.naturalFrequency < kRigidBodyFrequency) {
      ++rigid;
      continue;
    }
    if (static_cast<int>(modes.size()) < count) modes.push_back(&m);
  }
  std::ofstream f = out.open("modes.csv");
  f << "mode,frequency_hz,frequency_per_rev,natural_frequency_hz,damping_ratio,real_1_s,imag_rad_s,dominant_node,"
       "dominant_dof,share_ux,share_uy,share_uz,share_rx,share_ry,share_rz\n";
  std::string& s = out.report.summary;
  s += fmt::format("{} independent coordinates ({} constraint equations eliminated), equilibrium residual {:.2e}{}\n",
                   modal.coordinates, modal.constraintRank, modal.equilibriumResidual,
                   modal.equilibriumResidual > 1e-6 ? " (NOT an equilibrium: the modes are of a non-stationary state)" : "");
  if (rigid > 0) s += fmt::format("{} rigid-body (zero) modes not listed\n", rigid);
  s += fmt::format("{:>5} {:>14} {:>10} {:>12}  {}\n", "mode", "frequency_Hz", "per_rev", "damping", "dominant");
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const auto& m = *modes[i];
    const Participation p = participation(built, owners, m.shape);
    const double hz = m.frequency / (2.0 * std::numbers::pi);
    f << i + 1 << ',' << hz << ',' << perRev(m.frequency, speed) << ',' << m.naturalFrequency / (2.0 * std::numbers::pi)
      << ',' << m.dampingRatio << ',' << m.eigenvalue.real() << ',' << m.eigenvalue.imag() << ',' << p.node << ',' << p.dof;
    for (double share : p.share) f << ',' << share;
    f << '\n';
    writeShape(out, built, m.shape, fmt::format("mode_{:03d}.csv", i + 1));
    s += fmt::format("{:>5} {:>14.8g} {:>10} {:>12.4e}  {} {}\n", i + 1, hz, perRev(m.frequency, speed), m.dampingRatio,
                     p.node, p.dof);
  }
  if (static_cast<int>(modes.size()) < count)
    s += fmt::format("(the model has only {} non-zero modes; {} asked)\n", modes.size(), count);
}

void runModal(const cf::Multibody& config, const Resolved& r, Output& out) {
  MultibodyModel built = buildAt(config, r, r.speed);
  structure::LinearizationOptions lo;
  double speed = 0.0;
  switch (r.about) {
    case A::STATIC_EQUILIBRIUM:
      staticEquilibrium(built, r, out.report.summary);
      lo.loadFactor = r.loadFactor;
      break;
    case A::STEADY_ROTATION_EQUILIBRIUM:
      steadyRotation(built, r.speed, r.axis, out.report.summary);
      lo.frameAngularVelocity = r.speed * r.axis;
      speed = r.speed;
      out.report.summary += "modes in the frame turning with the rotor (Coriolis included)\n";
      break;
    default:
      out.report.summary += "modes about the reference configuration at rest, loads at factor 1\n";
      break;
  }
  structure::ComplexModalResult modal;
  try {
    modal = structure::complexModalAnalysis(*built.model, lo);
  } catch (const std::exception& e) {
    throw AnalysisError(fmt::format("modal analysis: {}", e.what()));
  }
  writeModes(out, built, modal, r.modes, speed);
}

void runFanPlot(const cf::Multibody& config, const Resolved& r, Output& out) {
  structure::FanPlotOptions fo;
  for (int i = 0; i < r.speedCount; ++i)
    fo.speeds.push_back(r.speedMin + (r.speedMax - r.speedMin) * i / (r.speedCount - 1));
  fo.axis = r.axis;
  fo.trackedModes = r.modes;
  fo.minimumFrequency = kRigidBodyFrequency;
  const auto build = [&](double speed) { return std::move(*buildAt(config, r, speed).model); };
  structure::FanPlot plot;
  try {
    plot = structure::fanPlot(build, fo);
  } catch (const std::exception& e) {
    throw AnalysisError(fmt::format("fan plot: {}", e.what()));
  }
  {
    std::ofstream f = out.open("fan_plot.csv");  // the format scripts/plot_fan.py reads
    structure::writeFanPlotCsv(plot, f);
  }
  std::ofstream f = out.open("fan_plot_hz.csv");
  f << "speed_rad_s,speed_rpm,mode,frequency_hz,frequency_per_rev,damping_ratio,mac\n";
  std::string& s = out.report.summary;
  s += fmt::format("fan plot: {} speeds from {} to {} rad/s about {}, {} modes tracked by MAC (rotating frame)\n",
                   r.speedCount, r.speedMin, r.speedMax, text(r.axis), r.modes);
  s += fmt::format("{:>12}", "speed_rad_s");
  for (int k = 0; k < r.modes; ++k) s += fmt::format(" {:>12}", fmt::format("mode{}_Hz", k));
  double last = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : plot.points) {
    f << p.speed << ',' << p.speed * 30.0 / std::numbers::pi << ',' << p.mode << ','
      << p.modal.frequency / (2.0 * std::numbers::pi) << ',' << perRev(p.modal.frequency, p.speed) << ','
      << p.modal.dampingRatio << ',' << p.mac << '\n';
    if (p.speed != last) s += fmt::format("\n{:>12.6g}", p.speed);
    last = p.speed;
    s += fmt::format(" {:>12.6g}", p.modal.frequency / (2.0 * std::numbers::pi));
  }
  s += "\n";
  if (!plot.converged) throw AnalysisError(fmt::format("fan plot stopped: {} (the points before it are written)", plot.failure));
}

void runFloquet(const cf::Multibody& config, const Resolved& r, Output& out) {
  MultibodyModel built = buildAt(config, r, r.speed);
  std::string& s = out.report.summary;
  if (r.speed != 0.0) {
    steadyRotation(built, r.speed, r.axis, s);
  } else {
    Resolved st = r;
    st.loadFactor = 1.0;
    staticEquilibrium(built, st, s);
  }
  structure::FloquetOptions fo;
  fo.period = r.period;
  fo.stepsPerPeriod = r.stepsPerPeriod;
  fo.krylovDimension = r.krylov;
  fo.perturbation = r.perturbation;
  if (config.solver().rho_inf() > 0.0) fo.dynamics.rhoInf = config.solver().rho_inf();
  structure::FloquetResult res;
  try {
    res = structure::implicitFloquet(*built.model, fo);
  } catch (const std::exception& e) {
    throw AnalysisError(fmt::format("Floquet analysis: {}", e.what()));
  }
  if (!res.converged) throw AnalysisError(fmt::format("Floquet analysis: {}", res.failure));
  std::ofstream f = out.open("floquet.csv");
  f << "index,multiplier_real,multiplier_imag,modulus,exponent_real_1_s,exponent_imag_rad_s,frequency_hz,"
       "frequency_per_rev,damping_ratio,residual\n";
  s += fmt::format("implicit Floquet: period {:.8g} s, {} steps, rho_inf {}, {} free coordinates, {} integrations, "
                   "reference periodicity error {:.2e}\n",
                   r.period, r.stepsPerPeriod, fo.dynamics.rhoInf, res.coordinates, res.integrations, res.periodicityError);
  s += fmt::format("spectral radius {:.8g} ({})\n", res.spectralRadius, res.spectralRadius > 1.0 ? "UNSTABLE" : "stable");
  s += fmt::format("{:>5} {:>24} {:>12} {:>14} {:>12} {:>10}\n", "index", "multiplier", "modulus", "frequency_Hz",
                   "damping", "residual");
  const int count = std::min<int>(r.eigenvalues, static_cast<int>(res.multipliers.size()));
  for (int i = 0; i < count; ++i) {
    const auto& mu = res.multipliers[static_cast<std::size_t>(i)];
    const double w = std::abs(mu.exponent.imag());
    const double zeta = std::abs(mu.exponent) > 0.0 ? -mu.exponent.real() / std::abs(mu.exponent) : 0.0;
    f << i + 1 << ',' << mu.multiplier.real() << ',' << mu.multiplier.imag() << ',' << std::abs(mu.multiplier) << ','
      << mu.exponent.real() << ',' << mu.exponent.imag() << ',' << w / (2.0 * std::numbers::pi) << ','
      << perRev(w, r.speed) << ',' << zeta << ',' << mu.residual << '\n';
    writeShape(out, built, mu.shape, fmt::format("floquet_shape_{:03d}.csv", i + 1));
    s += fmt::format("{:>5} {:>24} {:>12.8g} {:>14.8g} {:>12.4e} {:>10.2e}\n", i + 1,
                     fmt::format("{:.6f}{:+.6f}i", mu.multiplier.real(), mu.multiplier.imag()), std::abs(mu.multiplier),
                     w / (2.0 * std::numbers::pi), zeta, mu.residual);
  }
  s += "(frequency and damping ratio from the principal branch of log(mu)/T: frequencies are defined modulo 1/T; "
       "exponent_real_1_s, the decay rate, is not)\n";
}

void runBuckling(const cf::Multibody& config, const Resolved& r, Output& out) {
  MultibodyModel built = buildAt(config, r, 0.0);
  structure::BucklingOptions bo;
  bo.upperLoadFactor = r.bucklingMax;
  bo.staticSolver.loadSteps = r.loadSteps;
  structure::BucklingResult res;
  try {
    res = structure::bucklingLoadFactor(*built.model, bo);
  } catch (const std::exception& e) {
    throw AnalysisError(fmt::format("buckling: {}", e.what()));
  }
  if (!res.converged) throw AnalysisError(fmt::format("buckling: {}", res.failure));
  {
    std::ofstream f = out.open("buckling.csv");
    f << "critical_load_factor,evaluations\n" << res.loadFactor << ',' << res.evaluations << '\n';
  }
  Eigen::VectorXcd shape = res.mode.cast<std::complex<double>>();
  Eigen::Index big = 0;
  if (shape.size() > 0) {
    shape.cwiseAbs().maxCoeff(&big);
    shape /= shape(big);
  }
  writeShape(out, built, shape, "buckling_mode.csv");
  out.report.summary += fmt::format("critical load factor {:.8g} of the constant loads ({} static solutions and "
                                    "eigenproblems)\n",
                                    res.loadFactor, res.evaluations);
}

}  // namespace

std::vector<MultibodyProblem> checkAnalysis(const cf::Multibody& config) {
  std::vector<MultibodyProblem> problems;
  if (config.has_analysis()) resolve(config, &problems);
  return problems;
}

AnalysisReport runAnalysis(const cf::Multibody& config, const std::filesystem::path& output) {
  std::vector<MultibodyProblem> problems;
  if (!config.has_analysis())
    problems.push_back({"multibody.analysis", "expected an analysis block (kind STATIC, STEADY_ROTATION, MODAL, FAN_PLOT, "
                                              "FLOQUET or BUCKLING), found none"});
  const Resolved r = resolve(config, &problems);
  if (!problems.empty()) {
    std::string text;
    for (const auto& p : problems) text += fmt::format("{}{}: {}", text.empty() ? "" : "; ", p.field, p.message);
    throw std::invalid_argument(text);
  }
  std::error_code ec;
  std::filesystem::create_directories(output, ec);
  if (ec) throw AnalysisError(fmt::format("cannot create the output folder {}: {}", output.string(), ec.message()));
  Output out(output);
  out.report.summary = fmt::format("analysis {}\n", A::Kind_Name(r.kind));
  switch (r.kind) {
    case A::STATIC: {
      MultibodyModel built = buildAt(config, r, 0.0);
      staticEquilibrium(built, r, out.report.summary);
      writeNodes(out, built, "nodes.csv");
      writeJointReactions(out, built, "joint_reactions.csv");
      out.report.summary += largestDisplacement(built);
      break;
    }
    case A::STEADY_ROTATION: {
      MultibodyModel built = buildAt(config, r, r.speed);
      steadyRotation(built, r.speed, r.axis, out.report.summary);
      writeNodes(out, built, "nodes.csv");
      writeJointReactions(out, built, "joint_reactions.csv");
      out.report.summary += largestDisplacement(built) + "(displacements in the inertial frame at t = 0)\n";
      break;
    }
    case A::MODAL: runModal(config, r, out); break;
    case A::FAN_PLOT: runFanPlot(config, r, out); break;
    case A::FLOQUET: runFloquet(config, r, out); break;
    case A::BUCKLING: runBuckling(config, r, out); break;
    default: break;
  }
  return out.report;
}

}  // namespace swashplate::adapters
