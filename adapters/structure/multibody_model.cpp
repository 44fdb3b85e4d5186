#include "adapters/structure/multibody_model.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

namespace swashplate::adapters {

namespace {

using structure::Mat3;
using structure::Mat6;
using structure::Vec3;
namespace cf = casefile;

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 vec(const cf::Vec3& v) { return {v.x(), v.y(), v.z()}; }

std::string idx(const std::string& path, int i) { return fmt::format("{}[{}]", path, i); }

bool validName(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

Mat6 symmetricFromUpper(const google::protobuf::RepeatedField<double>& upper) {
  Mat6 m;
  int k = 0;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) {
      m(r, c) = upper.Get(k);
      m(c, r) = upper.Get(k);
      ++k;
    }
  return m;
}

const char* kAxisNames[6] = {"translation along x", "translation along y", "translation along z",
                             "rotation about x",    "rotation about y",    "rotation about z"};

// Coordinates of a case joint type (MbJoint), and their names for messages.
int coordinateCount(cf::MbJoint::Type type) {
  if (!cf::MbJoint::Type_IsValid(type) || type == cf::MbJoint::TYPE_UNSET) return 0;
  return structure::joints::coordinateCount(jointType(type));
}

std::string coordinateList(cf::MbJoint::Type type) {
  switch (type) {
    case cf::MbJoint::REVOLUTE: return "0: rotation about axis";
    case cf::MbJoint::UNIVERSAL: return "0: rotation about axis, 1: rotation about axis2";
    case cf::MbJoint::PRISMATIC: return "0: displacement along axis";
    case cf::MbJoint::CYLINDRICAL: return "0: rotation about axis, 1: displacement along axis";
    case cf::MbJoint::SCREW: return "0: rotation about axis, 1: displacement along axis (follows 0)";
    case cf::MbJoint::PLANAR: return "0: rotation about axis, 1: displacement along axis2, 2: normal to both";
    default: return "no coordinates";
  }
}

// Collects problems of one Multibody block.
class Checker {
 public:
  Checker(const cf::Multibody& c, const std::vector<std::string>& surfaces) : c_(c), surfaces_(surfaces) {}

  std::vector<MultibodyProblem> run() {
    nodes();
    sections();
    beams();
    bodies();
    joints();
    forceElements();
    loads();
    torques();
    solver();
    rotation();
    markers();
    sensors();
    return std::move(problems_);
  }

 private:
  void problem(std::string field, std::string message) {
    problems_.push_back({"multibody." + std::move(field), std::move(message)});
  }

  // Registers `name` in `table`; reports invalid and duplicate names.
  void name(std::map<std::string, int>& table, const std::string& path, const std::string& what,
            const std::string& value, int index) {
    if (!validName(value)) {
      problem(path + ".name", fmt::format("expected a {} name matching [A-Za-z0-9_-]+, found '{}'", what, value));
      return;
    }
    if (const auto [it, inserted] = table.emplace(value, index); !inserted)
      problem(path + ".name", fmt::format("expected unique {} names, found '{}' again (first: {})", what, value,
                                          idx(what + "s", it->second)));
  }

  // A reference by name to a table; empty allowed when `optional`.
  bool ref(const std::map<std::string, int>& table, const std::string& field, const std::string& what,
           const std::string& value, bool optional = false) {
    if (value.empty() && optional) return true;
    if (table.count(value)) return true;
    std::string known;
    for (const auto& [n, i] : table) known += (known.empty() ? "'" : ", '") + n + "'";
    if (table.size() > 12) known = fmt::format("{} defined", table.size());
    problem(field, fmt::format("expected the name of a {} of this model ({}), found '{}'", what,
                               known.empty() ? "none defined" : known, value));
    return false;
  }

  void frame(const cf::MbFrame& f, const std::string& path) {
    const bool axis_angle = f.has_axis() || f.angle_deg() != 0.0;
    const bool two_vectors = f.has_e1() || f.has_e2();
    if (axis_angle && two_vectors) {
      problem(path, "expected either axis + angle_deg or e1 + e2, found both");
      return;
    }
    if (axis_angle && f.angle_deg() != 0.0 && !(vec(f.axis()).norm() > 0.0))
      problem(path + ".axis", fmt::format("expected a non-zero rotation axis for angle_deg {}, found (0, 0, 0)",
                                          f.angle_deg()));
    if (two_vectors) {
      const Vec3 e1 = vec(f.e1()), e2 = vec(f.e2());
      if (!(e1.norm() > 0.0)) {
        problem(path + ".e1", "expected a non-zero first axis e1, found (0, 0, 0)");
      } else if (!(e1.normalized().cross(e2).norm() > 1e-9 * std::max(e2.norm(), 1e-300))) {
        problem(path + ".e2", fmt::format("expected e2 not parallel to e1 ({}, {}, {}), found ({}, {}, {})", e1.x(),
                                          e1.y(), e1.z(), e2.x(), e2.y(), e2.z()));
      }
    }
  }

  void nodes() {
    if (c_.nodes_size() == 0) problem("nodes", "expected at least one node, found none");
    for (int i = 0; i < c_.nodes_size(); ++i) {
      name(nodes_, idx("nodes", i), "node", c_.nodes(i).name(), i);
      frame(c_.nodes(i).frame(), idx("nodes", i) + ".frame");
    }
  }

  void positive(const std::string& field, double value, const std::string& unit) {
    if (std::isfinite(value) && value <= 0.0)
      problem(field, fmt::format("expected > 0 {}, found {}", unit, value));
  }

