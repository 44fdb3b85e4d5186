// Planar test wings shared by the unit and validation tests.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "solvers/aero/vlm/surface.hpp"

namespace swashplate::vlm::testing {

// Station frame of a wing in the inertial x-y plane: e1 = +y (span), e2 = -x (toward the leading
// edge, the air flows along +x), e3 = +z.
inline Eigen::Quaterniond wingOrientation() {
  Eigen::Matrix3d r;
  r << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  return Eigen::Quaterniond(r);
}

struct TestWing {
  SurfaceDefinition surface;
  std::vector<StationKinematics> kinematics;
  double area = 0.0;  // m^2, sum of strip chord * width
};

// A wing from tip to tip (span b, m) with ns strips, cosine spaced when asked, straight quarter-
// chord line along y, chord(y) in m.
inline TestWing makeWing(double b, int ns, int nc, bool cosine, const std::function<double(double)>& chord) {
  TestWing w;
  w.surface.chordwise_panels = nc;
  std::vector<double> edge;
  for (int j = 0; j <= ns; ++j) {
    const double f = static_cast<double>(j) / ns;
    edge.push_back(cosine ? -0.5 * b * std::cos(std::numbers::pi * f) : b * (f - 0.5));
  }
  for (int j = 0; j < ns; ++j) {
    StationGeometry g;
    g.span_start = edge[static_cast<std::size_t>(j)];
    g.span_end = edge[static_cast<std::size_t>(j + 1)];
    g.span_position = 0.5 * (g.span_start + g.span_end);
    g.chord = chord(g.span_position);
    w.surface.stations.push_back(g);
    StationKinematics k;
    k.position = Eigen::Vector3d(0.0, g.span_position, 0.0);
    k.orientation = wingOrientation();
    w.kinematics.push_back(k);
    w.area += g.chord * (g.span_end - g.span_start);
  }
  return w;
}

}  // namespace swashplate::vlm::testing
