// Relaxation (periodic) free wake for a rotor in hover or axial flight: the wake that the
// time-marching free wake would reach if it settled, found directly in the rotating frame.
//
// In a periodic hover every blade's wake is the same and steady in the blade frame, so the node
// of wake age t on a trailing filament, X(t), obeys dX/dt = V(X) - Omega x (X - c): a fluid marker
// (Biot-Savart velocity V of the whole vortex system, free stream included) seen from the
// rotating blade. With Y(t) = c + Rot(Omega t)(X(t) - c) this is dY/dt = Rot(Omega t) V(X(t)),
// integrated here from the trailing edge (X(0) on it) by the trapezoidal rule in age, with V
// frozen at the last geometry; the new geometry is blended into the old one with a relaxation
// factor, and the bound circulation is solved again for each geometry (quasi-steady: every wake
// ring carries its column's trailing-edge circulation). This is the relaxation free-wake scheme
// of the hover literature (Landgrebe's UTRC wake, Crouse & Leishman 1993; Bagai & Leishman's PIPC
// 1995 is the pseudo-implicit predictor-corrector variant, with a five-point stencil instead of
// the trapezoid used here). Nothing of the geometry is prescribed: the contraction and descent of
// the tip vortex are results. The start (a helix at a set inflow) only seeds the iteration.
//
// Partial: hover and axial flight only (one rotor, identical, equally loaded blades); the oldest
// node row can be continued by the solver's helical far wake (SolverOptions::far_wake), whose
// drift is measured from the free wake. Not exposed in the server (in-process use, tests).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "solvers/aero/vlm/uvlm_solver.hpp"

namespace swashplate::vlm {

struct HoverRelaxationOptions {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // -, rotor axis (normalized)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m, hub centre
  double rotation_rate = 0.0;                        // rad/s, blade rotation about +axis, != 0
  double step_azimuth = 0.0;                         // rad, azimuth between wake node rows, > 0
  int rows = 0;                                      // -, wake node rows per blade (>= 2)
  int max_iterations = 100;                          // -
  double relaxation = 0.3;                           // -, in (0, 1]: share of the new geometry taken
  double tolerance = 1e-4;                           // -, converged when the largest node change < tolerance * radius
  Eigen::Vector3d start_inflow = Eigen::Vector3d::Zero();  // m/s, the seed helix moves at it
  Eigen::Vector3d free_stream = Eigen::Vector3d::Zero();   // m/s, inertial
};

struct HoverRelaxationResult {
  int iterations = 0;
  bool converged = false;
  double radius = 0.0;               // m, largest trailing-edge node distance from the axis
  std::vector<double> change;        // -, per iteration: largest node change / radius
  std::vector<Eigen::Vector3d> velocity;  // m/s, at the first surface's nodes, last geometry (node order)
};

// `solver` holds the rotor's surfaces; kinematics: all blades at the instant the relaxed wake is
// for. Replaces the solver's wakes by the relaxed ones (ages rows x step, velocities set so that a
// time-marching continuation can follow) and leaves the loads and bound circulation of the final
// geometry in the solver. Throws std::invalid_argument on bad options or unequal surfaces.
HoverRelaxationResult relaxHoverWake(UvlmSolver& solver, std::span<const std::vector<StationKinematics>> kinematics,
                                     const HoverRelaxationOptions& options);

}  // namespace swashplate::vlm