  void sections() {
    for (int i = 0; i < c_.sections_size(); ++i) {
      const cf::MbSection& s = c_.sections(i);
      const std::string at = idx("sections", i);
      name(sections_, at, "section", s.name(), i);
      const bool full = s.stiffness_upper_size() > 0 || s.mass_upper_size() > 0;
      if (full) {
        if (s.stiffness_upper_size() != 21) {
          problem(at + ".stiffness_upper", fmt::format("expected 21 entries (the upper triangle of the 6x6 "
                                                       "stiffness, row by row), found {}",
                                                       s.stiffness_upper_size()));
        } else {
          definite(at + ".stiffness_upper", "sectional stiffness", symmetricFromUpper(s.stiffness_upper()), true);
        }
        if (s.mass_upper_size() != 21) {
          problem(at + ".mass_upper", fmt::format("expected 21 entries (the upper triangle of the 6x6 sectional "
                                                  "mass, row by row), found {}",
                                                  s.mass_upper_size()));
        } else {
          const Mat6 m = symmetricFromUpper(s.mass_upper());
          if (std::isfinite(m(0, 0)) && m(0, 0) <= 0.0)
            problem(at + ".mass_upper", fmt::format("expected a positive mass per length (entry 1, M11), found {} kg/m",
                                                    m(0, 0)));
          else
            definite(at + ".mass_upper", "sectional mass", m, false);
        }
        continue;
      }
      positive(at + ".ea", s.ea(), "N (axial stiffness EA)");
      positive(at + ".ga2", s.ga2(), "N (shear stiffness GA2)");
      positive(at + ".ga3", s.ga3(), "N (shear stiffness GA3)");
      positive(at + ".gj", s.gj(), "N m^2 (torsional stiffness GJ)");
      positive(at + ".ei2", s.ei2(), "N m^2 (bending stiffness EI2)");
      positive(at + ".ei3", s.ei3(), "N m^2 (bending stiffness EI3)");
      positive(at + ".mass_per_length", s.mass_per_length(), "kg/m (mass per length)");
      if (s.i22() < 0.0) problem(at + ".i22", fmt::format("expected i22 >= 0 kg m, found {}", s.i22()));
      if (s.i33() < 0.0) problem(at + ".i33", fmt::format("expected i33 >= 0 kg m, found {}", s.i33()));
    }
  }

  // Symmetric matrix: positive definite (`strict`) or semi-definite, relative to its largest eigenvalue.
  void definite(const std::string& field, const std::string& what, const Mat6& m, bool strict) {
    if (!m.allFinite()) return;  // case validation reports non-finite numbers itself
    Eigen::SelfAdjointEigenSolver<Mat6> eig(m);
    const auto& ev = eig.eigenvalues();
    const double largest = ev.cwiseAbs().maxCoeff();
    const double smallest = ev.minCoeff();
    const bool bad = strict ? !(smallest > 1e-12 * largest) : smallest < -1e-12 * largest;
    if (bad || (strict && largest == 0.0))
      problem(field, fmt::format("expected a symmetric positive {}definite {}, found eigenvalues {:.6g} .. {:.6g}{}",
                                 strict ? "" : "semi-", what, smallest, ev.maxCoeff(),
                                 strict ? " (singular or indefinite)" : " (indefinite)"));
  }

  void beams() {
    for (int i = 0; i < c_.beams_size(); ++i) {
      const cf::MbBeam& b = c_.beams(i);
      const std::string at = idx("beams", i);
      name(beams_, at, "beam", b.name(), i);
      if (b.nodes_size() != 2 && b.nodes_size() != 3) {
        problem(at + ".nodes", fmt::format("expected 2 or 3 node names, found {}", b.nodes_size()));
      }
      bool ok = true;
      for (int k = 0; k < b.nodes_size(); ++k) ok = ref(nodes_, idx(at + ".nodes", k), "node", b.nodes(k)) && ok;
      if (ok && b.nodes_size() >= 2) {
        const std::set<std::string> distinct(b.nodes().begin(), b.nodes().end());
        if (static_cast<int>(distinct.size()) != b.nodes_size())
          problem(at + ".nodes", "expected distinct nodes, found a node twice");
        const Vec3 p0 = vec(c_.nodes(nodes_.at(b.nodes(0))).position());
        const Vec3 p1 = vec(c_.nodes(nodes_.at(b.nodes(b.nodes_size() - 1))).position());
        if (!((p1 - p0).norm() > 0.0)) problem(at + ".nodes", "expected a beam of non-zero length, its end nodes coincide");
      }
      ref(sections_, at + ".section", "section", b.section());
    }
  }

  void bodies() {
    for (int i = 0; i < c_.bodies_size(); ++i) {
      const cf::MbRigidBody& b = c_.bodies(i);
      const std::string at = idx("bodies", i);
      ref(nodes_, at + ".node", "node", b.node());
      positive(at + ".mass", b.mass(), "kg (rigid body mass)");
      const Vec3 d = vec(b.inertia_diagonal()), o = vec(b.inertia_products());
      Mat3 j;
      j << d.x(), o.x(), o.y(), o.x(), d.y(), o.z(), o.y(), o.z(), d.z();
      if (j.allFinite()) {
        Eigen::SelfAdjointEigenSolver<Mat3> eig(j);
        if (eig.eigenvalues().minCoeff() < -1e-12 * std::max(eig.eigenvalues().cwiseAbs().maxCoeff(), 1e-300))
          problem(at + ".inertia_diagonal", fmt::format("expected a positive semi-definite inertia tensor, found "
                                                        "eigenvalues {:.6g} .. {:.6g} kg m^2",
                                                        eig.eigenvalues().minCoeff(), eig.eigenvalues().maxCoeff()));
      }
    }
  }

  void actuatorName(const std::string& field, const std::string& value) {
    const auto dot = value.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == value.size())
      problem(field, fmt::format("expected an actuator channel 'participant.channel', found '{}'", value));
  }

  // The time function or actuator of a driver.
  void driver(const cf::MbDriver& d, const std::string& at) {
    if (!d.actuator().empty()) actuatorName(at + ".actuator", d.actuator());
    if (d.function().frequency() < 0.0)
      problem(at + ".function.frequency", fmt::format("expected >= 0 Hz, found {}", d.function().frequency()));
    if (d.function().step() != 0.0 && !(d.function().step_duration() > 0.0))
      problem(at + ".function.step_duration", fmt::format("expected > 0 s with a step of {}, found {}",
                                                          d.function().step(), d.function().step_duration()));
  }

