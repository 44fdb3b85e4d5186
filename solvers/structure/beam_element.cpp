#include "solvers/structure/beam_element.hpp"

#include "solvers/structure/discrete_gradient.hpp"
#include "solvers/structure/inertia.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace swashplate::structure {

BeamSection diagonalSection(double ea, double ga2, double ga3, double gj, double ei2, double ei3,
                            double massPerLength, double i22, double i33) {
  BeamSection s;
  s.stiffness.diagonal() << ea, ga2, ga3, gj, ei2, ei3;
  s.mass.diagonal() << massPerLength, massPerLength, massPerLength, i22 + i33, i22, i33;
  return s;
}

template <int N>
struct BeamElement<N>::ElementKinematics {
  Mat3 rr;                             // reference rotation R_r
  std::array<Vec3, N> psi;             // local nodal rotations log(R_r^T R_i)
  std::array<Mat3, N> a;               // dtheta_r = sum a_j dtheta_j
  std::array<std::array<Mat3, N>, N> d;  // dpsi_i = sum_j d[i][j] dtheta_j
  std::array<Mat3, N> tinv;            // T(psi_i)^-1
  Mat3 halfTangent;                    // two nodes: T(phi/2)
  Mat3 phiTangentInverse;              // two nodes: T(phi)^-1
};

template <int N>
typename BeamElement<N>::GaussPoint BeamElement<N>::makePoint(double xi, double w, const States& ref) {
  GaussPoint gp;
  std::array<double, N> dxi{};
  if constexpr (N == 2) {
    gp.shape = {0.5 * (1.0 - xi), 0.5 * (1.0 + xi)};
    dxi = {-0.5, 0.5};
  } else {
    gp.shape = {0.5 * xi * (xi - 1.0), 1.0 - xi * xi, 0.5 * xi * (xi + 1.0)};
    dxi = {xi - 0.5, -2.0 * xi, xi + 0.5};
  }
  Vec3 tangent = Vec3::Zero();
  for (int i = 0; i < N; ++i) tangent += dxi[i] * ref[i].position;
  const double jac = tangent.norm();
  if (!(jac > 0.0)) throw std::invalid_argument("BeamElement: degenerate reference geometry");
  for (int i = 0; i < N; ++i) gp.dshape[i] = dxi[i] / jac;
  gp.weight = w * jac;
  return gp;
}

template <int N>
void BeamElement<N>::setInitialStrains(GaussPoint& gp, const States& ref) const {
  ElementKinematics ek;
  elementKinematics(ref, ek, false);
  PointKinematics pk;
  pointKinematics(ref, ek, gp, false, pk);
  gp.gamma0 = pk.gamma;
  gp.kappa0 = pk.kappa;
}

template <int N>
BeamElement<N>::BeamElement(const std::array<int, N>& nodes, const BeamSection& section,
                            const States& reference)
    : nodes_(nodes), section_(section), pointMass_(section.mass) {
  if constexpr (N == 2) {
    stiffnessPoints_[0] = makePoint(0.0, 2.0, reference);
    const double g = 1.0 / std::sqrt(3.0);
    massPoints_[0] = makePoint(-g, 1.0, reference);
    massPoints_[1] = makePoint(g, 1.0, reference);
  } else {
    const double g = 1.0 / std::sqrt(3.0);
    stiffnessPoints_[0] = makePoint(-g, 1.0, reference);
    stiffnessPoints_[1] = makePoint(g, 1.0, reference);
    const double h = std::sqrt(0.6);
    massPoints_[0] = makePoint(-h, 5.0 / 9.0, reference);
    massPoints_[1] = makePoint(0.0, 8.0 / 9.0, reference);
    massPoints_[2] = makePoint(h, 5.0 / 9.0, reference);
  }
  for (auto& gp : stiffnessPoints_) setInitialStrains(gp, reference);
  for (auto& gp : massPoints_) setInitialStrains(gp, reference);
  length_ = 0.0;
  for (const auto& gp : massPoints_) length_ += gp.weight;
}

