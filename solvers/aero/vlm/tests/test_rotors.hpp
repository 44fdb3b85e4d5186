// The four-blade hover rotor of cases/vlm_hover_free_wake.case, shared by hover_test.cpp and
// vlm_bench (its hover-rotor part).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "solvers/aero/vlm/uvlm_solver.hpp"

namespace swashplate::vlm::testing {

// 4 blades, R = 5 m, chord 0.3142 m (sigma = 0.08), root cutout 0.2 R, 8 equal strips, -8 deg
// linear twist (0 at 0.75 R), 6 deg collective, Omega = 30 rad/s about +z, one chordwise panel.
struct HoverRotor {
  static constexpr int kBlades = 4, kStrips = 8;
  static constexpr double kRadius = 5.0, kOmega = 30.0, kRho = 1.225;
  SurfaceDefinition blade;
  double collective = 6.0 * std::numbers::pi / 180.0;

  HoverRotor() {
    blade.chordwise_panels = 1;
    for (int j = 0; j < kStrips; ++j) {
      StationGeometry g;
      g.span_start = 1.0 + 0.5 * j;
      g.span_end = g.span_start + 0.5;
      g.span_position = g.span_start + 0.25;
      g.chord = 0.1 * std::numbers::pi;
      g.twist = (4.0 - 0.8 * j) * std::numbers::pi / 180.0;
      blade.stations.push_back(g);
    }
  }
  std::vector<SurfaceDefinition> surfaces() const { return std::vector<SurfaceDefinition>(kBlades, blade); }
  std::vector<std::vector<StationKinematics>> kinematics(double psi0) const {
    std::vector<std::vector<StationKinematics>> k(kBlades);
    for (int b = 0; b < kBlades; ++b) {
      const Eigen::Matrix3d rz = Eigen::AngleAxisd(psi0 + 2.0 * std::numbers::pi * b / kBlades, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d pitch = Eigen::AngleAxisd(collective, Eigen::Vector3d::UnitX()).toRotationMatrix();
      for (const StationGeometry& g : blade.stations) {
        StationKinematics s;
        s.position = rz * Eigen::Vector3d(g.span_position, 0.0, 0.0);
        s.orientation = Eigen::Quaterniond(rz * pitch);
        s.angular_velocity = Eigen::Vector3d(0.0, 0.0, kOmega);
        s.velocity = s.angular_velocity.cross(s.position);
        k[static_cast<std::size_t>(b)].push_back(s);
      }
    }
    return k;
  }
  static double thrust(const UvlmSolver& solver) {
    double t = 0.0;
    for (std::size_t b = 0; b < solver.surfaceCount(); ++b) {
      for (const StationLoad& l : solver.loads(b)) t += l.force.z();
    }
    return t;
  }
  // Area-weighted mean of the downwash -u_z the whole vortex system induces over the disk plane
  // (midpoint rule, 20 annuli x 72 azimuths, the hub region included: momentum theory's A is pi R^2).
  static double diskInducedVelocity(const UvlmSolver& solver) {
    const int nr = 20, na = 72;
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < nr; ++i) {
      for (int a = 0; a < na; ++a) {
        const double r = (i + 0.5) * kRadius / nr, psi = (a + 0.5) * 2.0 * std::numbers::pi / na;
        p.emplace_back(r * std::cos(psi), r * std::sin(psi), 0.0);
      }
    }
    const std::vector<Eigen::Vector3d> u = solver.inducedVelocity(p);
    double sum = 0.0, weight = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double r = std::hypot(p[k].x(), p[k].y());
      sum -= u[k].z() * r;
      weight += r;
    }
    return sum / weight;
  }
};

// Uniform-inflow blade-element momentum closed form for theta_0.75 = 6 deg, sigma = 0.08, a = 2 pi
// (as tests/vlm/vlm_run_test.cpp): the start-up inflow and the prescribed wake's descent.
inline double closedFormInflow() {
  const double sigma_a = 0.08 * 2.0 * std::numbers::pi, theta = 6.0 * std::numbers::pi / 180.0, b = sigma_a / 4.0;
  const double lambda = (-b + std::sqrt(b * b + 8.0 * sigma_a * theta / 6.0)) / 4.0;
  return lambda * HoverRotor::kOmega * HoverRotor::kRadius;  // m/s
}

}  // namespace swashplate::vlm::testing
