#pragma once
// Joints as scaled Lagrange-multiplier constraints, and the time functions that drive them.
//
// A joint connects node A (or the ground, nodeA = -1: identity frame at the origin) to node B.
// Its equations, in the order the multipliers are numbered:
//   position (all types):  x_B - x_A - R_A d = 0, d = B's reference offset seen in A's frame;
//   Clamp:                 log(R_A^T R_B C0^T) = 0                      (3 more, C0 = reference
//                                                                        relative rotation)
//   Revolute, free:        (R_A t_k) . (R_B C0^T n) = 0, k = 1, 2     (axis n in A's material
//                                                                        frame, t_k normal to it)
//   Revolute, driven:      log(exp(-phi(t) n) R_A^T R_B C0^T) = 0     (3 more)
//   Spherical:             position only.
// The relative rotation phi of a revolute is an explicit, unwrapped quantity (jointAngle) so it can
// be read as a sensor or prescribed by a TimeFunction (rotor speed, pitch).
// Scaling (Bauchau; Bottasso, Bauchau & Cardona): the constraint rows and the multiplier columns
// are multiplied by a factor s of the order of the iteration matrix entries, so the saddle-point
// Jacobian is well conditioned; the physical reaction is s * lambda.
#include "solvers/structure/rotation.hpp"

#include <functional>
#include <optional>

namespace swashplate::structure {

struct TimeFunction {
  std::function<double(double)> value;
  std::function<double(double)> rate;
  std::function<double(double)> acceleration;

  // phi(t) = phi0 + omega t.
  static TimeFunction constantRate(double phi0, double omega) {
    return {[=](double t) { return phi0 + omega * t; }, [=](double) { return omega; },
            [](double) { return 0.0; }};
  }
  static TimeFunction constant(double phi0) { return constantRate(phi0, 0.0); }
};

enum class JointType { Clamp, Spherical, Revolute };

struct JointSpec {
  JointType type = JointType::Clamp;
  int nodeA = -1;  // -1: ground
  int nodeB = 0;
  Vec3 axis = Vec3::UnitZ();  // revolute axis in A's reference material frame (ground: spatial)
  std::optional<TimeFunction> driver;  // revolute only: prescribed relative rotation phi(t)
};

}  // namespace swashplate::structure
