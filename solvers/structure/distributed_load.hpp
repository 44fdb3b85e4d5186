#pragma once
// Distributed loads on beam elements: a force and a moment per unit REFERENCE length, dead or
// follower, constant or varying linearly along the element.
//
// Values: `forceStart`/`momentStart` at the element's first node (xi = -1), `forceEnd`/`momentEnd`
// at its last node (xi = +1), linear in the element coordinate xi in between (in arc length for a
// straight element with its middle node centred, and for any two-node element).
//   dead:     spatial (model-frame) components, fixed;
//   follower: components in the beam's material frame, f(s) = R(s) f_m(s), R(s) the element's own
//             objectively interpolated rotation (beam_element.hpp) at each Gauss point.
//
// Consistent nodal loads (virtual work of the load with the virtual displacements and rotations
// interpolated by the element's shape functions, as its inertial terms are):
//   F_i = int N_i f ds,  M_i = int N_i m ds
// by Gauss quadrature on the element's n mass points (exact for the linear load times the shape
// functions: degree 2 on 2 points, degree 3 on 3 points). Since the positions are interpolated with
// the same N_i, sum F_i = int f ds and sum (x_i x F_i + M_i) = int (x(s) x f + m) ds for a dead
// load: total force and total moment about any point are preserved (to round-off).
// Follower load stiffness: d(R f_m) = dtheta(s) x (R f_m) with dtheta(s) = sum_j g_j dtheta_j the
// exact variation of the interpolated rotation, so the tangent of r = f_int - f_ext gets
//   K_ij += int N_i skew(R f_m) g_j ds (force rows; moment rows with R m_m), rotational columns j,
// which makes Newton quadratic (not symmetric: a follower load is not conservative).
// In a dynamic step the load stiffness's rotational columns are multiplied by T(dU), as for the
// other configuration terms (and follower point loads), so the iteration matrix stays exact.
#include "solvers/structure/beam_element.hpp"

#include <string>

namespace swashplate::structure {

struct DistributedLoad {
  bool threeNode = false;  // which list: StructuralModel::beams2() (false) or beams3() (true)
  int beam = 0;            // index in that list
  Vec3 forceStart = Vec3::Zero();   // N/m at the first node
  Vec3 forceEnd = Vec3::Zero();     // N/m at the last node
  Vec3 momentStart = Vec3::Zero();  // N m/m at the first node
  Vec3 momentEnd = Vec3::Zero();    // N m/m at the last node
  bool follower = false;

  // A uniform load (start = end values).
  static DistributedLoad uniform(bool threeNode, int beam, const Vec3& force, const Vec3& moment, bool follower) {
    return {threeNode, beam, force, force, moment, moment, follower};
  }
};

// Empty when every value is finite; otherwise names the first non-finite field and its value.
std::string distributedLoadProblem(const DistributedLoad& load);

// Consistent nodal loads f = [F_0; M_0; F_1; M_1; ...] (spatial, conjugate to [dx, dtheta] per
// node) of `load` scaled by `factor` on `beam` at state `s`. With `k` non-null (follower loads
// only), ADDS the load stiffness -df/dq over the element's 6N DOFs (spatial rotation columns).
template <int N>
void distributedLoadForces(const BeamElement<N>& beam, const typename BeamElement<N>::States& s,
                           const DistributedLoad& load, double factor, typename BeamElement<N>::VecE& f,
                           typename BeamElement<N>::MatE* k);

extern template void distributedLoadForces<2>(const Beam2&, const Beam2::States&, const DistributedLoad&, double,
                                              Beam2::VecE&, Beam2::MatE*);
extern template void distributedLoadForces<3>(const Beam3&, const Beam3::States&, const DistributedLoad&, double,
                                              Beam3::VecE&, Beam3::MatE*);

}  // namespace swashplate::structure
