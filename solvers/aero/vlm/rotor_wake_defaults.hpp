// The wake length a rotor gets when its case sets none (issue 5: "at least 4 diameters of total
// wake"; users should not tune it per case). Pure arithmetic, kept apart from the solver so that
// the server's choice can be tested without running a wake.
#pragma once

#include <Eigen/Core>
#include <string>

namespace swashplate::vlm {

struct RotorWakeInput {
  double radius = 0.0;         // m, R > 0
  double rotation_rate = 0.0;  // rad/s, |Omega| > 0
  double dt = 0.0;             // s, time step > 0: one wake node row is shed per step
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       // -, thrust direction (normalized here)
  Eigen::Vector3d free_stream = Eigen::Vector3d::Zero();  // m/s, inertial air velocity
  double diameters = 4.0;      // -, total wake length in rotor diameters, > 0
};

// Hover and axial flight (in-plane free stream below kAxialAdvanceRatio of the tip speed): two
// revolutions of near wake (free or prescribed), then the helical far wake (HelicalFarWake) with as
// many turns as its measured drift needs for its end to lie `diameters` below the disk, at least one
// and at most 200 (a rotor at almost no thrust hardly drifts: then the wake is shorter, and the
// server says so in its log), attached only while the wake drifts downstream of the thrust axis
// (HelicalFarWake::downstream_only: not to a free wake's start-up roll-up). Edgewise flight: the wake is cut at the age at which the free stream
// has carried it `diameters` downstream (no far wake: the helix has no skew).
struct RotorWakeLength {
  bool axial = true;               // hover or axial flight: near wake + helical far wake
  double advance_ratio = 0.0;      // -, in-plane free stream / (|Omega| R)
  int max_wake_rows = 0;           // -, node rows of the near wake (axial), 0 otherwise
  double max_wake_age = 0.0;       // s (edgewise), 0 otherwise
  double far_wake_revolutions = 0.0;  // -, least turns of the far wake (axial)
  double far_wake_min_depth = 0.0;    // m, its end below the disk (axial)
  double far_wake_max_revolutions = 0.0;  // -, cap of the turns (axial)
  std::string description;         // one line for the log
};

inline constexpr double kAxialAdvanceRatio = 0.01;
inline constexpr double kNearWakeRevolutions = 2.0;

// Throws std::invalid_argument when an input is out of range.
RotorWakeLength defaultRotorWake(const RotorWakeInput& in);

}  // namespace swashplate::vlm
