#include "solvers/structure/rotation.hpp"

#include <array>
#include <cmath>

namespace swashplate::structure {

namespace {

// Below this angle the closed forms lose digits to cancellation (the worst one, c2 below, has a
// numerator of order phi^5); the even series to phi^16 is exact to round-off there (next term
// < 1e-21 at phi = 0.5). Coefficients generated with sympy.
constexpr double kSeriesAngle = 0.5;

using Series = std::array<double, 9>;
constexpr Series kSinc{1, -0.16666666666666666, 0.0083333333333333332, -0.00019841269841269841, 2.7557319223985893e-06, -2.505210838544172e-08, 1.6059043836821613e-10, -7.6471637318198164e-13, 2.8114572543455206e-15};  // sin(phi)/phi
constexpr Series kA{0.5, -0.041666666666666664, 0.0013888888888888889, -2.4801587301587302e-05, 2.7557319223985888e-07, -2.08767569878681e-09, 1.1470745597729725e-11, -4.7794773323873853e-14, 1.5619206968586225e-16};     // (1 - cos phi)/phi^2
constexpr Series kB{0.16666666666666666, -0.0083333333333333332, 0.00019841269841269841, -2.7557319223985893e-06, 2.505210838544172e-08, -1.6059043836821613e-10, 7.6471637318198164e-13, -2.8114572543455206e-15, 8.2206352466243295e-18};     // (phi - sin phi)/phi^3
constexpr Series kC1{-0.083333333333333329, 0.0055555555555555558, -0.00014880952380952382, 2.2045855379188711e-06, -2.08767569878681e-08, 1.376489471727567e-10, -6.6912682653423392e-13, 2.499073114973796e-15, -7.398571721961897e-18};    // a'(phi)/phi
constexpr Series kC2{-0.016666666666666666, 0.00079365079365079365, -1.6534391534391536e-05, 2.0041686708353376e-07, -1.6059043836821615e-09, 9.1765964781837793e-12, -3.936040156083729e-14, 1.3153016394598927e-16, -3.5231293914104271e-19};    // b'(phi)/phi
constexpr Series kE1{0.011111111111111112, -0.0005952380952380953, 1.3227513227513228e-05, -1.670140559029448e-07, 1.376489471727567e-09, -8.029521918410807e-12, 3.498702360963315e-14, -1.1837714755139035e-16, 3.2028449012822063e-19};  // c1'(phi)/phi
constexpr Series kE2{0.0015873015873015873, -6.613756613756614e-05, 1.2025012025012026e-06, -1.2847235069457292e-08, 9.17659647818378e-11, -4.723248187300475e-13, 1.8414222952438498e-15, -5.6370070262566834e-18, 1.3925412614270462e-20};  // c2'(phi)/phi
constexpr Series kG{0.083333333333333329, 0.0013888888888888889, 3.3068783068783071e-05, 8.2671957671957675e-07, 2.08767569878681e-08, 5.2841901386874932e-10, 1.3382536530684679e-11, 3.3896802963225827e-13, 8.5860620562778452e-15};     // (1 - (phi/2) cot(phi/2))/phi^2

double evalSeries(const Series& c, double p2) {
  double r = c.back();
  for (std::size_t k = c.size() - 1; k-- > 0;) r = r * p2 + c[k];
  return r;
}

struct TangentCoefficients {
  double a;  // (1 - cos phi)/phi^2
  double b;  // (phi - sin phi)/phi^3
};

TangentCoefficients tangentCoefficients(double phi) {
  const double p2 = phi * phi;
  if (phi < kSeriesAngle) return {evalSeries(kA, p2), evalSeries(kB, p2)};
  const double sh = std::sin(0.5 * phi);
  // 1 - cos(phi) = 2 sin^2(phi/2): no cancellation.
  return {2.0 * sh * sh / p2, (phi - std::sin(phi)) / (p2 * phi)};
}

// Coefficients of T and of its first and second derivatives: with A = (1 - cos phi)/phi^2 and
// B = (phi - sin phi)/phi^3, grad A = c1 psi, grad B = c2 psi, hess A = c1 I + e1 psi psi^T,
// hess B = c2 I + e2 psi psi^T (the series, exact in the derivatives too, below kSeriesAngle).
struct DerivativeCoefficients {
  double a, b, c1, c2, e1, e2;
};

DerivativeCoefficients derivativeCoefficients(double phi, bool second) {
  const TangentCoefficients k = tangentCoefficients(phi);
  DerivativeCoefficients d{k.a, k.b, 0.0, 0.0, 0.0, 0.0};
  const double p2 = phi * phi;
  if (phi < kSeriesAngle) {
    d.c1 = evalSeries(kC1, p2);
    d.c2 = evalSeries(kC2, p2);
    if (second) {
      d.e1 = evalSeries(kE1, p2);
      d.e2 = evalSeries(kE2, p2);
    }
    return d;
  }
  const double sn = std::sin(phi);
  const double cs = std::cos(phi);
  const double p4 = p2 * p2;
  d.c1 = (phi * sn - 2.0 + 2.0 * cs) / p4;
  d.c2 = (3.0 * sn - 2.0 * phi - phi * cs) / (p4 * phi);
  if (second) {
    d.e1 = (phi * cs - sn) / (p4 * phi) - 4.0 * d.c1 / p2;
    d.e2 = (2.0 * cs - 2.0 + phi * sn) / (p4 * p2) - 5.0 * d.c2 / p2;
  }
  return d;
}

// Hessian in psi of the scalar p . T(psi) b. With c = b x p and
// q(psi) = (p.psi)(b.psi) - (psi.psi)(p.b):  p.T b = p.b + A psi.c + B q.
Mat3 bilinearTangentHessian(const Vec3& psi, const DerivativeCoefficients& d, const Vec3& p, const Vec3& b) {
  const Vec3 c = b.cross(p);
  const double pb = p.dot(b);
  const double q = p.dot(psi) * b.dot(psi) - psi.squaredNorm() * pb;
  const Vec3 gq = p * b.dot(psi) + b * p.dot(psi) - 2.0 * pb * psi;
  const Mat3 ppt = psi * psi.transpose();
  const double pc = psi.dot(c);
  Mat3 h = (pc * d.c1 + q * d.c2 - 2.0 * d.b * pb) * Mat3::Identity() + (pc * d.e1 + q * d.e2) * ppt;
  h.noalias() += d.c1 * (psi * c.transpose() + c * psi.transpose());
  h.noalias() += d.c2 * (psi * gq.transpose() + gq * psi.transpose());
  h.noalias() += d.b * (p * b.transpose() + b * p.transpose());
  return h;
}

// d I + k skew(p) + q p p^T, entry by entry: skew(p)^2 = p p^T - |p|^2 I, so every operator of
// the form I + x skew(p) + y skew(p)^2 needs no 3 x 3 product (the rotation kernels are the
// residual's hot path).
Mat3 combine(const Vec3& p, double d, double k, double q) {
  const double x = p.x();
  const double y = p.y();
  const double z = p.z();
  const double qxy = q * x * y;
  const double qxz = q * x * z;
  const double qyz = q * y * z;
  Mat3 m;
  m << d + q * x * x, qxy - k * z, qxz + k * y,  //
      qxy + k * z, d + q * y * y, qyz - k * x,   //
      qxz - k * y, qyz + k * x, d + q * z * z;
  return m;
}

}  // namespace

RotationCoefficients rotationCoefficients(double phi) {
  const double p2 = phi * phi;
  if (phi < kSeriesAngle) return {evalSeries(kSinc, p2), evalSeries(kA, p2), evalSeries(kB, p2), evalSeries(kG, p2)};
  // sin and cos of the half angle only (one sincos): sin phi = 2 sh ch, 1 - cos phi = 2 sh^2.
  const double sh = std::sin(0.5 * phi);
  const double ch = std::cos(0.5 * phi);
  const double sn = 2.0 * sh * ch;
  return {sn / phi, 2.0 * sh * sh / p2, (phi - sn) / (p2 * phi), (1.0 - 0.5 * phi * ch / sh) / p2};
}

Mat3 rotationOperator(const Vec3& p, double x, double y) { return combine(p, 1.0 - y * p.squaredNorm(), x, y); }

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

Vec3 axial(const Mat3& m) {
  return 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Mat3 expMap(const Vec3& psi) {
  const double p2 = psi.squaredNorm();
  const double phi = std::sqrt(p2);
  const double s = phi < kSeriesAngle ? evalSeries(kSinc, p2) : std::sin(phi) / phi;
  const double c = tangentCoefficients(phi).a;
  return combine(psi, 1.0 - c * p2, s, c);  // I + s K + c K^2
}

Vec4 quaternionFromMatrix(const Mat3& r) {
  // Shepperd: pivot on the largest of (trace, diagonal) so the square root is never of a small
  // number; this is what keeps logMap accurate at phi close to pi.
  const double tr = r.trace();
  Vec4 q;
  if (tr >= r(0, 0) && tr >= r(1, 1) && tr >= r(2, 2)) {
    const double w4 = 2.0 * std::sqrt(1.0 + tr);
    q << 0.25 * w4, (r(2, 1) - r(1, 2)) / w4, (r(0, 2) - r(2, 0)) / w4, (r(1, 0) - r(0, 1)) / w4;
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const double x4 = 2.0 * std::sqrt(1.0 + 2.0 * r(0, 0) - tr);
    q << (r(2, 1) - r(1, 2)) / x4, 0.25 * x4, (r(0, 1) + r(1, 0)) / x4, (r(0, 2) + r(2, 0)) / x4;
  } else if (r(1, 1) >= r(2, 2)) {
    const double y4 = 2.0 * std::sqrt(1.0 + 2.0 * r(1, 1) - tr);
    q << (r(0, 2) - r(2, 0)) / y4, (r(0, 1) + r(1, 0)) / y4, 0.25 * y4, (r(1, 2) + r(2, 1)) / y4;
  } else {
    const double z4 = 2.0 * std::sqrt(1.0 + 2.0 * r(2, 2) - tr);
    q << (r(1, 0) - r(0, 1)) / z4, (r(0, 2) + r(2, 0)) / z4, (r(1, 2) + r(2, 1)) / z4, 0.25 * z4;
  }
  if (q(0) < 0.0) q = -q;
  return q / q.norm();
}

Mat3 matrixFromQuaternion(const Vec4& qIn) {
  const Vec4 q = qIn / qIn.norm();
  const double w = q(0);
  const Vec3 v = q.tail<3>();
  return (w * w - v.squaredNorm()) * Mat3::Identity() + 2.0 * v * v.transpose() + 2.0 * w * skew(v);
}

Vec3 logMap(const Mat3& r) {
  // psi depends on the quaternion only through v/|v| and atan2(|v|, w), both invariant under a
  // positive scaling of q: in Shepperd's trace branch (angles up to at least 2 pi/3, all the beam's
  // element rotations) 4 w q = (1 + tr, r21 - r12, r02 - r20, r10 - r01) needs no square root and
  // no division.
  const double tr = r.trace();
  if (tr >= r(0, 0) && tr >= r(1, 1) && tr >= r(2, 2)) {
    const double w = 1.0 + tr;  // 4 w^2 > 0
    const Vec3 v(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
    const double s2 = v.squaredNorm();
    if (s2 < 1e-12 * w * w) {
      // sin(phi/2)/cos(phi/2) < 1e-6: atan2(s, w)/s = (1/w)(1 - s^2/(3 w^2) + ...).
      return (2.0 / w) * (1.0 - s2 / (3.0 * w * w)) * v;
    }
    const double s = std::sqrt(s2);
    return (2.0 * std::atan2(s, w) / s) * v;
  }
  const Vec4 q = quaternionFromMatrix(r);
  const Vec3 v = q.tail<3>();
  const double s = v.norm();   // sin(phi/2)
  const double w = q(0);       // cos(phi/2) >= 0, so phi in [0, pi]
  if (s < 1e-6) {
    // atan2(s, w)/s = (1/w)(1 - s^2/(3 w^2) + ...); w ~ 1 here.
    return (2.0 / w) * (1.0 - s * s / (3.0 * w * w)) * v;
  }
  return (2.0 * std::atan2(s, w) / s) * v;
}

Mat3 tangentOperator(const Vec3& psi) {
  const double p2 = psi.squaredNorm();
  const TangentCoefficients k = tangentCoefficients(std::sqrt(p2));
  return combine(psi, 1.0 - k.b * p2, k.a, k.b);  // I + A K + B K^2
}

void expMapAndTangent(const Vec3& psi, Mat3& rotation, Mat3& tangent) {
  const double p2 = psi.squaredNorm();
  const double phi = std::sqrt(p2);
  const double s = phi < kSeriesAngle ? evalSeries(kSinc, p2) : std::sin(phi) / phi;
  const TangentCoefficients k = tangentCoefficients(phi);
  rotation = combine(psi, 1.0 - k.a * p2, s, k.a);
  tangent = combine(psi, 1.0 - k.b * p2, k.a, k.b);
}

Mat3 tangentOperatorInverse(const Vec3& psi) {
  const double phi = psi.norm();
  double g = 0.0;
  if (phi < kSeriesAngle) {
    g = evalSeries(kG, phi * phi);
  } else {
    const double half = 0.5 * phi;
    g = (1.0 - half * std::cos(half) / std::sin(half)) / (phi * phi);
  }
  return combine(psi, 1.0 - g * phi * phi, -0.5, g);  // I - K/2 + g K^2
}

Mat3 tangentOperatorDerivative(const Vec3& psi, const Vec3& a) {
  const double phi = psi.norm();
  const TangentCoefficients k = tangentCoefficients(phi);
  // c1 = a'(phi)/phi, c2 = b'(phi)/phi, so that d(a)[a] = c1 (psi . a).
  double c1 = 0.0;
  double c2 = 0.0;
  if (phi < kSeriesAngle) {
    c1 = evalSeries(kC1, phi * phi);
    c2 = evalSeries(kC2, phi * phi);
  } else {
    const double sn = std::sin(phi);
    const double cs = std::cos(phi);
    const double p4 = phi * phi * phi * phi;
    c1 = (phi * sn - 2.0 + 2.0 * cs) / p4;
    c2 = (3.0 * sn - 2.0 * phi - phi * cs) / (p4 * phi);
  }
  const double pa = psi.dot(a);
  const Mat3 p = skew(psi);
  const Mat3 sa = skew(a);
  return c1 * pa * p + k.a * sa + c2 * pa * p * p + k.b * (sa * p + p * sa);
}

Mat3 tangentOperatorJacobian(const Vec3& psi, const Vec3& b) {
  // dT[a] b = c1 (psi.a) psi x b + A a x b + c2 (psi.a) psi x (psi x b)
  //         + B (a x (psi x b) + psi x (a x b)), rearranged as a matrix acting on a.
  const DerivativeCoefficients d = derivativeCoefficients(psi.norm(), false);
  const Vec3 pb = psi.cross(b);
  const Mat3 sp = skew(psi);
  const Mat3 sb = skew(b);
  Mat3 j = (d.c1 * pb + d.c2 * psi.cross(pb)) * psi.transpose();
  j.noalias() -= d.a * sb + d.b * (skew(pb) + sp * sb);
  return j;
}

Mat3 tangentOperatorSecondDerivative(const Vec3& psi, const Vec3& a, const Vec3& b) {
  // Row r of Q is (hess_psi (e_r . T(psi) b)) a: the Hessian is symmetric.
  const DerivativeCoefficients d = derivativeCoefficients(psi.norm(), true);
  Mat3 q;
  for (int r = 0; r < 3; ++r) {
    q.row(r) = (bilinearTangentHessian(psi, d, Vec3::Unit(r), b) * a).transpose();
  }
  return q;
}

Vec3 composeRotationVectors(const Vec3& a, const Vec3& b) { return logMap(expMap(a) * expMap(b)); }

Mat3 applySpatialIncrement(const Mat3& r, const Vec3& dtheta) { return expMap(dtheta) * r; }

}  // namespace swashplate::structure