  void joints() {
    for (int i = 0; i < c_.joints_size(); ++i) {
      const cf::MbJoint& j = c_.joints(i);
      const std::string at = idx("joints", i);
      name(joints_, at, "joint", j.name(), i);
      const bool typed = j.type() != cf::MbJoint::TYPE_UNSET && cf::MbJoint::Type_IsValid(j.type());
      if (!typed)
        problem(at + ".type", "expected type CLAMP, SPHERICAL, REVOLUTE, UNIVERSAL, PRISMATIC, CYLINDRICAL, SCREW or "
                              "PLANAR, found none");
      ref(nodes_, at + ".node_a", "node (or empty for the ground)", j.node_a(), true);
      if (j.node_b().empty())
        problem(at + ".node_b", "expected a node name (node_b is required; node_a may be the ground), found ''");
      else
        ref(nodes_, at + ".node_b", "node", j.node_b());
      if (!j.node_b().empty() && j.node_a() == j.node_b())
        problem(at + ".node_b", fmt::format("expected two different nodes, found '{}' on both sides", j.node_b()));
      if (!typed) continue;
      const std::string type = cf::MbJoint::Type_Name(j.type());
      const int count = coordinateCount(j.type());
      const bool library = structure::joints::isLibraryType(jointType(j.type()));
      const Vec3 axis = vec(j.axis()), axis2 = vec(j.axis2());
      if (count > 0 && !(axis.norm() > 0.0))
        problem(at + ".axis", fmt::format("expected a non-zero {} axis, found (0, 0, 0)", type));
      if (!library && axis2.norm() > 0.0)
        problem(at + ".axis2", fmt::format("expected axis2 on UNIVERSAL, PRISMATIC, CYLINDRICAL, SCREW or PLANAR "
                                           "joints only, found it on a {} joint",
                                           type));
      if (j.type() == cf::MbJoint::UNIVERSAL && axis.norm() > 0.0) {
        if (!(axis2.norm() > 0.0))
          problem(at + ".axis2", "expected the cross-pin axis of the UNIVERSAL joint (normal to axis), found (0, 0, 0)");
        else if (std::abs(axis.normalized().dot(axis2.normalized())) > 1e-9)
          problem(at + ".axis2", fmt::format("expected the cross pin normal to axis, found an angle of {:.6g} deg "
                                             "between them",
                                             std::acos(std::clamp(axis.normalized().dot(axis2.normalized()), -1.0, 1.0)) /
                                                 kDeg));
      }
      if (j.type() == cf::MbJoint::SCREW && !(j.pitch() != 0.0))
        problem(at + ".pitch", "expected a non-zero screw pitch (m of advance per rad of rotation), found 0");
      if (j.type() != cf::MbJoint::SCREW && j.pitch() != 0.0)
        problem(at + ".pitch", fmt::format("expected a pitch on a SCREW joint only, found {} on a {} joint", j.pitch(), type));
      std::vector<int> driven;
      if (j.has_driver()) {
        if (count == 0) problem(at + ".driver", fmt::format("expected no driver: a {} joint has no free coordinate", type));
        if (j.driver().coordinate() != 0)
          problem(at + ".driver.coordinate", fmt::format("expected 0 (driver drives coordinate 0; use drivers for "
                                                         "others), found {}",
                                                         j.driver().coordinate()));
        driver(j.driver(), at + ".driver");
        driven.push_back(0);
      }
      for (int k = 0; k < j.drivers_size(); ++k) {
        const cf::MbDriver& d = j.drivers(k);
        const std::string dk = idx(at + ".drivers", k);
        if (j.type() == cf::MbJoint::REVOLUTE) {
          problem(dk, "expected the REVOLUTE joint's driver in `driver`, found it in `drivers`");
          continue;
        }
        const int c = static_cast<int>(d.coordinate());
        if (c >= count) {
          problem(dk + ".coordinate", fmt::format("expected a coordinate of the {} joint ({}), found {}", type,
                                                  coordinateList(j.type()), c));
        } else if (j.type() == cf::MbJoint::SCREW && c == 1) {
          problem(dk + ".coordinate", "expected coordinate 0: the SCREW's displacement (coordinate 1) follows its "
                                      "rotation and cannot be driven");
        } else if (std::find(driven.begin(), driven.end(), c) != driven.end()) {
          problem(dk + ".coordinate", fmt::format("expected each coordinate driven once, found coordinate {} again", c));
        }
        driven.push_back(c);
        driver(d, dk);
      }
      driven_[j.name()] = driven;
    }
  }

  // A reference to coordinate `coordinate` of joint `joint`; true when both exist.
  bool jointCoordinate(const std::string& at, const std::string& joint, unsigned coordinate) {
    if (!ref(joints_, at + ".joint", "joint", joint)) return false;
    const cf::MbJoint& j = c_.joints(joints_.at(joint));
    if (!cf::MbJoint::Type_IsValid(j.type()) || j.type() == cf::MbJoint::TYPE_UNSET) return false;
    if (static_cast<int>(coordinate) < coordinateCount(j.type())) return true;
    problem(at + ".coordinate", fmt::format("expected a coordinate of joint '{}' ({}: {}), found {}", joint,
                                            cf::MbJoint::Type_Name(j.type()), coordinateList(j.type()), coordinate));
    return false;
  }

  void nonNegative(const std::string& field, double value, const std::string& unit) {
    if (std::isfinite(value) && value < 0.0) problem(field, fmt::format("expected >= 0 {}, found {}", unit, value));
  }

  // "rad" or "m" for a joint coordinate that exists.
  std::string unit(const std::string& joint, unsigned coordinate, const char* angle, const char* length) {
    const cf::MbJoint& j = c_.joints(joints_.at(joint));
    return structure::joints::coordinateIsAngle(jointType(j.type()), static_cast<int>(coordinate)) ? angle : length;
  }

