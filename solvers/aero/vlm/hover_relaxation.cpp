#include "solvers/aero/vlm/hover_relaxation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace swashplate::vlm {

namespace {

Eigen::Matrix3d rotation(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

}  // namespace

HoverRelaxationResult relaxHoverWake(UvlmSolver& solver, std::span<const std::vector<StationKinematics>> kinematics,
                                     const HoverRelaxationOptions& o) {
  if (!(std::isfinite(o.rotation_rate) && o.rotation_rate != 0.0))
    throw std::invalid_argument("vlm hover relaxation: rotation_rate must be finite and non-zero");
  if (!(o.step_azimuth > 0.0 && o.step_azimuth < 1.0) || o.rows < 2 || o.max_iterations < 1 ||
      !(o.relaxation > 0.0 && o.relaxation <= 1.0) || !(o.tolerance > 0.0) ||
      !(o.axis.allFinite() && o.axis.norm() > 0.0) || !o.centre.allFinite() || !o.start_inflow.allFinite() ||
      !o.free_stream.allFinite())
    throw std::invalid_argument("vlm hover relaxation: needs 0 < step_azimuth < 1 rad, rows >= 2, max_iterations >= 1, "
                                "0 < relaxation <= 1, tolerance > 0 and finite axis, centre and velocities");
  const Eigen::Vector3d axis = o.axis.normalized();
  const std::size_t surfaces = solver.surfaceCount();
  // A first step builds the lattices and the wakes' first row (core radii) if not done yet.
  if (solver.saveState().steps == 0) solver.step(kinematics, o.free_stream, 0.0);
  SolverState state = solver.saveState();
  const Lattice& lat0 = solver.lattice(0);
  const int ns = lat0.ns, nc = lat0.nc;
  const auto per_row = static_cast<std::size_t>(ns + 1);
  const auto rows = static_cast<std::size_t>(o.rows);
  // Each surface's wake is the first one's turned by the azimuth between their tips.
  const auto planar = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d d = x - o.centre;
    return Eigen::Vector3d(d - d.dot(axis) * axis);
  };
  const Eigen::Vector3d tip0 = planar(lat0.node(nc, ns));
  std::vector<Eigen::Matrix3d> turn;
  HoverRelaxationResult result;
  for (std::size_t k = 0; k < surfaces; ++k) {
    const Lattice& lat = solver.lattice(k);
    if (lat.ns != ns || lat.nc != nc)
      throw std::invalid_argument("vlm hover relaxation: surface " + std::to_string(k) +
                                  " has another lattice size than surface 0 (identical blades needed)");
    const Eigen::Vector3d tip = planar(lat.node(nc, ns));
    turn.push_back(rotation(std::atan2(tip0.cross(tip).dot(axis), tip0.dot(tip)), axis));
    for (int j = 0; j <= ns; ++j) result.radius = std::max(result.radius, planar(lat.node(nc, j)).norm());
  }
  const double dt = o.step_azimuth / std::abs(o.rotation_rate);
  std::vector<double> age(rows);
  for (std::size_t r = 0; r < rows; ++r) age[r] = static_cast<double>(r) * dt;

  // Seed: the trailing edge's helix at the start inflow (the first surface's wake).
  std::vector<Eigen::Vector3d> x(rows * per_row);
  for (std::size_t r = 0; r < rows; ++r) {
    const Eigen::Matrix3d back = rotation(-o.rotation_rate * age[r], axis);
    for (int j = 0; j <= ns; ++j) {
      x[r * per_row + static_cast<std::size_t>(j)] =
          o.centre + back * (lat0.node(nc, j) - o.centre) + (o.free_stream + o.start_inflow) * age[r];
    }
  }
  // Installs the geometry x (all surfaces) with every ring carrying its column's current
  // trailing-edge circulation, and node velocities v (first surface; NaN: none).
  const auto install = [&](const std::vector<Eigen::Vector3d>& v) {
    for (std::size_t k = 0; k < surfaces; ++k) {
      WakeState& w = state.wakes[k];
      const std::vector<double>& g = solver.boundCirculation(k);
      w.rows = o.rows;
      w.nodes.resize(3 * rows * per_row);
      w.velocity.assign(w.nodes.size(), std::numeric_limits<double>::quiet_NaN());
      w.velocity_prev = w.velocity;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const Eigen::Vector3d p = o.centre + turn[k] * (x[i] - o.centre);
        for (int a = 0; a < 3; ++a) w.nodes[3 * i + static_cast<std::size_t>(a)] = p[a];
        if (!v.empty()) {
          const Eigen::Vector3d u = turn[k] * v[i];
          for (int a = 0; a < 3; ++a) w.velocity[3 * i + static_cast<std::size_t>(a)] = u[a];
        }
      }
      w.gamma.clear();
      for (std::size_t r = 0; r + 1 < rows; ++r) {
        for (int j = 0; j < ns; ++j) w.gamma.push_back(g[static_cast<std::size_t>((nc - 1) * ns + j)]);
      }
      w.age = age;
      w.truncated = true;  // full length: the far wake (when enabled) continues it
      state.bound_gamma[k] = g;
    }
    solver.restoreState(state);
  };
  const auto velocities = [&] {
    std::vector<Eigen::Vector3d> v = solver.inducedVelocity(x);
    for (auto& u : v) u += o.free_stream;
    return v;
  };

  const std::vector<Eigen::Vector3d> none;
  for (int it = 0; it < o.max_iterations && !result.converged; ++it) {
    install(none);
    solver.solveFrozenWake(kinematics, o.free_stream);
    install(none);  // rings at the new circulation
    const std::vector<Eigen::Vector3d> v = velocities();
    // Trapezoid in age on Y = c + Rot(Omega t)(X - c), dY/dt = Rot(Omega t) V; X(0) stays on the TE.
    double change = 0.0;
    for (int j = 0; j <= ns; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      Eigen::Vector3d y = x[jj];
      Eigen::Vector3d f_prev = v[jj];
      for (std::size_t r = 1; r < rows; ++r) {
        const Eigen::Matrix3d fwd = rotation(o.rotation_rate * age[r], axis);
        const Eigen::Vector3d f = fwd * v[r * per_row + jj];
        y += 0.5 * dt * (f_prev + f);
        f_prev = f;
        const Eigen::Vector3d target = o.centre + fwd.transpose() * (y - o.centre);
        Eigen::Vector3d& node = x[r * per_row + jj];
        change = std::max(change, (target - node).norm());
        node += o.relaxation * (target - node);
      }
    }
    result.change.push_back(change / result.radius);
    result.iterations = it + 1;
    result.converged = change < o.tolerance * result.radius;
  }
  // Final geometry: circulation, loads and the node velocities (a time-marching run can go on).
  install(none);
  solver.solveFrozenWake(kinematics, o.free_stream);
  install(none);
  result.velocity = velocities();
  install(result.velocity);
  solver.solveFrozenWake(kinematics, o.free_stream);
  return result;
}

}  // namespace swashplate::vlm
