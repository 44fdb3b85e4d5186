#include "solvers/structure/inertia.hpp"

namespace swashplate::structure {

PointMass::PointMass(const Mat6& materialMass)
    : m(materialMass(0, 0)),
      // m skew(xi) sits in the lower-left block; recover m xi from it.
      mxi(axial(materialMass.block<3, 3>(3, 0))),
      j0(materialMass.block<3, 3>(3, 3)) {}

void pointInertia(const Mat6& materialMass, const Mat3& rotation, const Vec6& v6, const Vec6& a6,
                  const Vec3& gravity, bool tangent, PointInertia& out) {
  const PointMass pm(materialMass);
  pointInertiaForce(pm, rotation, v6, a6, gravity, out.force, out.kineticEnergy);
  if (!tangent) return;
  const double m = pm.m;
  const Vec3 meta = rotation * pm.mxi;
  const Vec3 w = v6.tail<3>();
  const Vec3 a = a6.head<3>() - gravity;
  const Vec3 alpha = a6.tail<3>();
  const Vec3 jw = rotation * (pm.j0 * (rotation.transpose() * w));
  const Vec3 ja = rotation * (pm.j0 * (rotation.transpose() * alpha));
  const Mat3 j = rotation * pm.j0 * rotation.transpose();
  const Mat3 sMeta = skew(meta);
  const Mat3 sW = skew(w);
  out.mass.block<3, 3>(0, 0) = m * Mat3::Identity();
  out.mass.block<3, 3>(0, 3) = -sMeta;
  out.mass.block<3, 3>(3, 0) = sMeta;
  out.mass.block<3, 3>(3, 3) = j;
  out.gyroscopic.setZero();
  out.gyroscopic.block<3, 3>(0, 3) = -(skew(w.cross(meta)) + sW * sMeta);
  out.gyroscopic.block<3, 3>(3, 3) = sW * j - skew(jw);
  // Rotating the body moves eta (d eta = -skew(eta) dtheta) and J (dJ = [skew(dtheta), J]).
  out.stiffness.setZero();
  out.stiffness.block<3, 3>(0, 3) = -(skew(alpha) + sW * sW) * sMeta;
  out.stiffness.block<3, 3>(3, 3) = skew(a) * sMeta - skew(ja) + j * skew(alpha) +
                                    sW * (j * sW - skew(jw));
}

Mat6 RigidBody::materialMass() const {
  Mat6 m0 = Mat6::Zero();
  const Mat3 sc = skew(offset);
  m0.block<3, 3>(0, 0) = mass * Mat3::Identity();
  m0.block<3, 3>(0, 3) = -mass * sc;
  m0.block<3, 3>(3, 0) = mass * sc;
  m0.block<3, 3>(3, 3) = inertia - mass * sc * sc;  // J_node = J_c + m (c.c I - c c^T)
  return m0;
}

}  // namespace swashplate::structure