  void forceElements() {
    for (int i = 0; i < c_.joint_springs_size(); ++i) {
      const cf::MbJointSpring& e = c_.joint_springs(i);
      const std::string at = idx("joint_springs", i);
      if (!jointCoordinate(at, e.joint(), e.coordinate())) continue;
      nonNegative(at + ".stiffness", e.stiffness(), unit(e.joint(), e.coordinate(), "N m/rad", "N/m"));
      nonNegative(at + ".damping", e.damping(), unit(e.joint(), e.coordinate(), "N m s/rad", "N s/m"));
    }
    for (int i = 0; i < c_.joint_stops_size(); ++i) {
      const cf::MbJointStop& e = c_.joint_stops(i);
      const std::string at = idx("joint_stops", i);
      if (!jointCoordinate(at, e.joint(), e.coordinate())) continue;
      const std::string u = unit(e.joint(), e.coordinate(), "rad", "m");
      if (!e.has_lower() && !e.has_upper())
        problem(at, "expected a lower or an upper stop (or both), found neither");
      if (e.has_lower() && e.has_upper() && !(e.lower() < e.upper()))
        problem(at + ".upper", fmt::format("expected the stops in order, lower < upper, found lower {} {} and upper {} {}",
                                           e.lower(), u, e.upper(), u));
      positive(at + ".stiffness", e.stiffness(), unit(e.joint(), e.coordinate(), "N m/rad", "N/m") + " (contact stiffness)");
      nonNegative(at + ".dissipation", e.dissipation(), unit(e.joint(), e.coordinate(), "s/rad", "s/m"));
      if (e.restitution() < 0.0 || e.restitution() > 1.0)
        problem(at + ".restitution", fmt::format("expected a coefficient of restitution in (0, 1] (0: use dissipation), "
                                                 "found {}",
                                                 e.restitution()));
      if (e.restitution() > 0.0 && e.dissipation() != 0.0)
        problem(at + ".dissipation", "expected either dissipation or restitution, found both");
      if (e.restitution() > 0.0) positive(at + ".impact_rate", e.impact_rate(), u + "/s (the impact speed of restitution)");
      if (e.restitution() > 0.0 && e.impact_rate() == 0.0)
        problem(at + ".impact_rate", fmt::format("expected > 0 {}/s with restitution {}, found 0", u, e.restitution()));
    }
    for (int i = 0; i < c_.springs_size(); ++i) {
      const cf::MbSpring& e = c_.springs(i);
      const std::string at = idx("springs", i);
      const bool a = ref(nodes_, at + ".node_a", "node (or empty for a fixed point)", e.node_a(), true);
      const bool b = ref(nodes_, at + ".node_b", "node", e.node_b());
      if (!e.node_b().empty() && e.node_a() == e.node_b())
        problem(at + ".node_b", fmt::format("expected two different nodes, found '{}' on both sides", e.node_b()));
      nonNegative(at + ".stiffness", e.stiffness(), "N/m");
      nonNegative(at + ".damping", e.damping(), "N s/m");
      if (e.has_rest_length()) nonNegative(at + ".rest_length", e.rest_length(), "m");
      if (a && b) {
        const auto point = [&](const std::string& node, const cf::Vec3& offset) {
          if (node.empty()) return vec(offset);
          const cf::MbNode& n = c_.nodes(nodes_.at(node));
          return Vec3(vec(n.position()) + frameRotation(n.frame()) * vec(offset));
        };
        if (!((point(e.node_b(), e.offset_b()) - point(e.node_a(), e.offset_a())).norm() > 0.0))
          problem(at + ".offset_b", "expected the two attachment points apart in the reference configuration (a "
                                    "point-to-point spring has no direction at zero length), found them coincident");
      }
    }
    for (int i = 0; i < c_.rotational_springs_size(); ++i) {
      const cf::MbRotationalSpring& e = c_.rotational_springs(i);
      const std::string at = idx("rotational_springs", i);
      ref(nodes_, at + ".node_a", "node (or empty for the ground)", e.node_a(), true);
      ref(nodes_, at + ".node_b", "node", e.node_b());
      if (!e.node_b().empty() && e.node_a() == e.node_b())
        problem(at + ".node_b", fmt::format("expected two different nodes, found '{}' on both sides", e.node_b()));
      const Vec3 k = vec(e.stiffness()), c = vec(e.damping());
      if (k.minCoeff() < 0.0)
        problem(at + ".stiffness", fmt::format("expected every entry >= 0 N m/rad, found ({}, {}, {})", k.x(), k.y(), k.z()));
      if (c.minCoeff() < 0.0)
        problem(at + ".damping", fmt::format("expected every entry >= 0 N m s/rad, found ({}, {}, {})", c.x(), c.y(), c.z()));
    }
    for (int i = 0; i < c_.joint_forces_size(); ++i) {
      const cf::MbJointForce& e = c_.joint_forces(i);
      const std::string at = idx("joint_forces", i);
      jointCoordinate(at, e.joint(), e.coordinate());
      actuatorName(at + ".actuator", e.actuator());
    }
  }

  void loads() {
    for (int i = 0; i < c_.loads_size(); ++i) ref(nodes_, idx("loads", i) + ".node", "node", c_.loads(i).node());
    for (int i = 0; i < c_.distributed_loads_size(); ++i) {
      const cf::MbDistributedLoad& d = c_.distributed_loads(i);
      const std::string at = idx("distributed_loads", i);
      if (d.beams_size() == 0) problem(at + ".beams", "expected at least one beam name, found none");
      for (int k = 0; k < d.beams_size(); ++k) ref(beams_, idx(at + ".beams", k), "beam", d.beams(k));
    }
  }

  void torques() {
    for (int i = 0; i < c_.torques_size(); ++i) {
      const cf::MbTorque& t = c_.torques(i);
      const std::string at = idx("torques", i);
      ref(nodes_, at + ".node", "node", t.node());
      if (!(vec(t.axis()).norm() > 0.0)) problem(at + ".axis", "expected a non-zero torque axis, found (0, 0, 0)");
      actuatorName(at + ".actuator", t.actuator());
    }
  }

  void solver() {
    const cf::MbSolver& s = c_.solver();
    ref(nodes_, "solver.corotation_node", "node (or empty for none)", s.corotation_node(), true);
    if (!s.corotation_node().empty() && !s.modified_newton())
      problem("solver.corotation_node", "expected modified_newton: true with a corotation node (it turns the kept "
                                        "matrix), found modified_newton false");
    if (s.integrator() != cf::MbSolver::GENERALIZED_ALPHA && s.extrapolated_predictor())
      problem("solver.extrapolated_predictor",
              fmt::format("expected the GENERALIZED_ALPHA integrator with the extrapolated predictor, found {}",
                          cf::MbSolver::Integrator_Name(s.integrator())));
    if (s.integrator() != cf::MbSolver::GENERALIZED_ALPHA && !s.corotation_node().empty())
      problem("solver.corotation_node",
              fmt::format("expected no corotation node with integrator {} (the co-rotated kept matrix is tested "
                          "with generalized-alpha only), found '{}'",
                          cf::MbSolver::Integrator_Name(s.integrator()), s.corotation_node()));
    if (s.corotate_nodes() && !s.modified_newton())
      problem("solver.corotate_nodes", "expected modified_newton: true with corotate_nodes (it turns the kept matrix), "
                                       "found modified_newton false");
    if (s.corotate_nodes() && s.integrator() != cf::MbSolver::GENERALIZED_ALPHA)
      problem("solver.corotate_nodes",
              fmt::format("expected the GENERALIZED_ALPHA integrator with corotate_nodes (tested with it only), found {}",
                          cf::MbSolver::Integrator_Name(s.integrator())));
    if (s.rho_inf() < 0.0 || s.rho_inf() >= 1.0)
      problem("solver.rho_inf", fmt::format("expected rho_inf in [0, 1) (1 is unsafe: see solvers/structure/README.md; "
                                            "0: default 0.6), found {}",
                                            s.rho_inf()));
    if (s.residual_tolerance() < 0.0)
      problem("solver.residual_tolerance", fmt::format("expected >= 0 (0: default 1e-8), found {}", s.residual_tolerance()));
    if (s.increment_tolerance() < 0.0)
      problem("solver.increment_tolerance", fmt::format("expected >= 0 (0: default 1e-8), found {}", s.increment_tolerance()));
    if (s.constraint_tolerance() < 0.0)
      problem("solver.constraint_tolerance",
              fmt::format("expected >= 0 m or rad (0: default 1e-10), found {}", s.constraint_tolerance()));
  }

