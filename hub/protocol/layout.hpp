// Fixed per-node layouts of the flat sequence<double> payloads (idl/swashplate.idl, docs/FRAMES.md).
#pragma once

#include <cstddef>

namespace swashplate::protocol {

// SurfaceKinematics: per station, all in the inertial frame.
namespace kinematics {
inline constexpr std::size_t kPosition = 0;             // m (3)
inline constexpr std::size_t kOrientation = 3;          // unit quaternion w, x, y, z (4): station -> inertial
inline constexpr std::size_t kVelocity = 7;             // m/s (3)
inline constexpr std::size_t kAngularVelocity = 10;     // rad/s (3)
inline constexpr std::size_t kAcceleration = 13;        // m/s^2 (3)
inline constexpr std::size_t kAngularAcceleration = 16; // rad/s^2 (3)
inline constexpr std::size_t kStride = 19;
}  // namespace kinematics

// SurfaceLoads: per node, inertial frame, at the node.
namespace loads {
inline constexpr std::size_t kForce = 0;   // N (3)
inline constexpr std::size_t kMoment = 3;  // N m (3)
inline constexpr std::size_t kStride = 6;
}  // namespace loads

}  // namespace swashplate::protocol