template <int N>
void BeamElement<N>::elementKinematics(const States& s, ElementKinematics& ek, bool maps) const {
  // Reference rotation and its variation map dtheta_r = sum a_j dtheta_j.
  if constexpr (N == 2) {
    const Mat3& r0 = s[0].rotation;
    const Vec3 phi = logMap(r0.transpose() * s[1].rotation);
    Mat3 half;
    expMapAndTangent(0.5 * phi, half, ek.halfTangent);
    ek.rr = r0 * half;
    ek.phiTangentInverse = tangentOperatorInverse(phi);
    if (maps) {
      // d(phi) = T(phi)^-1 R_0^T (dtheta_1 - dtheta_0); dtheta_r = dtheta_0 + R_0 T(phi/2) d(phi)/2.
      const Mat3 b = 0.5 * r0 * ek.halfTangent * ek.phiTangentInverse * r0.transpose();
      ek.a[0] = Mat3::Identity() - b;
      ek.a[1] = b;
    }
    // R_r^T R_0 = exp(-phi/2), R_r^T R_1 = exp(phi/2): the local rotations need no logarithm, and
    // T(-psi)^-1 = T(psi)^-T.
    ek.psi[0] = -0.5 * phi;
    ek.psi[1] = 0.5 * phi;
    ek.tinv[1] = tangentOperatorInverse(ek.psi[1]);
    ek.tinv[0] = ek.tinv[1].transpose();
  } else {
    ek.rr = s[1].rotation;
    ek.a[0].setZero();
    ek.a[1].setIdentity();
    ek.a[2].setZero();
    const Mat3 rrt = ek.rr.transpose();
    for (int i = 0; i < N; ++i) {
      ek.psi[i] = i == 1 ? Vec3::Zero() : logMap(rrt * s[i].rotation);
      ek.tinv[i] = tangentOperatorInverse(ek.psi[i]);
    }
  }
  if (!maps) return;
  const Mat3 rrt = ek.rr.transpose();
  for (int i = 0; i < N; ++i) {
    // dpsi_i = T(psi_i)^-1 R_r^T (dtheta_i - dtheta_r)
    const Mat3 ti = ek.tinv[i] * rrt;
    for (int j = 0; j < N; ++j) {
      ek.d[i][j] = -ti * ek.a[j];
      if (i == j) ek.d[i][j] += ti;
    }
  }
}

template <int N>
Mat3 BeamElement<N>::pointRotation(const ElementKinematics& ek, const GaussPoint& gp) const {
  Vec3 psi = Vec3::Zero();
  for (int i = 0; i < N; ++i) psi += gp.shape[i] * ek.psi[i];
  return ek.rr * expMap(psi);
}

template <int N>
void BeamElement<N>::pointKinematics(const States& s, const ElementKinematics& ek, const GaussPoint& gp,
                                     bool variations, PointKinematics& pk) const {
  Vec3& psi = pk.psi;
  Vec3& dpsi = pk.dpsi;  // psi'
  psi.setZero();
  dpsi.setZero();
  pk.dx.setZero();
  for (int i = 0; i < N; ++i) {
    psi += gp.shape[i] * ek.psi[i];
    dpsi += gp.dshape[i] * ek.psi[i];
    pk.dx += gp.dshape[i] * s[i].position;
  }
  const Mat3& t = pk.t;
  if (psi.isZero(0.0)) {
    // The two-node element's only stiffness point (psi = (psi_0 + psi_1)/2 = 0 exactly).
    pk.t.setIdentity();
    pk.rotation = ek.rr;
  } else {
    Mat3 local;
    expMapAndTangent(psi, local, pk.t);
    pk.rotation = ek.rr * local;
  }
  pk.gamma = pk.rotation.transpose() * pk.dx;
  pk.kappa = t.transpose() * dpsi;
  if (!variations) return;
  // dtheta  = dtheta_r + R_r T(psi) dpsi(s)
  // dtheta' = R_r (dT(psi)[psi'] dpsi(s) + T(psi) dpsi'(s))
  pk.dt = tangentOperatorDerivative(psi, dpsi);
  const Mat3 rt = ek.rr * t;
  const Mat3 rdt = ek.rr * pk.dt;
  for (int j = 0; j < N; ++j) {
    Mat3 sumN = Mat3::Zero();
    Mat3 sumDn = Mat3::Zero();
    for (int i = 0; i < N; ++i) {
      sumN += gp.shape[i] * ek.d[i][j];
      sumDn += gp.dshape[i] * ek.d[i][j];
    }
    pk.g[j] = ek.a[j] + rt * sumN;
    pk.h[j] = rdt * sumN + rt * sumDn;
  }
}

template <int N>
void BeamElement<N>::referenceMapTransposeTimes(const States& s, const ElementKinematics& ek, const Vec3& w,
                                                std::array<Vec3, N>& out) const {
  if constexpr (N == 2) {
    // b^T w = R_0 T(phi)^-T T(phi/2)^T R_0^T w / 2, a_0 = I - b.
    const Mat3& r0 = s[0].rotation;
    out[1] = 0.5 * (r0 * (ek.phiTangentInverse.transpose() * (ek.halfTangent.transpose() * (r0.transpose() * w))));
    out[0] = w - out[1];
  } else {
    out[0].setZero();
    out[1] = w;
    out[2].setZero();
  }
}

template <int N>
void BeamElement<N>::internalForces(const States& s, VecE& f) const {
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  internalForcesWith(s, ek, f);
}

