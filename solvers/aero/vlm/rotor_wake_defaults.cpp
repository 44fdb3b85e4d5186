#include "solvers/aero/vlm/rotor_wake_defaults.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace swashplate::vlm {

RotorWakeLength defaultRotorWake(const RotorWakeInput& in) {
  const double omega = std::abs(in.rotation_rate);
  if (!(in.radius > 0.0 && std::isfinite(in.radius)) || !(omega > 0.0 && std::isfinite(omega)) ||
      !(in.dt > 0.0 && std::isfinite(in.dt)) || !(in.diameters > 0.0 && std::isfinite(in.diameters)) ||
      !(in.axis.allFinite() && in.axis.norm() > 0.0) || !in.free_stream.allFinite()) {
    throw std::invalid_argument("vlm: the default wake length needs R > 0, Omega != 0, dt > 0, diameters > 0, a "
                                "non-zero axis and a finite free stream");
  }
  const Eigen::Vector3d axis = in.axis.normalized();
  const Eigen::Vector3d in_plane = in.free_stream - in.free_stream.dot(axis) * axis;
  const double length = in.diameters * 2.0 * in.radius;  // m
  RotorWakeLength out;
  out.advance_ratio = in_plane.norm() / (omega * in.radius);
  out.axial = out.advance_ratio < kAxialAdvanceRatio;
  char line[256];
  if (out.axial) {
    const double rows_per_revolution = 2.0 * std::numbers::pi / (omega * in.dt);
    out.max_wake_rows = static_cast<int>(std::ceil(kNearWakeRevolutions * rows_per_revolution)) + 1;
    out.far_wake_revolutions = 1.0;
    out.far_wake_min_depth = length;
    out.far_wake_max_revolutions = 200.0;
    std::snprintf(line, sizeof line,
                  "default wake (hover/axial flight, mu %.3g): %.0f revolutions of near wake (%d node rows), then a "
                  "helical far wake to %.4g m (%.3g diameters) below the disk",
                  out.advance_ratio, kNearWakeRevolutions, out.max_wake_rows, length, in.diameters);
  } else {
    out.max_wake_age = length / in.free_stream.norm();
    std::snprintf(line, sizeof line,
                  "default wake (edgewise flight, mu %.3g): cut at an age of %.4g s (%.3g revolutions), when the free "
                  "stream has carried it %.4g m (%.3g diameters)",
                  out.advance_ratio, out.max_wake_age, out.max_wake_age * omega / (2.0 * std::numbers::pi), length,
                  in.diameters);
  }
  out.description = line;
  return out;
}

}  // namespace swashplate::vlm