  void rotation() {
    const cf::MbInitialRotation& r = c_.initial_rotation();
    if (r.speed() != 0.0 && !(vec(r.axis()).norm() > 0.0))
      problem("initial_rotation.axis", fmt::format("expected a non-zero axis for speed {} rad/s, found (0, 0, 0)", r.speed()));
    if (r.steady_equilibrium() && vec(r.center()).norm() > 0.0)
      problem("initial_rotation.center", "expected center (0, 0, 0) with steady_equilibrium (the solver's rotating "
                                         "frame turns about the origin), found (" +
                                             fmt::format("{}, {}, {}", r.center().x(), r.center().y(), r.center().z()) + ")");
    if (r.steady_equilibrium() && r.speed() == 0.0)
      problem("initial_rotation.speed", "expected a non-zero speed with steady_equilibrium, found 0");
  }

  void markers() {
    std::map<std::string, int> bound;
    for (int i = 0; i < c_.markers_size(); ++i) {
      const cf::MbMarker& m = c_.markers(i);
      const std::string at = idx("markers", i);
      if (std::find(surfaces_.begin(), surfaces_.end(), m.surface()) == surfaces_.end()) {
        std::string known;
        for (const auto& s : surfaces_) known += (known.empty() ? "'" : ", '") + s + "'";
        problem(at + ".surface", fmt::format("expected one of the participant's surfaces ({}), found '{}'",
                                             known.empty() ? "none" : known, m.surface()));
      } else if (const auto [it, inserted] = bound.emplace(m.surface(), i); !inserted) {
        problem(at + ".surface", fmt::format("expected one marker per surface, found '{}' again (first: markers[{}])",
                                             m.surface(), it->second));
      }
      frame(m.rotation(), at + ".rotation");
      if (m.nodes_size() == 0 && m.station_nodes_size() == 0)
        problem(at + ".nodes", "expected the nodes the stations ride on (nodes or station_nodes), found none");
      for (int k = 0; k < m.nodes_size(); ++k) ref(nodes_, idx(at + ".nodes", k), "node", m.nodes(k));
      for (int k = 0; k < m.station_nodes_size(); ++k) ref(nodes_, idx(at + ".station_nodes", k), "node", m.station_nodes(k));
    }
    for (const auto& s : surfaces_)
      if (!bound.count(s))
        problem("markers", fmt::format("expected a marker for every surface the participant produces, found none for '{}'", s));
  }

  void sensors() {
    std::map<std::string, int> names{{"newton_iterations", -1}};
    for (int i = 0; i < c_.sensors_size(); ++i) {
      const cf::MbSensor& s = c_.sensors(i);
      const std::string at = idx("sensors", i);
      if (!validName(s.name())) {
        problem(at + ".name", fmt::format("expected a channel name matching [A-Za-z0-9_-]+, found '{}'", s.name()));
      } else if (const auto [it, inserted] = names.emplace(s.name(), i); !inserted) {
        problem(at + ".name", it->second < 0 ? std::string("expected a channel name other than 'newton_iterations' "
                                                           "(the server publishes it)")
                                             : fmt::format("expected unique channel names, found '{}' again "
                                                           "(first: sensors[{}])",
                                                           s.name(), it->second));
      }
      using K = cf::MbSensor;
      switch (s.kind()) {
        case K::NODE_POSITION:
        case K::NODE_VELOCITY:
        case K::NODE_ROTATION:
        case K::NODE_ANGULAR_VELOCITY:
          ref(nodes_, at + ".target", "node", s.target());
          break;
        case K::JOINT_ANGLE:
        case K::JOINT_RATE:
          if (ref(joints_, at + ".target", "joint", s.target()) &&
              c_.joints(joints_.at(s.target())).type() != cf::MbJoint::REVOLUTE)
            problem(at + ".target", fmt::format("expected a REVOLUTE joint for a joint angle or rate, found '{}'", s.target()));
          break;
        case K::JOINT_FORCE:
        case K::JOINT_MOMENT:
          ref(joints_, at + ".target", "joint", s.target());
          break;
        case K::JOINT_COORDINATE:
        case K::JOINT_COORDINATE_RATE:
        case K::JOINT_DRIVE_FORCE:
          if (!ref(joints_, at + ".target", "joint", s.target())) break;
          if (const cf::MbJoint& j = c_.joints(joints_.at(s.target()));
              static_cast<int>(s.coordinate()) >= coordinateCount(j.type())) {
            problem(at + ".coordinate", fmt::format("expected a coordinate of joint '{}' ({}: {}), found {}", s.target(),
                                                    cf::MbJoint::Type_Name(j.type()), coordinateList(j.type()),
                                                    s.coordinate()));
          } else if (s.kind() == K::JOINT_DRIVE_FORCE) {
            const auto& driven = driven_[s.target()];
            if (std::find(driven.begin(), driven.end(), static_cast<int>(s.coordinate())) == driven.end())
              problem(at + ".coordinate", fmt::format("expected a driven coordinate of joint '{}' for its drive force, "
                                                      "found coordinate {}, which is free",
                                                      s.target(), s.coordinate()));
          }
          break;
        case K::BEAM_FORCE:
        case K::BEAM_MOMENT:
          ref(beams_, at + ".target", "beam", s.target());
          break;
        default:
          problem(at + ".kind", "expected a sensor kind (NODE_POSITION, ..., JOINT_DRIVE_FORCE), found none");
      }
      if (s.component() > 2) problem(at + ".component", fmt::format("expected component 0, 1 or 2, found {}", s.component()));
      ref(nodes_, at + ".frame_node", "node (or empty for the model frame)", s.frame_node(), true);
    }
  }