template <int N>
double BeamElement<N>::internalAndInertialForces(const States& s, const NodeVectors& vel,
                                                 const NodeVectors& acc, const Vec3& gravity, VecE& f,
                                                 VecE& fInternal) const {
  if constexpr (N == 2) return twoNodeForces(s, vel, acc, gravity, f, fInternal);
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  internalForcesWith(s, ek, fInternal);
  const double kinetic = inertialForcesWith(s, ek, vel, acc, gravity, 0.0, 0.0, f, nullptr);
  f += fInternal;
  return kinetic;
}

template <int N>
double BeamElement<N>::twoNodeForces(const States& s, const NodeVectors& vel, const NodeVectors& acc,
                                     const Vec3& gravity, VecE& f, VecE& fInternal) const {
  if constexpr (N == 2) {
    // Local rotation phi = log(R_0^T R_1), K = skew(phi); psi_0 = -phi/2, psi_1 = phi/2 (elementKinematics).
    const Mat3& r0 = s[0].rotation;
    const Vec3 phi = logMap(r0.transpose() * s[1].rotation);
    const double angle = phi.norm();
    const RotationCoefficients full = rotationCoefficients(angle);
    const RotationCoefficients half = rotationCoefficients(0.5 * angle);
    // In K: exp(phi/2) = I + (sinc/2) K + (a/4) K^2, T(phi/2) = I + (a/2) K + (b/4) K^2,
    // T(phi/2)^-1 = I - K/4 + (g/4) K^2, T(phi)^-1 = I - K/2 + g K^2 (transposes: K -> -K).
    const Mat3 rr = r0 * rotationOperator(phi, 0.5 * half.sinc, 0.25 * half.a);  // R_r

    // Stiffness point (psi = 0 there: T = I, R = R_r), as internalForcesWith.
    const GaussPoint& sp = stiffnessPoints_[0];
    const Vec3 dx = sp.dshape[0] * s[0].position + sp.dshape[1] * s[1].position;
    const Vec3 dpsi = sp.dshape[0] * (-0.5 * phi) + sp.dshape[1] * (0.5 * phi);
    const Vec3 gamma = rr.transpose() * dx;
    Vec6 strain;
    strain << gamma - sp.gamma0, dpsi - sp.kappa0;
    const Vec6 stress = section_.stiffness * strain;
    const Vec3 nl = stress.head<3>();  // material force resultant
    const Vec3 ml = stress.tail<3>();  // material moment resultant
    const Vec3 n = rr * nl;
    const Vec3 vl = nl.cross(gamma);  // R_r^T (n x x')
    const Vec3 fa = vl + 0.5 * ml.cross(dpsi);
    const double w = sp.weight;
    const Vec3 fl0 = (w * sp.shape[0]) * fa + (w * sp.dshape[0]) * ml;
    const Vec3 fl1 = (w * sp.shape[1]) * fa + (w * sp.dshape[1]) * ml;
    // p_i = T(psi_i)^-T fl_i: T(psi_0)^-T = T(phi/2)^-1, T(psi_1)^-T = T(phi/2)^-T.
    const Vec3 p0 = applyRotationOperator(phi, -0.25, 0.25 * half.g, fl0);
    const Vec3 p1 = applyRotationOperator(phi, 0.25, 0.25 * half.g, fl1);
    // The reference rotation's share: b^T w = R_0 T(phi)^-T T(phi/2)^T R_0^T w / 2 with
    // w = R_r wl; R_0^T R_r = exp(phi/2) commutes with both operators, so b^T w = R_r u / 2.
    const Vec3 wl = w * vl - p0 - p1;
    const Vec3 u = applyRotationOperator(phi, 0.5, full.g, applyRotationOperator(phi, -0.5 * half.a, 0.25 * half.b, wl));
    fInternal.template segment<3>(0) = (w * sp.dshape[0]) * n;
    fInternal.template segment<3>(6) = (w * sp.dshape[1]) * n;
    fInternal.template segment<3>(3) = rr * (p0 + wl - 0.5 * u);
    fInternal.template segment<3>(9) = rr * (p1 + 0.5 * u);

    // Mass points at xi = -+1/sqrt(3): psi = xi phi/2, so the second point's local rotation is the
    // first one's transpose (as inertialForcesWith).
    const GaussPoint& m1 = massPoints_[1];
    const double xi = m1.shape[1] - m1.shape[0];
    const RotationCoefficients c = rotationCoefficients(0.5 * xi * angle);
    const Mat3 local = rotationOperator(phi, 0.5 * xi * c.sinc, 0.25 * xi * xi * c.a);  // exp(xi phi/2)
    f.setZero();
    double kinetic = 0.0;
    for (int p = 0; p < 2; ++p) {
      const GaussPoint& gp = massPoints_[static_cast<std::size_t>(p)];
      const Mat3 rotation = p == 1 ? Mat3(rr * local) : Mat3(rr * local.transpose());
      const Vec6 v = gp.shape[0] * vel[0] + gp.shape[1] * vel[1];
      const Vec6 a = gp.shape[0] * acc[0] + gp.shape[1] * acc[1];
      Vec6 force;
      double ke = 0.0;
      pointInertiaForce(pointMass_, rotation, v, a, gravity, force, ke);
      kinetic += gp.weight * ke;
      f.template segment<6>(0) += (gp.weight * gp.shape[0]) * force;
      f.template segment<6>(6) += (gp.weight * gp.shape[1]) * force;
    }
    f += fInternal;
    return kinetic;
  } else {
    (void)s, (void)vel, (void)acc, (void)gravity, (void)f, (void)fInternal;
    throw std::logic_error("BeamElement::twoNodeForces on a three-node element");
  }
}

