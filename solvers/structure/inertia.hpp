#pragma once
// Inertial forces of a material point carrying a 6x6 sectional (or body) mass, in SPATIAL
// components, shared by the beam mass Gauss points and the rigid body element so both obey the
// same conventions.
//
// The material mass M0 maps material [v; omega] to material momenta and has the rigid-body form
//   M0 = [ m I, -m skew(xi) ; m skew(xi), J0 ]
// (xi: centre-of-mass offset, J0: inertia about the reference point, both material). With
// eta = R xi and J = R J0 R^T, the balance laws p' = F and h' + v x p = M give the inertial forces
//   f_lin = m a + m alpha x eta + m w x (w x eta)
//   f_rot = m eta x a + J alpha + w x (J w)
// (the v x p term cancels the convective part of h'). Gravity g enters as a -> a - g, which is the
// exact virtual work of the weight acting at the centre of mass.
#include "solvers/structure/beam_element.hpp"

namespace swashplate::structure {

struct PointInertia {
  Vec6 force = Vec6::Zero();      // [f_lin; f_rot], spatial
  Mat6 mass = Mat6::Zero();       // d f / d [a; alpha]
  Mat6 gyroscopic = Mat6::Zero(); // d f / d [v; w]
  Mat6 stiffness = Mat6::Zero();  // d f / d [dx; dtheta] (spatial rotation increment)
  double kineticEnergy = 0.0;
};

// v6 = [v; w] spatial velocity, a6 = [a; alpha] spatial acceleration. When `tangent` is false
// only force and kinetic energy are computed.
void pointInertia(const Mat6& materialMass, const Mat3& rotation, const Vec6& v6, const Vec6& a6,
                  const Vec3& gravity, bool tangent, PointInertia& out);

// The force and kinetic-energy part of pointInertia (the residual-only hot path), inline.
inline void pointInertiaForce(const PointMass& pm, const Mat3& rotation, const Vec6& v6, const Vec6& a6,
                              const Vec3& gravity, Vec6& force, double& kineticEnergy) {
  const Vec3 meta = rotation * pm.mxi;  // m eta
  const Vec3 v = v6.head<3>();
  const Vec3 w = v6.tail<3>();
  const Vec3 a = a6.head<3>() - gravity;
  const Vec3 alpha = a6.tail<3>();
  // J w = R (J0 (R^T w)): matrix-vector products only; the spatial J = R J0 R^T is formed for the
  // tangent alone.
  const Vec3 jw = rotation * (pm.j0 * (rotation.transpose() * w));
  const Vec3 ja = rotation * (pm.j0 * (rotation.transpose() * alpha));
  force.head<3>() = pm.m * a + alpha.cross(meta) + w.cross(w.cross(meta));
  force.tail<3>() = meta.cross(a) + ja + w.cross(jw);
  // Kinetic energy 1/2 V^T M V with the spatial mass.
  const Vec3 p = pm.m * v + w.cross(meta);
  const Vec3 h = meta.cross(v) + jw;
  kineticEnergy = 0.5 * (v.dot(p) + w.dot(h));
}

// Rigid body on a node: mass, centre-of-mass offset (node material frame) and the full inertia
// tensor about the centre of mass (node material frame).
struct RigidBody {
  int node = 0;
  double mass = 0.0;
  Vec3 offset = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
  // The 6x6 material mass about the node (parallel-axis theorem).
  Mat6 materialMass() const;
};

}  // namespace swashplate::structure
