// Rotor-level integration: thrust, torque, power and their coefficients from nodal loads, and a
// rigid-blade rotor driver (no flapping) used to validate the strip model against momentum theory.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "solvers/aero/strip/inflow.hpp"
#include "solvers/aero/strip/section.hpp"
#include "solvers/aero/strip/strip_surface.hpp"

namespace swashplate::strip {

struct RotorPerformance {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, inertial, total aerodynamic force
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m, inertial, about the hub centre
  double thrust = 0.0;  // N, force along the disk axis
  double torque = 0.0;  // N m, shaft torque needed to hold the speed (minus the aero moment about the axis)
  double power = 0.0;   // W, torque * Omega
  double ct = 0.0;      // -, T / (rho pi R^2 (Omega R)^2)
  double cq = 0.0;      // -, Q / (rho pi R^2 (Omega R)^2 R) (= C_P)
};

// Sums nodal loads (inertial, at the node positions) about the disk centre.
RotorPerformance rotorPerformance(std::span<const Eigen::Vector3d> positions, std::span<const NodeLoad> loads,
                                  const RotorDisk& disk, double density);

// Kinematics of a point of a rigid blade at azimuth psi (rad), radius `radius` (m) along the blade
// axis, pitched by `pitch` (rad, nose up about e1) with pitch rate and acceleration (rad/s,
// rad/s^2). Station frame: e1 radial, e2 = axis x e1 (direction of motion), e3 = e1 x e2 = axis
// at zero pitch. Requires disk.omega > 0 (for the other sense of rotation, flip the axis).
StationKinematics rigidBladeStation(const RotorDisk& disk, double psi, double radius, double pitch,
                                    double pitch_rate = 0.0, double pitch_acceleration = 0.0);

struct RotorControls {
  double theta_0 = 0.0;   // rad, collective
  double theta_1c = 0.0;  // rad, cosine cyclic: theta = theta_0 + theta_1c cos psi + theta_1s sin psi
  double theta_1s = 0.0;  // rad, sine cyclic
};

struct TrimmedUniformInflow {
  MomentumInflowResult inflow;   // consistent uniform momentum inflow
  RotorPerformance performance;  // azimuth-averaged, at that inflow
  int iterations = 0;            // secant iterations of the rotor/momentum coupling
  bool converged = false;
};

// Identical rigid blades (no flap, lag or elastic motion) on a fixed hub, quasi-steady sections.
class RigidRotor {
 public:
  // `blade`: stations of one blade, span coordinates = radius from the hub centre (m); each
  // station's reference point sits at the middle of its strip.
  RigidRotor(RotorDisk disk, int blades, std::vector<StationGeometry> blade, Atmosphere atmosphere,
             SectionOptions options = {});

  // Loads averaged over `azimuth_steps` equally spaced rotor positions (quasi-steady sections).
  RotorPerformance averagePerformance(const RotorControls& controls, const Eigen::Vector3d& free_stream,
                                      const InducedVelocityField* induced, int azimuth_steps) const;

  // Uniform induced inflow consistent with Glauert momentum theory and the blade-element thrust:
  // solves lambda_i = C_T(lambda_i) / (2 sqrt(mu^2 + (mu_z + lambda_i)^2)) by the secant method to
  // |delta lambda_i| <= tolerance.
  TrimmedUniformInflow solveUniformInflow(const RotorControls& controls, const Eigen::Vector3d& free_stream,
                                          int azimuth_steps, double tolerance = 1e-12) const;

  // Advance ratio mu and axial inflow ratio mu_z (positive down through the disk) of a free stream.
  void advanceRatios(const Eigen::Vector3d& free_stream, double& mu, double& mu_z) const;

  const RotorDisk& disk() const { return disk_; }

 private:
  RotorDisk disk_;
  int blades_;
  std::vector<StationGeometry> blade_;
  Atmosphere atmosphere_;
  SectionOptions options_;
};

}  // namespace swashplate::strip
