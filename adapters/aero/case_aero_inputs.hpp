// What every aero server takes from the case besides its own configuration: the airfoil tables
// (inlined into the case by the loader) and the flight condition's gust. One place, so strip
// theory and the vortex lattice read the same tables and see the same gust.
#pragma once

#include "solvers/aero/strip/airfoil_table.hpp"
#include "solvers/aero/strip/inflow.hpp"

#include "hub/protocol/messages.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace swashplate::casefile {
class Case;
class FlightCondition;
class Vec3;
}  // namespace swashplate::casefile

namespace swashplate::adapters {

class CaseAirfoils {
 public:
  // `who` prefixes every message, e.g. "participant 'aero' (model strip)".
  CaseAirfoils(const casefile::Case& c, std::string who);
  // The parsed table named by a station, parsed once; the reference stays valid for the
  // lifetime of this object. Throws std::invalid_argument naming the surface, the station, and
  // the airfoils the case does define, or the table's file and line for a parse error.
  const strip::AirfoilTable& table(const std::string& name, const std::string& surface, int station);

 private:
  const casefile::Case& case_;
  std::string who_;
  std::map<std::string, std::unique_ptr<strip::AirfoilTable>> tables_;
};

// The 1-cosine gust of the flight condition (m/s, inertial); zero outside its window.
class Gust {
 public:
  explicit Gust(const casefile::FlightCondition& flight);
  Eigen::Vector3d at(double t) const;

 private:
  Eigen::Vector3d amplitude_ = Eigen::Vector3d::Zero();
  double start_ = 0.0;
  double duration_ = 0.0;
};

// The rotor disk of an aero server's configuration: the axis (zero: +z) normalized, the azimuth
// reference (zero: +x) made normal to the axis, the hub centre, radius and speed. Throws
// std::invalid_argument "<config>.azimuth_reference must not be parallel to rotor_axis" (config:
// the configuration's field name, e.g. "strip_aero") for the server to prefix with its name.
strip::RotorDisk rotorDisk(const casefile::Vec3& axis, const casefile::Vec3& reference, const casefile::Vec3& center,
                           double radius, double omega, const std::string& config);

// Reads a 3-vector of the flat node layout (hub/protocol/layout.hpp).
inline Eigen::Vector3d read3(const double* p) { return {p[0], p[1], p[2]}; }

// The station orientation of a kinematics record (w, x, y, z at `q`), which must be a unit
// quaternion: normalizing a wrong one silently would hide a bug upstream. Throws
// std::runtime_error naming the surface and station otherwise; returns it normalized.
Eigen::Quaterniond unitOrientation(const double* q, const std::string& surface, std::size_t station);

// Rotor channels every rotor aero server publishes first, with the same names and meanings:
// thrust, torque, power, ct, cq.
std::vector<protocol::Channel> rotorPerformanceChannels();

// The spanwise stations a server samples for its per-section channels (first surface, the
// station nearest each r/R), and the channel-name suffix of each.
inline constexpr std::array<double, 4> kSampleRadii{0.25, 0.50, 0.75, 0.95};
inline constexpr std::array<const char*, 4> kSampleTags{"r25", "r50", "r75", "r95"};

}  // namespace swashplate::adapters