template <int N>
void BeamElement<N>::internalForcesWith(const States& s, const ElementKinematics& ek, VecE& f,
                                        const std::array<Vec6, N - 1>* stresses) const {
  // Virtual work per Gauss point: delta Gamma . N + delta kappa . M = dx' . n + dtheta(s) . (n x x')
  // + dtheta'(s) . m, with the variation maps applied to vectors instead of formed (the regrouping
  // of tangentStiffness: f_theta,j = P_j + a_j^T (vbar - sum_i P_i)). Matrix-vector products only.
  f.setZero();
  const Mat3 rrt = ek.rr.transpose();
  std::array<Vec3, N> fl;
  for (auto& x : fl) x.setZero();
  Vec3 vbar = Vec3::Zero();
  PointKinematics pk;
  for (std::size_t p = 0; p < stiffnessPoints_.size(); ++p) {
    const GaussPoint& gp = stiffnessPoints_[p];
    pointKinematics(s, ek, gp, false, pk);
    Vec6 strain;
    strain << pk.gamma - gp.gamma0, pk.kappa - gp.kappa0;
    const Vec6 stress = stresses != nullptr ? (*stresses)[p] : Vec6(section_.stiffness * strain);
    const Vec3 n = pk.rotation * stress.head<3>();  // spatial force resultant
    const Vec3 m = pk.rotation * stress.tail<3>();  // spatial moment resultant
    const Vec3 v = n.cross(pk.dx);
    for (int j = 0; j < N; ++j) f.template segment<3>(6 * j) += (gp.weight * gp.dshape[j]) * n;
    vbar += gp.weight * v;
    const Vec3 vl = rrt * v;
    const Vec3 ml = rrt * m;
    // dT(psi)[psi']^T m_L = -J(-psi, m_L) psi'; at psi = 0, dT(0)[a] = skew(a)/2 and T = I.
    const Vec3 fa = pk.psi.isZero(0.0) ? Vec3(vl + 0.5 * ml.cross(pk.dpsi))
                                       : Vec3(pk.t.transpose() * vl - tangentOperatorJacobian(-pk.psi, ml) * pk.dpsi);
    const Vec3 fb = pk.t.transpose() * ml;
    for (int i = 0; i < N; ++i) fl[i] += (gp.weight * gp.shape[i]) * fa + (gp.weight * gp.dshape[i]) * fb;
  }
  std::array<Vec3, N> pn;
  Vec3 psum = Vec3::Zero();
  for (int i = 0; i < N; ++i) {
    pn[i] = ek.rr * (ek.tinv[i].transpose() * fl[i]);
    psum += pn[i];
  }
  std::array<Vec3, N> aw;
  referenceMapTransposeTimes(s, ek, vbar - psum, aw);
  for (int j = 0; j < N; ++j) f.template segment<3>(6 * j + 3) = pn[j] + aw[j];
}

template <int N>
double BeamElement<N>::discreteInternalForces(const States& start, const States& mid, const States& end,
                                              double alpha, VecE& f) const {
  const std::array<Vec6, N - 1> e0 = strains(start);
  const std::array<Vec6, N - 1> e1 = strains(end);
  std::array<Vec6, N - 1> stress;
  double work = 0.0;
  for (int p = 0; p < N - 1; ++p) {
    const Vec6 de = e1[p] - e0[p];
    stress[p] = section_.stiffness * (0.5 * (e0[p] + e1[p]) + alpha * de);
    work += stiffnessPoints_[p].weight * de.dot(stress[p]);
  }
  ElementKinematics ek;
  elementKinematics(mid, ek, false);
  internalForcesWith(mid, ek, f, &stress);
  return work;
}

