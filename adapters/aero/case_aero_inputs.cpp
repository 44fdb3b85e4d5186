#include "adapters/aero/case_aero_inputs.hpp"

#include "case.pb.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace swashplate::adapters {

strip::RotorDisk rotorDisk(const casefile::Vec3& axis, const casefile::Vec3& reference, const casefile::Vec3& center,
                           double radius, double omega, const std::string& config) {
  strip::RotorDisk disk;
  disk.radius = radius;
  disk.omega = omega;
  disk.center = {center.x(), center.y(), center.z()};
  Eigen::Vector3d n(axis.x(), axis.y(), axis.z());
  if (n.norm() == 0.0) n = Eigen::Vector3d::UnitZ();
  disk.axis = n.normalized();
  Eigen::Vector3d r(reference.x(), reference.y(), reference.z());
  if (r.norm() == 0.0) r = Eigen::Vector3d::UnitX();
  r -= r.dot(disk.axis) * disk.axis;
  if (r.norm() < 1e-9) throw std::invalid_argument(config + ".azimuth_reference must not be parallel to rotor_axis");
  disk.reference = r.normalized();
  return disk;
}

CaseAirfoils::CaseAirfoils(const casefile::Case& c, std::string who) : case_(c), who_(std::move(who)) {}

const strip::AirfoilTable& CaseAirfoils::table(const std::string& name, const std::string& surface, int station) {
  if (auto it = tables_.find(name); it != tables_.end()) return *it->second;
  const auto fail = [&](const std::string& message) {
    throw std::invalid_argument(fmt::format("{}: {}", who_, message));
  };
  std::string known;
  for (const auto& a : case_.airfoils()) {
    if (a.name() != name) {
      known += (known.empty() ? "'" : ", '") + a.name() + "'";
      continue;
    }
    if (a.content().empty())
      fail(fmt::format("airfoil '{}' ({}) has no content: the case must be loaded by `swashplate run`, which "
                       "reads the table files into it",
                       name, a.path()));
    std::istringstream text(a.content());
    try {
      auto parsed = std::make_unique<strip::AirfoilTable>(strip::AirfoilTable::parse(text, a.path()));
      return *tables_.emplace(name, std::move(parsed)).first->second;
    } catch (const std::exception& e) {
      fail(fmt::format("airfoil '{}': {}", name, e.what()));
    }
  }
  fail(fmt::format("surface '{}' station {}: airfoil '{}' is not among the case's airfoils ({})", surface, station,
                   name, known.empty() ? std::string("none defined") : "known: " + known));
  throw std::logic_error("unreachable");
}

Gust::Gust(const casefile::FlightCondition& flight)
    : amplitude_(flight.gust().amplitude().x(), flight.gust().amplitude().y(), flight.gust().amplitude().z()),
      start_(flight.gust().start()),
      duration_(flight.gust().duration()) {}

Eigen::Vector3d Gust::at(double t) const {
  if (amplitude_.isZero() || !(duration_ > 0.0) || t < start_ || t > start_ + duration_) return Eigen::Vector3d::Zero();
  return 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * (t - start_) / duration_)) * amplitude_;
}

Eigen::Quaterniond unitOrientation(const double* q, const std::string& surface, std::size_t station) {
  Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
  const double norm = orientation.norm();
  if (!(std::abs(norm - 1.0) <= 1e-6))
    throw std::runtime_error(fmt::format("kinematics of surface '{}' station {}: orientation quaternion has norm {}, "
                                         "expected a unit quaternion",
                                         surface, station, norm));
  return orientation.normalized();
}

std::vector<protocol::Channel> rotorPerformanceChannels() {
  return {{"thrust", "N", "rotor thrust along rotor_axis, all surfaces"},
          {"torque", "N m", "shaft torque needed to hold the rotor speed (minus the aero moment about rotor_axis)"},
          {"power", "W", "torque times rotor_speed"},
          {"ct", "-", "thrust coefficient T / (rho pi R^2 (Omega R)^2)"},
          {"cq", "-", "torque coefficient Q / (rho pi R^2 (Omega R)^2 R) (= C_P)"}};
}

}  // namespace swashplate::adapters
