#pragma once
// Geometrically exact (Simo-Reissner) beam element, two or three nodes.
//
// Kinematics: nodal positions x_i and nodal cross-section rotations R_i (material -> spatial; the
// reference rotations R_i0 given at construction carry initial curvature and pretwist). Rotations
// are interpolated objectively (Crisfield & Jelenic 1999): R(s) = R_r exp(sum N_i(s) psi_i) with
// psi_i = log(R_r^T R_i) and a reference rotation R_r built from nodal rotations only
//   two nodes:   R_r = R_0 exp(log(R_0^T R_1)/2)   (mid-rotation, symmetric in the nodes)
//   three nodes: R_r = R_1                          (the middle node)
// so strains are invariant under rigid motions and path independent.
// Strains (material frame, ordering [Gamma_1..3, kappa_1..3], axis 1 along the beam):
//   Gamma = R^T x' - (R^T x')_0,  kappa = T(psi)^T psi' - kappa_0
// measured from the reference configuration interpolated the same way, so the reference is exactly
// strain free however curved it is. Stiffness uses reduced Gauss integration (n-1 points) against
// shear locking; the mass uses n points.
//
// Generalized coordinates per node, in order: [dx (3), dtheta (3)], both SPATIAL, with the
// rotation update R <- exp(dtheta) R. Residual vectors are the corresponding virtual-work
// conjugates (spatial forces and moments).
//
// The internal force vector is analytic (exact variation through the reference rotation and the
// log maps), and so is the tangent stiffness: the consistent linearization of that residual along
// the multiplicative update, material and geometric parts, including the variation of the
// reference rotation and of the tangent operators (see tangentStiffness in the .cpp for the
// derivation). It is not symmetric away from equilibrium, as the spatial update is not.
// tangentStiffnessFiniteDifference keeps the earlier central-difference tangent as an oracle for
// tests and the benchmark's A/B.
#include "solvers/structure/rotation.hpp"

#include <array>

namespace swashplate::structure {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Cross-sectional properties in the material frame of the section.
//   stiffness: [Gamma; kappa] -> [N; M] (full 6x6, couplings allowed, symmetric)
//   mass:      [v; omega] (material components) -> [linear; angular momentum] per unit length
struct BeamSection {
  Mat6 stiffness = Mat6::Zero();
  Mat6 mass = Mat6::Zero();
};

// A 6x6 material mass of the rigid-body form [m I, -m skew(xi); m skew(xi), J0] (inertia.hpp)
// unpacked once, so the inertial residual of every Gauss point and iteration does not re-read it.
struct PointMass {
  PointMass() = default;
  explicit PointMass(const Mat6& materialMass);
  double m = 0.0;
  Vec3 mxi = Vec3::Zero();  // m xi (material)
  Mat3 j0 = Mat3::Zero();   // J0 about the reference point (material)
};

// Diagonal section: EA, shear stiffnesses GA2 GA3 (already including shear factors), torsion GJ,
// bending EI2 (about axis 2) EI3 (about axis 3); mass per length m and mass moments of inertia per
// length about axes 2 and 3 (polar = i22 + i33).
BeamSection diagonalSection(double ea, double ga2, double ga3, double gj, double ei2, double ei3,
                            double massPerLength = 0.0, double i22 = 0.0, double i33 = 0.0);

struct NodeState {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

template <int N>
class BeamElement {
  static_assert(N == 2 || N == 3, "two- or three-node beam");

 public:
  static constexpr int kNodes = N;
  static constexpr int kDofs = 6 * N;
  static constexpr int kStiffnessPoints = N - 1;
  static constexpr int kMassPoints = N;
  using VecE = Eigen::Matrix<double, kDofs, 1>;
  using MatE = Eigen::Matrix<double, kDofs, kDofs>;
  using States = std::array<NodeState, N>;

  // nodes: global node ids, ordered along the beam (for three nodes the middle one second).
  BeamElement(const std::array<int, N>& nodes, const BeamSection& section, const States& reference);

  const std::array<int, N>& nodes() const { return nodes_; }
  const BeamSection& section() const { return section_; }
  double referenceLength() const { return length_; }

