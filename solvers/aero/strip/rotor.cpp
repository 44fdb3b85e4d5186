#include "solvers/aero/strip/rotor.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace swashplate::strip {

RotorPerformance rotorPerformance(std::span<const Eigen::Vector3d> positions, std::span<const NodeLoad> loads,
                                  const RotorDisk& disk, double density) {
  if (positions.size() != loads.size()) throw std::invalid_argument("rotorPerformance: one position per load");
  RotorPerformance p;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    p.force += loads[i].force;
    p.moment += (positions[i] - disk.center).cross(loads[i].force) + loads[i].moment;
  }
  p.thrust = p.force.dot(disk.axis);
  p.torque = -p.moment.dot(disk.axis);
  p.power = p.torque * disk.omega;
  const double vt = disk.tipSpeed();
  const double scale = density * disk.area() * vt * vt;
  p.ct = p.thrust / scale;
  p.cq = p.torque / (scale * disk.radius);
  return p;
}

StationKinematics rigidBladeStation(const RotorDisk& disk, double psi, double radius, double pitch, double pitch_rate,
                                    double pitch_acceleration) {
  if (!(disk.omega > 0.0)) throw std::invalid_argument("rigidBladeStation: omega must be > 0");
  const Eigen::Vector3d side = disk.axis.cross(disk.reference);
  const Eigen::Vector3d e1 = std::cos(psi) * disk.reference + std::sin(psi) * side;
  const Eigen::Vector3d e2 = disk.axis.cross(e1);
  Eigen::Matrix3d frame;
  frame.col(0) = e1;
  frame.col(1) = e2;
  frame.col(2) = disk.axis;
  StationKinematics k;
  k.orientation = Eigen::Quaterniond(frame * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix());
  k.position = disk.center + radius * e1;
  k.velocity = disk.omega * radius * e2;
  k.angular_velocity = disk.omega * disk.axis + pitch_rate * e1;
  k.acceleration = -disk.omega * disk.omega * radius * e1;
  k.angular_acceleration = pitch_acceleration * e1 + pitch_rate * disk.omega * e2;
  return k;
}

RigidRotor::RigidRotor(RotorDisk disk, int blades, std::vector<StationGeometry> blade, Atmosphere atmosphere,
                       SectionOptions options)
    : disk_(std::move(disk)), blades_(blades), blade_(std::move(blade)), atmosphere_(atmosphere), options_(options) {
  if (blades_ < 1) throw std::invalid_argument("RigidRotor: at least one blade");
  if (blade_.empty()) throw std::invalid_argument("RigidRotor: at least one station");
}

void RigidRotor::advanceRatios(const Eigen::Vector3d& free_stream, double& mu, double& mu_z) const {
  const double vt = disk_.tipSpeed();
  const double axial = free_stream.dot(disk_.axis);
  mu_z = -axial / vt;
  mu = (free_stream - axial * disk_.axis).norm() / vt;
}

RotorPerformance RigidRotor::averagePerformance(const RotorControls& controls, const Eigen::Vector3d& free_stream,
                                                const InducedVelocityField* induced, int azimuth_steps) const {
  if (azimuth_steps < 1) throw std::invalid_argument("RigidRotor: azimuth_steps >= 1");
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double omega = disk_.omega;
  std::vector<Eigen::Vector3d> positions;
  std::vector<NodeLoad> loads;
  RotorPerformance mean;
  const SectionState steady{};
  for (int k = 0; k < azimuth_steps; ++k) {
    positions.clear();
    loads.clear();
    for (int j = 0; j < blades_; ++j) {
      const double psi = kTwoPi * (static_cast<double>(k) / static_cast<double>(azimuth_steps) +
                                   static_cast<double>(j) / static_cast<double>(blades_));
      const double c = std::cos(psi);
      const double s = std::sin(psi);
      const double theta = controls.theta_0 + controls.theta_1c * c + controls.theta_1s * s;
      const double theta_dot = omega * (-controls.theta_1c * s + controls.theta_1s * c);
      const double theta_ddot = -omega * omega * (controls.theta_1c * c + controls.theta_1s * s);
      for (const auto& station : blade_) {
        const double radius = 0.5 * (station.span_start + station.span_end);
        const StationKinematics kin = rigidBladeStation(disk_, psi, radius, theta, theta_dot, theta_ddot);
        Eigen::Vector3d air = free_stream;
        if (induced != nullptr) air += induced->velocityAt(kin.position);
        const SectionResult r = evaluateSection(station, kin, air, atmosphere_, options_, steady, 0.0);
        positions.push_back(kin.position);
        loads.push_back({r.loads.force, r.loads.torque});
      }
    }
    const RotorPerformance p = rotorPerformance(positions, loads, disk_, atmosphere_.density);
    const double w = 1.0 / static_cast<double>(azimuth_steps);
    mean.force += w * p.force;
    mean.moment += w * p.moment;
    mean.thrust += w * p.thrust;
    mean.torque += w * p.torque;
    mean.power += w * p.power;
    mean.ct += w * p.ct;
    mean.cq += w * p.cq;
  }
  return mean;
}

TrimmedUniformInflow RigidRotor::solveUniformInflow(const RotorControls& controls, const Eigen::Vector3d& free_stream,
                                                    int azimuth_steps, double tolerance) const {
  double mu = 0.0;
  double mu_z = 0.0;
  advanceRatios(free_stream, mu, mu_z);
  UniformInflowField field(disk_, 0.0);
  TrimmedUniformInflow out;
  const auto residual = [&](double li, RotorPerformance& perf) {
    field.setLambdaI(li);
    perf = averagePerformance(controls, free_stream, &field, azimuth_steps);
    const double lambda = mu_z + li;
    return li - perf.ct / (2.0 * std::sqrt(mu * mu + lambda * lambda));
  };
  RotorPerformance perf;
  double x0 = 0.05;
  double r0 = residual(x0, perf);
  double x1 = 0.06;
  double r1 = residual(x1, perf);
  for (int it = 1; it <= 60; ++it) {
    out.iterations = it;
    if (r1 == r0) break;
    const double x2 = x1 - r1 * (x1 - x0) / (r1 - r0);
    x0 = x1;
    r0 = r1;
    x1 = x2;
    r1 = residual(x1, perf);
    if (std::abs(x1 - x0) <= tolerance) {
      out.converged = true;
      break;
    }
  }
  out.performance = perf;
  out.inflow.lambda_i = x1;
  out.inflow.lambda = mu_z + x1;
  out.inflow.iterations = out.iterations;
  out.inflow.converged = out.converged;
  return out;
}

}  // namespace swashplate::strip