template <int N>
double BeamElement<N>::discreteInertialForces(const States& start, const States& mid, const States& end,
                                              const NodeVectors& v0, const NodeVectors& v1, const Vec3& gravity,
                                              double h, double alpha, VecE& f, double& forceScale) const {
  ElementKinematics k0;
  ElementKinematics km;
  ElementKinematics k1;
  elementKinematics(start, k0, false);
  elementKinematics(mid, km, false);
  elementKinematics(end, k1, false);
  f.setZero();
  forceScale = 0.0;
  double work = 0.0;
  DiscretePointInertia pi;
  for (const GaussPoint& gp : massPoints_) {
    Vec6 a = Vec6::Zero();
    Vec6 b = Vec6::Zero();
    Vec3 dx = Vec3::Zero();
    for (int i = 0; i < N; ++i) {
      a += gp.shape[i] * v0[i];
      b += gp.shape[i] * v1[i];
      dx += gp.shape[i] * (end[i].position - start[i].position);
    }
    discretePointInertia(section_.mass, pointRotation(k0, gp), pointRotation(km, gp), pointRotation(k1, gp), dx, a, b,
                         gravity, h, alpha, pi);
    work += gp.weight * pi.work;
    forceScale = std::max(forceScale, gp.weight * pi.scale);
    for (int i = 0; i < N; ++i) f.template segment<6>(6 * i) += (gp.weight * gp.shape[i]) * pi.force;
  }
  return work;
}

template <int N>
double BeamElement<N>::gravityPotential(const States& s, const Vec3& gravity) const {
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  double v = 0.0;
  for (const GaussPoint& gp : massPoints_) {
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < N; ++i) x += gp.shape[i] * s[i].position;
    v += gp.weight * pointGravityPotential(section_.mass, pointRotation(ek, gp), x, gravity);
  }
  return v;
}

template <int N>
double BeamElement<N>::strainEnergy(const States& s) const {
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  PointKinematics pk;
  double e = 0.0;
  for (const GaussPoint& gp : stiffnessPoints_) {
    pointKinematics(s, ek, gp, false, pk);
    Vec6 strain;
    strain << pk.gamma - gp.gamma0, pk.kappa - gp.kappa0;
    e += 0.5 * gp.weight * strain.dot(section_.stiffness * strain);
  }
  return e;
}

template <int N>
std::array<Vec6, N - 1> BeamElement<N>::strains(const States& s) const {
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  PointKinematics pk;
  std::array<Vec6, N - 1> out;
  for (int p = 0; p < N - 1; ++p) {
    pointKinematics(s, ek, stiffnessPoints_[p], false, pk);
    out[p] << pk.gamma - stiffnessPoints_[p].gamma0, pk.kappa - stiffnessPoints_[p].kappa0;
  }
  return out;
}