  // Internal (elastic) forces conjugate to [dx, dtheta] per node.
  void internalForces(const States& s, VecE& f) const;
  double strainEnergy(const States& s) const;
  // Tangent stiffness d f / d q (consistent, analytic) and f.
  void tangentStiffness(const States& s, MatE& k, VecE& f) const;
  // The same by central differences of internalForces along the update exp(h e_k) R in the
  // rotational columns (h = 1e-6, relative error ~1e-10); 6N+1 residual evaluations.
  void tangentStiffnessFiniteDifference(const States& s, MatE& k, VecE& f) const;
  // Sectional strains [Gamma; kappa] (material) at the stiffness Gauss points.
  std::array<Vec6, N - 1> strains(const States& s) const;

  // Consistent mass matrix linearized about state s (velocities v = sum N_i v_i, spatial angular
  // velocities through the exact variation map of the interpolation).
  void massMatrix(const States& s, MatE& m) const;

  // Inertial forces (including gravity, as a -> a - g) for nodal SPATIAL velocities [v; w] and
  // accelerations. Velocities, accelerations and the virtual displacements of the inertial work
  // are interpolated with the shape functions (as BeamDyn does); the sectional mass is oriented
  // by the objectively interpolated rotation. f = f_inertial; when `iteration` is non-null it
  // receives massFactor * M + dampingFactor * G + K_inertial (the inertial part of the
  // generalized-alpha iteration matrix). Returns the kinetic energy.
  using NodeVectors = std::array<Vec6, N>;
  double inertialForces(const States& s, const NodeVectors& vel, const NodeVectors& acc,
                        const Vec3& gravity, double massFactor, double dampingFactor, VecE& f,
                        MatE* iteration) const;
  // Residual-only fast path: internal plus inertial forces sharing one evaluation of the element
  // kinematics (the logs and exps of the nodal rotations), as the modified-Newton loop needs.
  // Returns the kinetic energy; fInternal receives the internal part alone (for norms).
  double internalAndInertialForces(const States& s, const NodeVectors& vel, const NodeVectors& acc,
                                   const Vec3& gravity, VecE& f, VecE& fInternal) const;

  // --- one step t_n -> t_n+1 of the energy-consistent schemes (discrete_gradient.hpp) ---
  // Internal forces by strain averaging (Simo & Tarnow 1992; Simo, Tarnow & Doblare 1995): the
  // stresses sigma = C ((1/2 - alpha) e_n + (1/2 + alpha) e_n+1) at the stiffness points, mapped to
  // the nodes by the variation maps at the midpoint configuration `mid`. Returns the work these
  // forces must do over the step, sum w (e_n+1 - e_n) . sigma = V_n+1 - V_n + alpha sum w
  // |e_n+1 - e_n|^2_C (exact: the strain energy is quadratic in e); the caller closes the small
  // gap between this and f . dq with the discrete-gradient correction.
  double discreteInternalForces(const States& start, const States& mid, const States& end, double alpha,
                                VecE& f) const;
  // Inertial forces and weight of the step: discretePointInertia at every mass point (velocities
  // and virtual displacements interpolated with the shape functions, as in inertialForces).
  // Returns their work target (kinetic energy change + alpha dissipation + weight potential change);
  // forceScale receives the largest DiscretePointInertia::scale times the point's weight.
  double discreteInertialForces(const States& start, const States& mid, const States& end, const NodeVectors& v0,
                                const NodeVectors& v1, const Vec3& gravity, double h, double alpha, VecE& f,
                                double& forceScale) const;
  // Potential of the weight, -g . (first moment of mass), at the mass points.
  double gravityPotential(const States& s, const Vec3& gravity) const;

  // Steady centrifugal load in a frame rotating at constant omega (spatial), from the
  // translational sectional mass m (no offset): f_ext = -int N_i m omega x (omega x x) ds.
  // Adds its load stiffness to k (r = f_int - f_ext convention) and returns f_ext in f.
  void centrifugalLoad(const States& s, const Vec3& omega, VecE& f, MatE& k) const;

