#include "solvers/aero/vlm/surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace swashplate::vlm {

namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

struct Edge {
  Eigen::Vector3d quarter_chord;  // m
  Eigen::Vector3d e2;             // -, toward the leading edge
  double chord;                   // m
};

}  // namespace

Lattice buildLattice(const SurfaceDefinition& surface, std::span<const StationKinematics> kinematics) {
  const auto& st = surface.stations;
  const int ns = static_cast<int>(st.size());
  const int nc = surface.chordwise_panels;
  if (ns == 0 || nc <= 0) throw std::invalid_argument("vlm: surface needs stations and nc >= 1");
  if (kinematics.size() != st.size()) {
    throw std::invalid_argument("vlm: " + std::to_string(kinematics.size()) + " station kinematics for " +
                                std::to_string(st.size()) + " stations");
  }
  Lattice lat;
  lat.nc = nc;
  lat.ns = ns;
  for (int j = 0; j < ns; ++j) {
    const auto& g = st[static_cast<std::size_t>(j)];
    const auto& k = kinematics[static_cast<std::size_t>(j)];
    if (!(g.chord > 0.0) || !(g.span_end > g.span_start) || !std::isfinite(g.span_position) ||
        !std::isfinite(g.twist)) {
      throw std::invalid_argument("vlm: station " + std::to_string(j) + " has a bad chord, strip or twist");
    }
    if (!finite(k.position) || !k.orientation.coeffs().allFinite() || !finite(k.velocity) ||
        !finite(k.angular_velocity) || std::abs(k.orientation.norm() - 1.0) > 1e-6) {
      throw std::invalid_argument("vlm: station " + std::to_string(j) + " has NaN or non-unit kinematics");
    }
    // Built-in twist: a nose-up rotation about e1 in the station frame.
    const Eigen::Matrix3d r =
        k.orientation.toRotationMatrix() * Eigen::AngleAxisd(g.twist, Eigen::Vector3d::UnitX()).toRotationMatrix();
    lat.frame.push_back(r);
    lat.reference.push_back(k.position);
    lat.velocity.push_back(k.velocity);
    lat.angular_velocity.push_back(k.angular_velocity);
  }

  // Spanwise edges at the strip bounds; interior ones shared by neighbouring stations.
  std::vector<Edge> edges(static_cast<std::size_t>(ns + 1));
  for (int j = 0; j <= ns; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    Edge& e = edges[uj];
    if (j == 0 || j == ns) {
      const std::size_t s = j == 0 ? 0 : uj - 1;
      const double sb = j == 0 ? st[s].span_start : st[s].span_end;
      e.quarter_chord = lat.reference[s] + (sb - st[s].span_position) * lat.frame[s].col(0);
      e.e2 = lat.frame[s].col(1);
      const double override_chord = j == 0 ? surface.root_edge_chord : surface.tip_edge_chord;
      e.chord = std::isnan(override_chord) ? st[s].chord : override_chord;
    } else {
      const auto& a = st[uj - 1];
      const auto& b = st[uj];
      const double sb = 0.5 * (a.span_end + b.span_start);
      const double ds = b.span_position - a.span_position;
      if (!(ds > 0.0)) throw std::invalid_argument("vlm: station span positions must increase root to tip");
      const double w = (sb - a.span_position) / ds;
      e.quarter_chord = (1.0 - w) * lat.reference[uj - 1] + w * lat.reference[uj];
      e.e2 = ((1.0 - w) * lat.frame[uj - 1].col(1) + w * lat.frame[uj].col(1)).normalized();
      e.chord = (1.0 - w) * a.chord + w * b.chord;
    }
  }
  // Point at chordwise fraction xi (0 = leading edge, 1 = trailing edge) on edge j.
  auto at = [&](int j, double xi) {
    const Edge& e = edges[static_cast<std::size_t>(j)];
    return Eigen::Vector3d(e.quarter_chord + (0.25 - xi) * e.chord * e.e2);
  };

  lat.nodes.resize(static_cast<std::size_t>((nc + 1) * (ns + 1)));
  const double dxi = 1.0 / nc;
  for (int r = 0; r <= nc; ++r) {
    for (int j = 0; j <= ns; ++j) lat.node(r, j) = at(j, (r + 0.25) * dxi);
  }
  for (int j = 0; j < ns; ++j) {
    lat.column_width.push_back((edges[static_cast<std::size_t>(j + 1)].quarter_chord -
                                edges[static_cast<std::size_t>(j)].quarter_chord)
                                   .norm());
    lat.element_size.push_back(std::min(lat.column_width.back(), st[static_cast<std::size_t>(j)].chord / nc));
  }
  const auto np = static_cast<std::size_t>(nc * ns);
  lat.collocation.resize(np);
  lat.normal.resize(np);
  lat.area.resize(np);
  lat.panel_centre.resize(np);
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j < ns; ++j) {
      const auto p = static_cast<std::size_t>(i * ns + j);
      lat.collocation[p] = 0.5 * (at(j, (i + 0.75) * dxi) + at(j + 1, (i + 0.75) * dxi));
      const Eigen::Vector3d n = (lat.node(i + 1, j + 1) - lat.node(i, j)).cross(lat.node(i, j + 1) - lat.node(i + 1, j));
      const Eigen::Vector3d c0 = at(j, i * dxi), c1 = at(j + 1, i * dxi), c2 = at(j + 1, (i + 1) * dxi),
                            c3 = at(j, (i + 1) * dxi);
      lat.area[p] = 0.5 * (c2 - c0).cross(c1 - c3).norm();
      lat.panel_centre[p] = 0.25 * (c0 + c1 + c2 + c3);
      const double scale = (c2 - c0).squaredNorm() + (c1 - c3).squaredNorm();
      if (!(n.norm() > 1e-12 * scale) || !(lat.area[p] > 1e-12 * scale)) {
        throw std::invalid_argument("vlm: degenerate panel (" + std::to_string(i) + ", " + std::to_string(j) + ")");
      }
      lat.normal[p] = n.normalized();
    }
  }
  return lat;
}

}  // namespace swashplate::vlm