template <int N>
void BeamElement<N>::tangentStiffness(const States& s, MatE& k, VecE& f) const {
  // Consistent linearization of the residual of internalForcesWith, written as
  //   f_x,j     = sum_gp w N'_j n
  //   f_theta,j = P_j + a_j^T (vbar - sum_i P_i),   P_i = R_r T(psi_i)^-T Fbar_i
  // (d_ij = T(psi_i)^-1 R_r^T (delta_ij - a_j) regrouped), where per Gauss point
  //   v = n x x',  v_L = R_r^T v,  m_L = R_r^T m            (spatial -> reference frame)
  //   F_i = N_i (T(psi)^T v_L + dT(psi)[psi']^T m_L) + N'_i T(psi)^T m_L
  // are the forces conjugate to the local rotations psi_i, and vbar = sum w v, Fbar_i = sum w F_i.
  // Every quantity is differentiated along the update (dx_k, exp(dtheta_k) R_k) as a 3 x 6N
  // Jacobian (forward mode by hand):
  //   d theta(s) = sum g_k dtheta_k,  d theta'(s) = sum h_k dtheta_k,  d theta_r = sum a_k dtheta_k,
  //   d psi_i = sum d_ik dtheta_k,  d n = -n x d theta(s) + R d sigma_N (material + geometric),
  //   d(R_r^T v) = R_r^T d v + v_L x (R_r^T d theta_r),
  //   d(T(psi)^T b)/d psi = -J(-psi, b),   d(T(psi)^-T b)/d psi = T^-T J(-psi, T^-T b),
  //   d(dT(psi)[p]^T m)/d psi = Q(-psi, p, m),  J, Q: tangentOperatorJacobian/SecondDerivative;
  // and for two nodes the reference-rotation map a_1 = b = R_0 T(phi/2) T(phi)^-1 R_0^T / 2
  // (a_0 = I - b) varies too: d(b^T w) at fixed w is added last.
  using Jac = Eigen::Matrix<double, 3, kDofs>;
  ElementKinematics ek;
  elementKinematics(s, ek);
  const Mat3 rrt = ek.rr.transpose();
  Jac jr = Jac::Zero();
  std::array<Jac, N> jpsi;
  for (int i = 0; i < N; ++i) {
    jpsi[i].setZero();
    for (int j = 0; j < N; ++j) jpsi[i].template middleCols<3>(6 * j + 3) = ek.d[i][j];
  }
  for (int j = 0; j < N; ++j) jr.template middleCols<3>(6 * j + 3) = ek.a[j];
  const Jac rrtJr = rrt * jr;
  std::array<Vec3, N> fl;
  std::array<Jac, N> jfl;
  for (int i = 0; i < N; ++i) {
    fl[i].setZero();
    jfl[i].setZero();
  }
  Vec3 vbar = Vec3::Zero();
  Jac jvbar = Jac::Zero();
  f.setZero();
  k.setZero();
  const Mat6& c = section_.stiffness;
  PointKinematics pk;
  Jac jth;
  Jac jthp;
  Eigen::Matrix<double, 6, kDofs> jeps;
  for (const GaussPoint& gp : stiffnessPoints_) {
    pointKinematics(s, ek, gp, true, pk);
    Vec6 strain;
    strain << pk.gamma - gp.gamma0, pk.kappa - gp.kappa0;
    const Vec6 stress = c * strain;
    const Mat3& r = pk.rotation;
    const Mat3 rtr = r.transpose();
    const Vec3 n = r * stress.head<3>();
    const Vec3 m = r * stress.tail<3>();
    const Vec3 v = n.cross(pk.dx);
    const Mat3 sdx = skew(pk.dx);
    jth.setZero();
    jthp.setZero();
    for (int j = 0; j < N; ++j) {
      jth.template middleCols<3>(6 * j + 3) = pk.g[j];
      jthp.template middleCols<3>(6 * j + 3) = pk.h[j];
    }
    // d Gamma = R^T (d x' + x' x d theta(s)), d kappa = R^T d theta'(s)
    jeps.template topRows<3>() = rtr * (sdx * jth);
    jeps.template bottomRows<3>() = rtr * jthp;
    for (int j = 0; j < N; ++j) jeps.template block<3, 3>(0, 6 * j) = gp.dshape[j] * rtr;
    const Eigen::Matrix<double, 6, kDofs> jsig = c * jeps;
    const Jac jn = -skew(n) * jth + r * jsig.template topRows<3>();
    const Jac jm = -skew(m) * jth + r * jsig.template bottomRows<3>();
    Jac jv = -sdx * jn;  // d v = -x' x d n + n x d x'
    const Mat3 sn = skew(n);
    for (int j = 0; j < N; ++j) jv.template middleCols<3>(6 * j) += gp.dshape[j] * sn;
    for (int j = 0; j < N; ++j) {
      f.template segment<3>(6 * j) += (gp.weight * gp.dshape[j]) * n;
      k.template middleRows<3>(6 * j) += (gp.weight * gp.dshape[j]) * jn;
    }
    vbar += gp.weight * v;
    jvbar += gp.weight * jv;
    const Vec3 vl = rrt * v;
    const Vec3 ml = rrt * m;
    const Jac jvl = rrt * jv + skew(vl) * rrtJr;
    const Jac jml = rrt * jm + skew(ml) * rrtJr;
    Jac jp = Jac::Zero();
    Jac jdp = Jac::Zero();
    for (int i = 0; i < N; ++i) {
      jp += gp.shape[i] * jpsi[i];
      jdp += gp.dshape[i] * jpsi[i];
    }
    const Mat3 tt = pk.t.transpose();
    const Mat3 dtt = pk.dt.transpose();
    const Mat3 kv = -tangentOperatorJacobian(-pk.psi, vl);
    const Mat3 km = -tangentOperatorJacobian(-pk.psi, ml);
    const Mat3 ky = tangentOperatorSecondDerivative(-pk.psi, pk.dpsi, ml);
    const Vec3 fa = tt * vl + dtt * ml;  // coefficient of N_i in F_i
    const Vec3 fb = tt * ml;             // coefficient of N'_i
    const Jac ja = (kv + ky) * jp + tt * jvl + km * jdp + dtt * jml;
    const Jac jb = km * jp + tt * jml;
    for (int i = 0; i < N; ++i) {
      const double wn = gp.weight * gp.shape[i];
      const double wd = gp.weight * gp.dshape[i];
      fl[i] += wn * fa + wd * fb;
      jfl[i] += wn * ja + wd * jb;
    }
  }
  Vec3 psum = Vec3::Zero();
  Jac jpsum = Jac::Zero();
  std::array<Vec3, N> pn;
  std::array<Jac, N> jpn;
  for (int i = 0; i < N; ++i) {
    const Mat3 tit = ek.tinv[i].transpose();  // T(psi_i)^-T
    const Vec3 u = tit * fl[i];
    pn[i] = ek.rr * u;
    jpn[i] = -skew(pn[i]) * jr + (ek.rr * tit) * (tangentOperatorJacobian(-ek.psi[i], u) * jpsi[i] + jfl[i]);
    psum += pn[i];
    jpsum += jpn[i];
  }
  const Vec3 w = vbar - psum;
  const Jac jw = jvbar - jpsum;
  for (int j = 0; j < N; ++j) {
    f.template segment<3>(6 * j + 3) = pn[j] + ek.a[j].transpose() * w;
    k.template middleRows<3>(6 * j + 3) = jpn[j] + ek.a[j].transpose() * jw;
  }
  if constexpr (N == 2) {
    // b^T w = R_0 T(phi)^-T T(-phi/2) R_0^T w / 2 with phi = log(R_0^T R_1) = psi_1 - psi_0.
    const Mat3& r0 = s[0].rotation;
    const Vec3 phi = ek.psi[1] - ek.psi[0];
    const Vec3 u = r0.transpose() * w;
    const Mat3 th = tangentOperator(-0.5 * phi);
    const Mat3 tit = tangentOperatorInverse(-phi);
    const Vec3 t1 = th * u;
    const Vec3 t2 = tit * t1;
    Jac jphi = Jac::Zero();
    const Mat3 dphi = tangentOperatorInverse(phi) * r0.transpose();
    jphi.template middleCols<3>(3) = -dphi;
    jphi.template middleCols<3>(9) = dphi;
    Jac ju = Jac::Zero();
    ju.template middleCols<3>(3) = r0.transpose() * skew(w);
    const Jac jt1 = -0.5 * tangentOperatorJacobian(-0.5 * phi, u) * jphi + th * ju;
    const Jac jt2 = tit * (tangentOperatorJacobian(-phi, t2) * jphi + jt1);
    Jac jbw = 0.5 * r0 * jt2;
    jbw.template middleCols<3>(3) -= 0.5 * skew(r0 * t2);
    k.template middleRows<3>(9) += jbw;
    k.template middleRows<3>(3) -= jbw;
  }
}

