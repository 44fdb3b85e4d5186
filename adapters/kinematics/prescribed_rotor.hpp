// Kinematics player (structure role, model "prescribed_rotor"): exact rigid-rotor motion of N
// blade surfaces (spin, collective and cyclic pitch, flap about an offset hinge, precone), so that
// aero servers can be run and tested without a structural model. The closed form is in
// idl/case.proto (message PrescribedRotor); frames in docs/FRAMES.md.
#pragma once

#include "hub/runtime/server.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace swashplate::adapters {

// The prescribed motion, angles in rad (the case gives degrees).
struct PrescribedRotorMotion {
  double omega = 0.0;      // rad/s, rotor speed about +z
  double azimuth_0 = 0.0;  // rad, azimuth of blade 0 at t = 0
  double theta_0 = 0.0;    // rad, collective
  double theta_1c = 0.0;   // rad, cosine cyclic
  double theta_1s = 0.0;   // rad, sine cyclic
  double hinge = 0.0;      // m, flap hinge offset from the shaft axis
  double beta_0 = 0.0;     // rad, precone + mean flap
  double beta_1c = 0.0;    // rad, cosine flap
  double beta_1s = 0.0;    // rad, sine flap
};

// Writes the 19 kinematics values (hub/protocol/layout.hpp) of the point `blade_point` (m, in the
// undeformed blade frame at psi = 0) of a blade at azimuth offset `blade_azimuth` (rad, 2 pi k / N)
// at time t (s) into out[0..18].
void prescribedRotorStation(const PrescribedRotorMotion& motion, double blade_azimuth, double t,
                            const Eigen::Vector3d& blade_point, double* out);

std::vector<protocol::Channel> prescribedRotorChannels();
std::unique_ptr<runtime::Server> makePrescribedRotor(const casefile::Case&, const casefile::Participant&);

}  // namespace swashplate::adapters
