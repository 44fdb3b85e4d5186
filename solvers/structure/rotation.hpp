#pragma once
// SO(3) kinematics for the structural solver: the ONLY place where rotation math lives.
//
// Conventions (used consistently by every element and solver in this folder):
//  * A rotation is a 3x3 orthogonal matrix R mapping material (body) components to spatial ones.
//  * A rotation vector psi = phi * n (angle phi, unit axis n) parametrizes R = exp(skew(psi)).
//  * Variations and Newton increments are SPATIAL: R <- exp(skew(dtheta)) * R, i.e.
//    dR * R^T = skew(dtheta).
//  * The tangent operator T(psi) maps parameter variations to spatial rotation increments:
//      d(exp(psi)) * exp(psi)^T = skew(T(psi) * dpsi),
//    and the material one is T(psi)^T = T(-psi): exp(psi)^T * d(exp(psi)) = skew(T(psi)^T dpsi).
//  * Euler angles are deliberately absent: they are singular and order dependent.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace swashplate::structure {

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Vec4 = Eigen::Matrix<double, 4, 1>;

// skew(a) * b == a.cross(b).
Mat3 skew(const Vec3& a);

// Inverse of skew for the skew-symmetric part of m: axial(skew(a)) == a.
Vec3 axial(const Mat3& m);

// Exponential map (Rodrigues); Taylor series below a small angle so it stays accurate near zero.
Mat3 expMap(const Vec3& psi);

// Logarithm: returns psi with |psi| <= pi. Goes through a quaternion (Shepperd) so it is robust
// near pi, where the skew part of R vanishes and the naive formula loses the axis.
Vec3 logMap(const Mat3& r);

// Tangent operator T(psi) = I + (1 - cos phi)/phi^2 skew(psi) + (phi - sin phi)/phi^3 skew(psi)^2.
Mat3 tangentOperator(const Vec3& psi);

// exp(psi) and T(psi) together, sharing the trigonometry (the beam's Gauss points need both).
void expMapAndTangent(const Vec3& psi, Mat3& rotation, Mat3& tangent);

// T(psi)^-1 = I - skew(psi)/2 + (1 - (phi/2) cot(phi/2))/phi^2 skew(psi)^2; singular at phi = 2 pi.
Mat3 tangentOperatorInverse(const Vec3& psi);

// Directional derivative of T: returns D such that (dT(psi)[a]) * b == D * b, where
// dT(psi)[a] = d/de T(psi + e a) at e = 0. Needed for the variation of beam curvatures.
Mat3 tangentOperatorDerivative(const Vec3& psi, const Vec3& a);

// The same derivative as a matrix acting on the direction: dT(psi)[a] b == J * a with
// J = tangentOperatorJacobian(psi, b). Since T(psi)^T = T(-psi), (dT(psi)[a])^T m == -J(-psi, m) a.
Mat3 tangentOperatorJacobian(const Vec3& psi, const Vec3& b);

// Second derivative of T: d/de (dT(psi + e q)[a] b) at e = 0 == Q * q, Q symmetric in the roles of
// a and q. Needed for the consistent tangent of beam curvatures.
Mat3 tangentOperatorSecondDerivative(const Vec3& psi, const Vec3& a, const Vec3& b);

// The scalar coefficients of the operators above at the angle phi = |psi| (series below the same
// small angle as the matrix functions, so they agree with them to round-off): with K = skew(psi),
//   exp(psi) = I + sinc K + a K^2,  T(psi) = I + a K + b K^2,  T(psi)^-1 = I - K/2 + g K^2.
// Every such operator is a polynomial in K, so products of them (also at psi/2: skew(psi/2) = K/2)
// commute and can be applied to vectors without forming a 3 x 3 matrix (applyRotationOperator):
// the two-node beam's residual does this.
struct RotationCoefficients {
  double sinc = 1.0;  // sin(phi)/phi
  double a = 0.5;     // (1 - cos phi)/phi^2
  double b = 1.0 / 6.0;   // (phi - sin phi)/phi^3
  double g = 1.0 / 12.0;  // (1 - (phi/2) cot(phi/2))/phi^2
};
RotationCoefficients rotationCoefficients(double phi);

// I + x skew(p) + y skew(p)^2, formed entry by entry (no 3 x 3 products).
Mat3 rotationOperator(const Vec3& p, double x, double y);

// (I + x skew(p) + y skew(p)^2) v, applied: two cross products.
inline Vec3 applyRotationOperator(const Vec3& p, double x, double y, const Vec3& v) {
  const Vec3 c = p.cross(v);
  return v + x * c + y * p.cross(c);
}

// Composition of rotation vectors: log(exp(a) * exp(b)).
Vec3 composeRotationVectors(const Vec3& a, const Vec3& b);

// Spatial incremental update used by Newton: exp(dtheta) * r (orthogonal to round-off).
Mat3 applySpatialIncrement(const Mat3& r, const Vec3& dtheta);

// Unit quaternion (w, x, y, z) <-> rotation matrix. The quaternion returned has w >= 0.
Vec4 quaternionFromMatrix(const Mat3& r);
Mat3 matrixFromQuaternion(const Vec4& q);

}  // namespace swashplate::structure