  const cf::Multibody& c_;
  const std::vector<std::string>& surfaces_;
  std::vector<MultibodyProblem> problems_;
  std::map<std::string, int> nodes_, sections_, beams_, joints_;
  std::map<std::string, std::vector<int>> driven_;  // per joint name, its driven coordinates
};

std::string joinProblems(const std::vector<MultibodyProblem>& problems) {
  std::string text;
  for (const auto& p : problems) text += fmt::format("{}{}: {}", text.empty() ? "" : "; ", p.field, p.message);
  return text;
}

structure::TimeFunction timeFunction(const cf::MbTimeFunction& f) {
  const double v = f.value(), r = f.rate(), a = f.amplitude(), w = 2.0 * std::numbers::pi * f.frequency(),
               ph = f.phase_deg() * kDeg;
  // The smooth step, its rate and acceleration (raised cosine over [t0, t0 + T]).
  const double h = f.step(), t0 = f.step_time(), T = f.step_duration();
  const auto inside = [=](double t) { return h != 0.0 && t > t0 && t < t0 + T; };
  const auto step = [=](double t) {
    if (h == 0.0 || t <= t0) return 0.0;
    return t >= t0 + T ? h : 0.5 * h * (1.0 - std::cos(std::numbers::pi * (t - t0) / T));
  };
  const auto step_rate = [=](double t) {
    return inside(t) ? 0.5 * h * std::numbers::pi / T * std::sin(std::numbers::pi * (t - t0) / T) : 0.0;
  };
  const auto step_acceleration = [=](double t) {
    const double k = std::numbers::pi / T;
    return inside(t) ? 0.5 * h * k * k * std::cos(k * (t - t0)) : 0.0;
  };
  return {[=](double t) { return v + r * t + a * std::sin(w * t + ph) + step(t); },
          [=](double t) { return r + a * w * std::cos(w * t + ph) + step_rate(t); },
          [=](double t) { return -a * w * w * std::sin(w * t + ph) + step_acceleration(t); }};
}

}  // namespace

// Hermite basis on s = (t - t0)/dt in [0, 1] (held at the ends outside the step).
double ActuatedAngle::value(double t) const {
  const double s = std::clamp((t - t0) / dt, 0.0, 1.0), s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * from + (s3 - 2 * s2 + s) * dt * rate0 + (-2 * s3 + 3 * s2) * to +
         (s3 - s2) * dt * rate1();
}

double ActuatedAngle::rate(double t) const {
  const double s = std::clamp((t - t0) / dt, 0.0, 1.0), s2 = s * s;
  return ((6 * s2 - 6 * s) * from + (-6 * s2 + 6 * s) * to) / dt + (3 * s2 - 4 * s + 1) * rate0 +
         (3 * s2 - 2 * s) * rate1();
}

double ActuatedAngle::acceleration(double t) const {
  const double s = std::clamp((t - t0) / dt, 0.0, 1.0);
  return ((12 * s - 6) * (from - to) / dt + (6 * s - 4) * rate0 + (6 * s - 2) * rate1()) / dt;
}

structure::JointType jointType(cf::MbJoint::Type type) {
  switch (type) {
    case cf::MbJoint::CLAMP: return structure::JointType::Clamp;
    case cf::MbJoint::SPHERICAL: return structure::JointType::Spherical;
    case cf::MbJoint::REVOLUTE: return structure::JointType::Revolute;
    case cf::MbJoint::UNIVERSAL: return structure::JointType::Universal;
    case cf::MbJoint::PRISMATIC: return structure::JointType::Prismatic;
    case cf::MbJoint::CYLINDRICAL: return structure::JointType::Cylindrical;
    case cf::MbJoint::SCREW: return structure::JointType::Screw;
    case cf::MbJoint::PLANAR: return structure::JointType::Planar;
    default: throw std::invalid_argument(fmt::format("multibody: joint type {} has no solver type", static_cast<int>(type)));
  }
}

