// Lifting-surface geometry: per-station input and the vortex-ring lattice built from it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <limits>
#include <span>
#include <vector>

namespace swashplate::vlm {

// One wet-surface station (strip), in the undeformed blade. Stations are ordered root to tip and
// their strips [span_start, span_end] tile the span; each strip becomes one spanwise column of
// the lattice, so strip theory and the vortex lattice see the same blade.
struct StationGeometry {
  double span_position = 0.0;  // m, spanwise coordinate of the reference (quarter-chord) point
  double span_start = 0.0;     // m, spanwise start of the strip
  double span_end = 0.0;       // m, spanwise end of the strip, > span_start
  double chord = 0.0;          // m, > 0
  double twist = 0.0;          // rad, built-in twist about e1, nose up positive, added to the kinematics
};

// Kinematics of one station reference point and frame, inertial (docs/FRAMES.md).
struct StationKinematics {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, quarter-chord point
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // station -> inertial (w, x, y, z)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               // m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // rad/s, spatial omega
};

// Section drag coefficient cd(alpha [rad], Mach [-]) -> [-], e.g. from an airfoil table.
using ProfileDragFunction = std::function<double(double alpha, double mach)>;

struct SurfaceDefinition {
  std::vector<StationGeometry> stations;  // root to tip
  int chordwise_panels = 4;               // -, nc, from the case
  ProfileDragFunction profile_drag;       // optional; empty = inviscid
  // Chord at the root and tip lattice edges (m). NaN keeps the end station's chord; 0 closes an
  // elliptic or pointed tip. Interior edges interpolate the neighbouring stations linearly in span.
  double root_edge_chord = std::numeric_limits<double>::quiet_NaN();
  double tip_edge_chord = std::numeric_limits<double>::quiet_NaN();
};

// Vortex-ring lattice of one surface at one instant. Node (r, j): r = 0..nc chordwise ring edges
// (r = 0 a quarter panel behind the leading edge, r = nc a quarter panel behind the trailing
// edge), j = 0..ns spanwise edges at the strip bounds. Ring (i, j) has corners (i, j), (i, j+1),
// (i+1, j+1), (i+1, j); positive circulation runs +e1 along its leading segment and lifts along +e3.
struct Lattice {
  int nc = 0;  // chordwise panels
  int ns = 0;  // spanwise panels = stations
  std::vector<Eigen::Vector3d> nodes;         // m, (nc+1)*(ns+1), index r*(ns+1)+j
  std::vector<Eigen::Vector3d> collocation;   // m, nc*ns, index i*ns+j, 3/4 of each panel
  std::vector<Eigen::Vector3d> normal;        // -, unit, ~ +e3
  std::vector<double> area;                   // m^2, of the geometric panel
  std::vector<Eigen::Vector3d> panel_centre;  // m, where the dGamma/dt force acts
  std::vector<double> column_width;           // m, spanwise width of each column (edge to edge)
  // Element size of each column, min(width, chord / nc) (m): the scale of the vortex cores, so a
  // wide strip does not get a core larger than its panels are long.
  std::vector<double> element_size;
  // Station frames with the built-in twist applied, inertial.
  std::vector<Eigen::Matrix3d> frame;         // columns e1, e2, e3
  std::vector<Eigen::Vector3d> reference;     // m, station reference points
  std::vector<Eigen::Vector3d> velocity;      // m/s
  std::vector<Eigen::Vector3d> angular_velocity;  // rad/s

  Eigen::Vector3d& node(int r, int j) { return nodes[static_cast<std::size_t>(r * (ns + 1) + j)]; }
  const Eigen::Vector3d& node(int r, int j) const { return nodes[static_cast<std::size_t>(r * (ns + 1) + j)]; }
  // Rigid-chord velocity of a point that moves with station j (m/s).
  Eigen::Vector3d pointVelocity(int j, const Eigen::Vector3d& x) const {
    const auto k = static_cast<std::size_t>(j);
    return velocity[k] + angular_velocity[k].cross(x - reference[k]);
  }
};

// Builds the lattice; throws std::invalid_argument on a size mismatch, a NaN, a non-positive
// chord or strip width, or a degenerate panel.
Lattice buildLattice(const SurfaceDefinition& surface, std::span<const StationKinematics> kinematics);

}  // namespace swashplate::vlm