template <int N>
void BeamElement<N>::tangentStiffnessFiniteDifference(const States& s, MatE& k, VecE& f) const {
  // Translational columns are analytic: positions enter only through x' (linear), while the
  // variation maps g, h and the rotations do not depend on them:
  //   d n = R C_GG R^T dx',  d m = R C_KG R^T dx',  d(n x x') = -skew(x') dn + skew(n) dx'.
  // Rotational columns are central differences along the Newton update itself (exp(h e_k) R), so
  // they are exactly the Jacobian Newton needs; step 1e-6 balances truncation O(h^2) against
  // round-off O(eps/h): relative error ~1e-10.
  f.setZero();
  ElementKinematics ek;
  elementKinematics(s, ek);
  PointKinematics pk;
  for (int j = 0; j < N; ++j) k.template middleCols<3>(6 * j).setZero();
  for (const GaussPoint& gp : stiffnessPoints_) {
    pointKinematics(s, ek, gp, true, pk);
    Vec6 strain;
    strain << pk.gamma - gp.gamma0, pk.kappa - gp.kappa0;
    const Vec6 stress = section_.stiffness * strain;
    const Vec3 n = pk.rotation * stress.head<3>();
    const Vec3 m = pk.rotation * stress.tail<3>();
    const Vec3 nx = n.cross(pk.dx);
    const Mat3 cnn = pk.rotation * section_.stiffness.template block<3, 3>(0, 0) * pk.rotation.transpose();
    const Mat3 cmn = pk.rotation * section_.stiffness.template block<3, 3>(3, 0) * pk.rotation.transpose();
    const Mat3 rot = -skew(pk.dx) * cnn + skew(n);  // d(n x x')/dx'
    for (int i = 0; i < N; ++i) {
      f.template segment<3>(6 * i) += gp.weight * gp.dshape[i] * n;
      f.template segment<3>(6 * i + 3) += gp.weight * (pk.g[i].transpose() * nx + pk.h[i].transpose() * m);
      const Mat3 rowRot = pk.g[i].transpose() * rot + pk.h[i].transpose() * cmn;
      for (int j = 0; j < N; ++j) {
        const double wj = gp.weight * gp.dshape[j];
        k.template block<3, 3>(6 * i, 6 * j) += (wj * gp.dshape[i]) * cnn;
        k.template block<3, 3>(6 * i + 3, 6 * j) += wj * rowRot;
      }
    }
  }
  constexpr double kRotationStep = 1e-6;
  States p = s;
  VecE fp;
  VecE fm;
  for (int node = 0; node < N; ++node) {
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e(c) = kRotationStep;
      p[node].rotation = expMap(e) * s[node].rotation;
      internalForces(p, fp);
      p[node].rotation = expMap(-e) * s[node].rotation;
      internalForces(p, fm);
      p[node] = s[node];
      k.col(6 * node + 3 + c) = (fp - fm) / (2.0 * kRotationStep);
    }
  }
}

template <int N>
void BeamElement<N>::massMatrix(const States& s, MatE& m) const {
  m.setZero();
  ElementKinematics ek;
  elementKinematics(s, ek);
  PointKinematics pk;
  Eigen::Matrix<double, 6, kDofs> b;
  Mat6 rot = Mat6::Zero();
  for (const GaussPoint& gp : massPoints_) {
    pointKinematics(s, ek, gp, true, pk);
    b.setZero();
    for (int j = 0; j < N; ++j) {
      b.template block<3, 3>(0, 6 * j) = gp.shape[j] * Mat3::Identity();
      b.template block<3, 3>(3, 6 * j + 3) = pk.g[j];
    }
    rot.template block<3, 3>(0, 0) = pk.rotation;
    rot.template block<3, 3>(3, 3) = pk.rotation;
    const Mat6 spatialMass = rot * section_.mass * rot.transpose();
    m.noalias() += gp.weight * b.transpose() * spatialMass * b;
  }
}