  // The mass (full Gauss) points as load points, for applied distributed loads
  // (distributed_load.hpp): weight (Gauss weight times ds/dxi of the reference), shape functions,
  // the objectively interpolated rotation R(s) at state s and, with `variations`, its exact variation
  // maps dtheta(s) = sum_j variation[j] dtheta_j (spatial), as the internal forces use them.
  struct LoadPoint {
    double weight = 0.0;
    std::array<double, N> shape{};
    Mat3 rotation = Mat3::Identity();
    std::array<Mat3, N> variation{};
  };
  void loadPoints(const States& s, bool variations, std::array<LoadPoint, N>& out) const;

 private:
  struct GaussPoint {
    double weight = 0.0;    // Gauss weight times reference Jacobian ds/dxi
    std::array<double, N> shape{};
    std::array<double, N> dshape{};  // d/ds
    Vec3 gamma0 = Vec3::Zero();
    Vec3 kappa0 = Vec3::Zero();
  };

  // Strains at a Gauss point, plus (optionally) the variation maps needed by the residual.
  struct PointKinematics {
    Mat3 rotation;
    Vec3 dx;      // x'
    Vec3 gamma;   // R^T x' (total, not reduced by gamma0)
    Vec3 kappa;   // total material curvature
    Vec3 psi;     // interpolated local rotation psi(s)
    Vec3 dpsi;    // psi'(s)
    Mat3 t;       // T(psi)
    Mat3 dt;      // dT(psi)[psi']
    std::array<Mat3, N> g;  // dtheta(s)  = sum g_j dtheta_j
    std::array<Mat3, N> h;  // dtheta'(s) = sum h_j dtheta_j
  };
  struct ElementKinematics;
  // maps = false skips the variation maps a, d (residual-only passes need only their action on
  // vectors, see internalForcesWith).
  void elementKinematics(const States& s, ElementKinematics& ek, bool maps = true) const;
  // a_j^T w for all j (the moment of the reference rotation's variation), without forming a_j.
  void referenceMapTransposeTimes(const States& s, const ElementKinematics& ek, const Vec3& w,
                                  std::array<Vec3, N>& out) const;
  void pointKinematics(const States& s, const ElementKinematics& ek, const GaussPoint& gp,
                       bool variations, PointKinematics& pk) const;
  // The interpolated rotation alone (all the inertial terms need).
  Mat3 pointRotation(const ElementKinematics& ek, const GaussPoint& gp) const;
  static GaussPoint makePoint(double xi, double w, const States& ref);
  // stresses: the sectional stresses at the stiffness points (null: C e at state s).
  void internalForcesWith(const States& s, const ElementKinematics& ek, VecE& f,
                          const std::array<Vec6, N - 1>* stresses = nullptr) const;
  double inertialForcesWith(const States& s, const ElementKinematics& ek, const NodeVectors& vel,
                            const NodeVectors& acc, const Vec3& gravity, double massFactor,
                            double dampingFactor, VecE& f, MatE* iteration) const;
  void setInitialStrains(GaussPoint& gp, const States& ref) const;
  // internalAndInertialForces of the two-node element, fused: the same equations as
  // internalForcesWith + inertialForcesWith, with every operator of the local rotation phi
  // (exp(phi/2), T(phi/2), T(phi/2)^-1, T(phi)^-1: polynomials in skew(phi)) applied to vectors
  // from scalar coefficients instead of formed, and no variation-map or tangent storage.
  double twoNodeForces(const States& s, const NodeVectors& vel, const NodeVectors& acc, const Vec3& gravity,
                       VecE& f, VecE& fInternal) const;

  std::array<int, N> nodes_;
  BeamSection section_;
  PointMass pointMass_;  // section_.mass unpacked
  double length_ = 0.0;
  std::array<GaussPoint, N - 1> stiffnessPoints_;
  std::array<GaussPoint, N> massPoints_;
};

using Beam2 = BeamElement<2>;
using Beam3 = BeamElement<3>;

extern template class BeamElement<2>;
extern template class BeamElement<3>;

}  // namespace swashplate::structure