Mat3 frameRotation(const cf::MbFrame& f) {
  if (f.has_e1() || f.has_e2()) {
    const Vec3 e1 = vec(f.e1()).normalized();
    const Vec3 e2 = (vec(f.e2()) - vec(f.e2()).dot(e1) * e1).normalized();
    Mat3 r;
    r << e1, e2, e1.cross(e2);
    return r;
  }
  if (f.angle_deg() == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(f.angle_deg() * kDeg, vec(f.axis()).normalized()).toRotationMatrix();
}

structure::BeamSection beamSection(const cf::MbSection& s) {
  if (s.stiffness_upper_size() > 0 || s.mass_upper_size() > 0)
    return {symmetricFromUpper(s.stiffness_upper()), symmetricFromUpper(s.mass_upper())};
  structure::BeamSection b = structure::diagonalSection(s.ea(), s.ga2(), s.ga3(), s.gj(), s.ei2(), s.ei3(),
                                                        s.mass_per_length(), s.i22(), s.i33());
  // Centre of mass off the beam axis: the rigid-section form of inertia.hpp with xi = (0, c2, c3);
  // i22 and i33 are about the section reference point, so the inertia block stays as given.
  const Vec3 xi(0.0, s.cg_offset_2(), s.cg_offset_3());
  b.mass.block<3, 3>(0, 3) = -s.mass_per_length() * structure::skew(xi);
  b.mass.block<3, 3>(3, 0) = s.mass_per_length() * structure::skew(xi);
  return b;
}

std::vector<MultibodyProblem> checkMultibody(const cf::Multibody& config, const std::vector<std::string>& surfaces) {
  std::vector<MultibodyProblem> problems = Checker(config, surfaces).run();
  if (!problems.empty()) return problems;
  return checkMechanism(config);
}

MultibodyModel buildMultibody(const cf::Multibody& c, bool lock_joints) {
  // Markers are checked against the participant's surfaces by checkMultibody; here, their own.
  std::vector<std::string> surfaces;
  for (const auto& m : c.markers()) surfaces.push_back(m.surface());
  if (auto problems = Checker(c, surfaces).run(); !problems.empty())
    throw std::invalid_argument("invalid multibody model: " + joinProblems(problems));
  MultibodyModel out;
  out.model = std::make_unique<structure::StructuralModel>();
  structure::StructuralModel& m = *out.model;
  for (const auto& n : c.nodes()) {
    out.nodes[n.name()] = m.addNode(vec(n.position()), frameRotation(n.frame()));
    out.node_names.push_back(n.name());
  }
  std::map<std::string, structure::BeamSection> sections;
  for (const auto& s : c.sections()) sections[s.name()] = beamSection(s);
  for (const auto& b : c.beams()) {
    const auto& section = sections.at(b.section());
    if (b.nodes_size() == 2) {
      out.beams[b.name()] = {false, static_cast<int>(m.beams2().size())};
      m.addBeam2({out.nodes.at(b.nodes(0)), out.nodes.at(b.nodes(1))}, section);
    } else {
      out.beams[b.name()] = {true, static_cast<int>(m.beams3().size())};
      m.addBeam3({out.nodes.at(b.nodes(0)), out.nodes.at(b.nodes(1)), out.nodes.at(b.nodes(2))}, section);
    }
  }
  for (const auto& b : c.bodies()) {
    structure::RigidBody body;
    body.node = out.nodes.at(b.node());
    body.mass = b.mass();
    body.offset = vec(b.cg_offset());
    const Vec3 d = vec(b.inertia_diagonal()), o = vec(b.inertia_products());
    body.inertia << d.x(), o.x(), o.y(), o.x(), d.y(), o.z(), o.y(), o.z(), d.z();
    m.addRigidBody(body);
  }
  int multipliers = 0;
  for (const auto& j : c.joints()) {
    MultibodyJoint mj;
    mj.name = j.name();
    mj.type = j.type();
    mj.node_a = j.node_a().empty() ? -1 : out.nodes.at(j.node_a());
    mj.node_b = out.nodes.at(j.node_b());
    structure::JointSpec spec;
    spec.nodeA = mj.node_a;
    spec.nodeB = mj.node_b;
    spec.type = jointType(j.type());
    if (lock_joints && spec.type == structure::JointType::Spherical) spec.type = structure::JointType::Clamp;
    const int count = structure::joints::coordinateCount(spec.type);
    if (count > 0) {
      spec.axis = vec(j.axis()).normalized();
      if (vec(j.axis2()).norm() > 0.0) spec.axis2 = vec(j.axis2());
      spec.pitch = j.pitch();
    }
    // Time function or actuator ramp of one driver.
    const auto function = [&](const cf::MbDriver& d, int coordinate) {
      if (d.actuator().empty()) return timeFunction(d.function());
      ActuatedCoordinate a{coordinate, std::make_shared<ActuatedAngle>(), d.actuator(),
                           d.scale() == 0.0 ? 1.0 : d.scale(), d.offset()};
      const auto ramp = a.ramp;
      mj.actuated.push_back(std::move(a));
      return structure::TimeFunction{[ramp](double t) { return ramp->value(t); },
                                     [ramp](double t) { return ramp->rate(t); },
                                     [ramp](double t) { return ramp->acceleration(t); }};
    };
    std::vector<bool> driven(static_cast<std::size_t>(count), false);
    if (j.has_driver() && count > 0) {
      spec.driver = function(j.driver(), 0);
      driven[0] = true;
    }
    for (const auto& d : j.drivers()) {
      if (d.coordinate() == 0) {
        spec.driver = function(d, 0);
      } else {
        spec.drivers.push_back({static_cast<int>(d.coordinate()), function(d, static_cast<int>(d.coordinate()))});
      }
      driven[d.coordinate()] = true;
    }
    if (lock_joints) {
      for (int k = 0; k < count; ++k) {
        if (driven[static_cast<std::size_t>(k)] || (spec.type == structure::JointType::Screw && k == 1)) continue;
        if (k == 0)
          spec.driver = structure::TimeFunction::constant(0.0);
        else
          spec.drivers.push_back({k, structure::TimeFunction::constant(0.0)});
      }
    }
    // The multiplier layout of StructuralModel::addJoint (joint.hpp): position 3, then clamp and driven
    // revolute 3, free revolute 2; the library joints count their own.
    mj.first_multiplier = multipliers;
    multipliers += structure::joints::isLibraryType(spec.type)     ? structure::joints::equationCount(spec)
                   : spec.type == structure::JointType::Spherical ? 3
                   : spec.type == structure::JointType::Clamp || spec.driver ? 6
                                                                             : 5;
    mj.id = m.addJoint(spec);
    out.joint_by_name[mj.name] = static_cast<int>(out.joints.size());
    out.joints.push_back(std::move(mj));
  }
  const auto jointId = [&](const std::string& name) { return out.joints[static_cast<std::size_t>(out.joint_by_name.at(name))].id; };
  const auto nodeOrGround = [&](const std::string& name) { return name.empty() ? -1 : out.nodes.at(name); };
  for (const auto& e : c.joint_springs())
    m.addJointSpringDamper({jointId(e.joint()), static_cast<int>(e.coordinate()), e.stiffness(), e.damping(), e.rest()});
  for (const auto& e : c.joint_stops()) {
    structure::JointStop stop;
    stop.joint = jointId(e.joint());
    stop.coordinate = static_cast<int>(e.coordinate());
    if (e.has_lower()) stop.lower = e.lower();
    if (e.has_upper()) stop.upper = e.upper();
    stop.stiffness = e.stiffness();
    stop.dissipation = e.restitution() > 0.0 ? structure::stopDissipationForRestitution(e.restitution(), e.impact_rate())
                                             : e.dissipation();
    m.addJointStop(stop);
  }
  for (const auto& e : c.springs()) {
    structure::SpringDamper spring;
    spring.nodeA = nodeOrGround(e.node_a());
    spring.nodeB = out.nodes.at(e.node_b());
    spring.offsetA = vec(e.offset_a());
    spring.offsetB = vec(e.offset_b());
    spring.stiffness = e.stiffness();
    spring.damping = e.damping();
    spring.restLength = e.has_rest_length() ? e.rest_length() : -1.0;  // < 0: the reference length
    m.addSpringDamper(spring);
  }
  for (const auto& e : c.rotational_springs()) {
    structure::RotationalSpringDamper spring;
    spring.nodeA = nodeOrGround(e.node_a());
    spring.nodeB = out.nodes.at(e.node_b());
    spring.stiffness = vec(e.stiffness()).asDiagonal();
    spring.damping = vec(e.damping()).asDiagonal();
    m.addRotationalSpringDamper(spring);
  }
  if (const cf::MbInitialRotation& spin = c.initial_rotation(); spin.steady_equilibrium() && !lock_joints) {
    const Vec3 axis = vec(spin.axis()).normalized();
    for (int k = 0; k < c.joints_size(); ++k) {
      const cf::MbJoint& j = c.joints(k);
      const bool driven0 = j.has_driver() || std::any_of(j.drivers().begin(), j.drivers().end(),
                                                         [](const cf::MbDriver& d) { return d.coordinate() == 0; });
      if (j.type() != cf::MbJoint::REVOLUTE || driven0) continue;
      // Through the spin axis: node B's reference position on it (a lag hinge at an offset has
      // centrifugal stiffness and is left free).
      const Vec3 at = vec(c.nodes(out.nodes.at(j.node_b())).position());
      if (vec(j.axis()).normalized().cross(axis).norm() > 1e-9 || at.cross(axis).norm() > 1e-9 * (1.0 + at.norm()))
        continue;
      out.shaft_holds.push_back(m.addJointSpringDamper({out.joints[static_cast<std::size_t>(k)].id, 0, 0.0, 0.0, 0.0}));
    }
  }
  for (const auto& e : c.joint_forces()) {
    const int element = m.addJointSpringDamper({jointId(e.joint()), static_cast<int>(e.coordinate()), 0.0, 0.0, 0.0});
    out.joint_forces.push_back({element, e.actuator(), e.scale() == 0.0 ? 1.0 : e.scale(), e.offset()});
  }
  for (const auto& l : c.loads()) out.loads.push_back({out.nodes.at(l.node()), vec(l.force()), vec(l.moment()), l.follower()});
  for (const auto& d : c.distributed_loads()) {
    const Vec3 f0 = vec(d.force_start());
    const Vec3 m0 = vec(d.moment_start());
    const Vec3 f1 = d.has_force_end() ? vec(d.force_end()) : f0;
    const Vec3 m1 = d.has_moment_end() ? vec(d.moment_end()) : m0;
    for (const auto& name : d.beams()) {
      const MultibodyBeam& b = out.beams.at(name);
      m.addDistributedLoad({b.three_node, b.index, f0, f1, m0, m1, d.follower()});
    }
  }
  for (const auto& t : c.torques())
    out.torques.push_back({out.nodes.at(t.node()), vec(t.axis()).normalized(), t.actuator(),
                           t.scale() == 0.0 ? 1.0 : t.scale(), t.offset()});
  m.setGravity(vec(c.gravity()));
  m.finalize();
  if (m.multiplierCount() != multipliers)
    throw std::logic_error("multibody: joint multiplier layout differs from StructuralModel's");
  return out;
}

std::vector<MultibodyProblem> checkMechanism(const cf::Multibody& config) {
  MultibodyModel built = buildMultibody(config, true);
  structure::StructuralModel& m = *built.model;
  const int n = m.unknownCount();
  // Dense rank-revealing LU: milliseconds for rotor models of a few hundred DOFs; beyond this size the
  // check is skipped (the first Newton step still names a singular column).
  constexpr int kLargestDenseCheck = 3000;
  if (n > kLargestDenseCheck) return {};
  // Constraint rows scaled like the stiffness they sit in (as DynamicSolver does), then every row and
  // column equilibrated so that EA/L and EI/L or a tiny beam next to a stiff one do not read as rank
  // loss; a DOF nothing holds has an all-zero row and column and stays exactly singular.
  Eigen::VectorXd r;
  structure::CscMatrix k = m.jacobianPattern();
  structure::AssemblyOptions options;
  options.loadFactor = 0.0;
  m.setConstraintScale(1.0);
  m.assembleSystem(options, r, &k);
  double diag = 0.0;
  for (int i = 0; i < m.freeDofCount(); ++i)
    if (const int s = k.slot(i, i); s >= 0) diag = std::max(diag, std::abs(k.values[static_cast<std::size_t>(s)]));
  m.setConstraintScale(diag > 0.0 ? diag : 1.0);
  m.assembleSystem(options, r, &k);
  Eigen::MatrixXd a = k.toDense();
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const double s = a.row(i).cwiseAbs().maxCoeff();
      if (s > 0.0) a.row(i) /= s;
    }
    for (int j = 0; j < n; ++j) {
      const double s = a.col(j).cwiseAbs().maxCoeff();
      if (s > 0.0) a.col(j) /= s;
    }
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  lu.setThreshold(1e-10);
  if (lu.rank() == n) return {};
  const Eigen::MatrixXd kernel = lu.kernel();
  std::vector<MultibodyProblem> problems;
  std::set<std::string> reported;
  for (int v = 0; v < kernel.cols() && problems.size() < 6; ++v) {
    Eigen::Index at = 0;
    kernel.col(v).cwiseAbs().maxCoeff(&at);
    const int column = static_cast<int>(at);
    std::string field, message;
    if (column < m.freeDofCount()) {
      for (int node = 0; node < m.nodeCount(); ++node)
        for (int local = 0; local < 6; ++local)
          if (m.dof(node, local) == column) {
            field = fmt::format("multibody.nodes[{}]", node);
            message = fmt::format("node '{}': its {} is not held: no joint fixes it, directly or through beams (the "
                                  "model is an unconstrained mechanism: the static tangent at the reference "
                                  "configuration, with every joint locked, is singular)",
                                  built.node_names[static_cast<std::size_t>(node)], kAxisNames[local]);
          }
    } else {
      const int multiplier = column - m.freeDofCount();
      for (std::size_t j = 0; j < built.joints.size(); ++j)
        if (multiplier >= built.joints[j].first_multiplier) {
          field = fmt::format("multibody.joints[{}]", j);
          message = fmt::format("joint '{}' constrains a DOF that is already fixed (redundant constraints: the "
                                "constraint Jacobian at the reference configuration is rank deficient)",
                                built.joints[j].name);
        }
    }
    if (reported.insert(field).second) problems.push_back({field, message});
  }
  return problems;
}

}  // namespace swashplate::adapters