template <int N>
void BeamElement<N>::centrifugalLoad(const States& s, const Vec3& omega, VecE& f, MatE& k) const {
  f.setZero();
  const Mat3 ww = skew(omega) * skew(omega);
  const double mass = section_.mass(0, 0);
  for (const GaussPoint& gp : massPoints_) {
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < N; ++i) x += gp.shape[i] * s[i].position;
    const Vec3 load = -mass * (ww * x);
    for (int i = 0; i < N; ++i) {
      f.template segment<3>(6 * i) += gp.weight * gp.shape[i] * load;
      for (int j = 0; j < N; ++j) {
        k.template block<3, 3>(6 * i, 6 * j) += gp.weight * gp.shape[i] * gp.shape[j] * mass * ww;
      }
    }
  }
}

template <int N>
double BeamElement<N>::inertialForces(const States& s, const NodeVectors& vel, const NodeVectors& acc,
                                      const Vec3& gravity, double massFactor, double dampingFactor,
                                      VecE& f, MatE* iteration) const {
  ElementKinematics ek;
  elementKinematics(s, ek, false);
  return inertialForcesWith(s, ek, vel, acc, gravity, massFactor, dampingFactor, f, iteration);
}

template <int N>
double BeamElement<N>::inertialForcesWith(const States& /*s*/, const ElementKinematics& ek, const NodeVectors& vel,
                                          const NodeVectors& acc, const Vec3& gravity, double massFactor,
                                          double dampingFactor, VecE& f, MatE* iteration) const {
  f.setZero();
  if (iteration != nullptr) iteration->setZero();
  PointInertia pi;
  double kinetic = 0.0;
  // Two-node element: the local rotations are -phi/2 and +phi/2, so Gauss points placed symmetrically
  // have opposite interpolated psi (bit for bit) and the second point's exp is the first one's transpose.
  Vec3 lastPsi = Vec3::Zero();
  Mat3 lastLocal = Mat3::Identity();
  bool haveLast = false;
  for (const GaussPoint& gp : massPoints_) {
    Mat3 rotation;
    if constexpr (N == 2) {
      Vec3 psi = Vec3::Zero();
      for (int i = 0; i < N; ++i) psi += gp.shape[i] * ek.psi[i];
      if (haveLast && psi == -lastPsi) {
        rotation = ek.rr * lastLocal.transpose();
      } else {
        lastLocal = expMap(psi);
        lastPsi = psi;
        haveLast = true;
        rotation = ek.rr * lastLocal;
      }
    } else {
      rotation = pointRotation(ek, gp);
    }
    Vec6 v = Vec6::Zero();
    Vec6 a = Vec6::Zero();
    for (int i = 0; i < N; ++i) {
      v += gp.shape[i] * vel[i];
      a += gp.shape[i] * acc[i];
    }
    if (iteration == nullptr) {
      pointInertiaForce(pointMass_, rotation, v, a, gravity, pi.force, pi.kineticEnergy);
    } else {
      pointInertia(section_.mass, rotation, v, a, gravity, true, pi);
    }
    kinetic += gp.weight * pi.kineticEnergy;
    for (int i = 0; i < N; ++i) f.template segment<6>(6 * i) += gp.weight * gp.shape[i] * pi.force;
    if (iteration == nullptr) continue;
    const Mat6 point = massFactor * pi.mass + dampingFactor * pi.gyroscopic + pi.stiffness;
    for (int j = 0; j < N; ++j) {
      for (int i = 0; i < N; ++i) {
        iteration->template block<6, 6>(6 * i, 6 * j) += (gp.weight * gp.shape[i] * gp.shape[j]) * point;
      }
    }
  }
  return kinetic;
}

template <int N>
void BeamElement<N>::loadPoints(const States& s, bool variations, std::array<LoadPoint, N>& out) const {
  ElementKinematics ek;
  elementKinematics(s, ek, variations);
  PointKinematics pk;
  for (int p = 0; p < N; ++p) {
    const GaussPoint& gp = massPoints_[static_cast<std::size_t>(p)];
    LoadPoint& lp = out[static_cast<std::size_t>(p)];
    lp.weight = gp.weight;
    lp.shape = gp.shape;
    if (!variations) {
      lp.rotation = pointRotation(ek, gp);
      continue;
    }
    pointKinematics(s, ek, gp, true, pk);
    lp.rotation = pk.rotation;
    lp.variation = pk.g;
  }
}

template class BeamElement<2>;
template class BeamElement<3>;

}  // namespace swashplate::structure
