#include "solvers/aero/vlm/uvlm_solver.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <future>
#include <numbers>
#include <stdexcept>
#include <string>

namespace swashplate::vlm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSquireAlpha = 1.25643;  // Lamb-Oseen core constant

Eigen::Vector3d vec(const std::vector<double>& v, std::size_t i) {
  return Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
}

void setVec(std::vector<double>& v, std::size_t i, const Eigen::Vector3d& x) {
  v[3 * i] = x.x();
  v[3 * i + 1] = x.y();
  v[3 * i + 2] = x.z();
}

void push(SegmentSoA& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma, double core2) {
  s.push(a.data(), b.data(), gamma, core2);
}

// Circulation of wake ring (r, j), zero outside the ring rows: the net segment strengths below
// follow from it.
double wakeGamma(const WakeState& w, int ns, int r, int j) {
  if (r < 0 || r >= w.rows - 1 || j < 0 || j >= ns) return 0.0;
  return w.gamma[static_cast<std::size_t>(r * ns + j)];
}

}  // namespace

UvlmSolver::UvlmSolver(std::vector<SurfaceDefinition> surfaces, SolverOptions options)
    : surfaces_(std::move(surfaces)), options_(options), direct_(options.threads), evaluator_(&direct_) {
  if (surfaces_.empty()) throw std::invalid_argument("vlm: no surfaces");
  for (const auto& s : surfaces_) {
    if (s.stations.empty() || s.chordwise_panels < 1) throw std::invalid_argument("vlm: empty surface");
    panels_ += s.stations.size() * static_cast<std::size_t>(s.chordwise_panels);
  }
  if (options_.core_model == CoreModel::kLambOseen &&
      !(options_.bound_core_fraction > 0.0 && options_.wake_core_fraction > 0.0)) {
    throw std::invalid_argument("vlm: the Lamb-Oseen core needs positive core fractions");
  }
  const HelicalFarWake& f = options_.far_wake;
  if (f.enabled) {
    if (!(std::isfinite(f.rotation_rate) && f.rotation_rate != 0.0)) {
      throw std::invalid_argument("vlm: far_wake.rotation_rate must be a finite, non-zero rate (rad/s), found " +
                                  std::to_string(f.rotation_rate));
    }
    if (!(f.revolutions > 0.0 && f.revolutions <= 1e4)) {
      throw std::invalid_argument("vlm: far_wake.revolutions must be in (0, 1e4], found " +
                                  std::to_string(f.revolutions));
    }
    if (!(f.min_depth >= 0.0 && std::isfinite(f.min_depth)) || !(f.max_revolutions >= f.revolutions)) {
      throw std::invalid_argument("vlm: far_wake.min_depth must be finite and >= 0 m and max_revolutions >= "
                                  "revolutions, found " + std::to_string(f.min_depth) + " m and " +
                                  std::to_string(f.max_revolutions));
    }
    if (f.segments_per_revolution < 1) {
      throw std::invalid_argument("vlm: far_wake.segments_per_revolution must be >= 1, found " +
                                  std::to_string(f.segments_per_revolution));
    }
    if (!(f.axis.allFinite() && f.axis.norm() > 0.0) || !f.centre.allFinite()) {
      throw std::invalid_argument("vlm: far_wake.axis must be a finite non-zero vector and centre finite");
    }
  }
  if ((f.enabled || options_.prescribed_start) && options_.max_wake_rows == std::numeric_limits<int>::max() &&
      !std::isfinite(options_.max_wake_age)) {
    throw std::invalid_argument("vlm: the far wake and the prescribed start need the free-wake length: set "
                                "max_wake_rows or max_wake_age");
  }
  state_.wakes.resize(surfaces_.size());
  state_.bound_gamma.resize(surfaces_.size());
  loads_.resize(surfaces_.size());
  pressure_jump_.resize(surfaces_.size());
  for (std::size_t k = 0; k < surfaces_.size(); ++k) {
    state_.bound_gamma[k].assign(surfaces_[k].stations.size() * static_cast<std::size_t>(surfaces_[k].chordwise_panels),
                                 0.0);
    loads_[k].resize(surfaces_[k].stations.size());
  }
}

void UvlmSolver::buildLattices(std::span<const std::vector<StationKinematics>> kinematics) {
  if (kinematics.size() != surfaces_.size()) {
    throw std::invalid_argument("vlm: kinematics for " + std::to_string(kinematics.size()) + " surfaces, expected " +
                                std::to_string(surfaces_.size()));
  }
  lattices_.clear();
  for (std::size_t k = 0; k < surfaces_.size(); ++k) lattices_.push_back(buildLattice(surfaces_[k], kinematics[k]));
}

double UvlmSolver::boundCore2(const Lattice& lat, int index, bool chordwise) const {
  double width;
  if (!chordwise) {
    width = lat.element_size[static_cast<std::size_t>(index)];
  } else {
    const int a = std::max(index - 1, 0);
    const int b = std::min(index, lat.ns - 1);
    width = 0.5 * (lat.element_size[static_cast<std::size_t>(a)] + lat.element_size[static_cast<std::size_t>(b)]);
  }
  const double rc = options_.bound_core_fraction * width;
  return rc * rc;
}

double UvlmSolver::wakeCore2(const WakeState& w, int row_a, int row_b, double core0) const {
  const double age = 0.5 * (w.age[static_cast<std::size_t>(row_a)] + w.age[static_cast<std::size_t>(row_b)]);
  return core0 * core0 + 4.0 * kSquireAlpha * options_.core_growth_delta * options_.kinematic_viscosity * age;
}

void UvlmSolver::appendBoundSegments(SegmentSoA& s, const std::vector<WakeState>* wakes,
                                     std::vector<BoundOwner>* owners) const {
  if (owners != nullptr) owners->clear();
  for (std::size_t k = 0; k < lattices_.size(); ++k) {
    const Lattice& lat = lattices_[k];
    const auto& g = state_.bound_gamma[k];
    const int nc = lat.nc, ns = lat.ns;
    auto gamma = [&](int r, int j) {
      return (r < 0 || r >= nc || j < 0 || j >= ns) ? 0.0 : g[static_cast<std::size_t>(r * ns + j)];
    };
    const int surf = static_cast<int>(k);
    for (int r = 0; r <= nc; ++r) {
      for (int j = 0; j < ns; ++j) {
        double gam = gamma(r, j) - gamma(r - 1, j);
        if (r == nc && wakes != nullptr) gam += wakeGamma((*wakes)[k], ns, 0, j);
        push(s, lat.node(r, j), lat.node(r, j + 1), gam, boundCore2(lat, j, false));
        if (owners != nullptr) owners->push_back({surf, j, -1, r});
      }
    }
    for (int j = 0; j <= ns; ++j) {
      for (int r = 0; r < nc; ++r) {
        push(s, lat.node(r, j), lat.node(r + 1, j), gamma(r, j - 1) - gamma(r, j), boundCore2(lat, j, true));
        if (owners != nullptr) owners->push_back({surf, j > 0 ? j - 1 : j, (j > 0 && j < ns) ? j : -1, -1});
      }
    }
  }
}

void UvlmSolver::appendWakeSegments(SegmentSoA& s, const std::vector<WakeState>& wakes, bool skip_first_row) const {
  const double drift = farWakeDrift(wakes);
  for (std::size_t k = 0; k < wakes.size(); ++k) {
    const WakeState& w = wakes[k];
    if (w.rows < 2) continue;
    const int ns = static_cast<int>(surfaces_[k].stations.size());
    auto node = [&](int r, int j) { return vec(w.nodes, static_cast<std::size_t>(r * (ns + 1) + j)); };
    // With a far wake the oldest rings continue into its ring row (circulation farGamma), so the
    // oldest node row carries only the difference.
    const bool far = farWakeAttached(w, drift);
    for (int r = skip_first_row ? 1 : 0; r < w.rows; ++r) {
      for (int j = 0; j < ns; ++j) {
        double gam = wakeGamma(w, ns, r, j) - wakeGamma(w, ns, r - 1, j);
        if (far && r == w.rows - 1) gam += farGamma(w, ns, j);
        // The first row lies on the trailing edge: it gets the bound core, so that it cancels the
        // bound trailing-edge segment exactly where the two carry the same circulation.
        const double core2 = r == 0 && k < lattices_.size()
                                 ? boundCore2(lattices_[k], j, false)
                                 : wakeCore2(w, r, r, w.core0[static_cast<std::size_t>(j)]);
        push(s, node(r, j), node(r, j + 1), gam, core2);
      }
    }
    for (int j = 0; j <= ns; ++j) {
      const double c0 = 0.5 * (w.core0[static_cast<std::size_t>(std::max(j - 1, 0))] +
                               w.core0[static_cast<std::size_t>(std::min(j, ns - 1))]);
      for (int r = 0; r < w.rows - 1; ++r) {
        push(s, node(r, j), node(r + 1, j), wakeGamma(w, ns, r, j - 1) - wakeGamma(w, ns, r, j),
             wakeCore2(w, r, r + 1, c0));
      }
    }
    if (far) appendFarWake(s, w, k, drift);
  }
}

double UvlmSolver::farWakeDrift(const std::vector<WakeState>& wakes) const {
  const HelicalFarWake& f = options_.far_wake;
  if (!f.enabled) return kNaN;
  const Eigen::Vector3d axis = f.axis.normalized();
  const double period = 2.0 * std::numbers::pi / std::abs(f.rotation_rate);
  double drift = 0.0, height = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < wakes.size(); ++k) {
    const WakeState& w = wakes[k];
    if (!w.truncated || w.rows < 2) continue;
    const int ns = static_cast<int>(surfaces_[k].stations.size());
    const int last = w.rows - 1;
    // Least-squares slope of the tip filament's axial position against age over the oldest
    // revolution (a fit, not two nodes: the oldest nodes wander as the free wake rolls up).
    const double from = w.age[static_cast<std::size_t>(last)] - period;
    double sa = 0.0, sh = 0.0, saa = 0.0, sah = 0.0;
    int m = 0;
    for (int r = 1; r <= last; ++r) {
      const double a = w.age[static_cast<std::size_t>(r)];
      if (a < from) continue;
      const double h = axis.dot(vec(w.nodes, static_cast<std::size_t>(r * (ns + 1) + ns)) - f.centre);
      sa += a;
      sh += h;
      saa += a * a;
      sah += a * h;
      ++m;
    }
    const double den = m * saa - sa * sa;
    if (m < 2 || !(den > 0.0)) continue;
    drift += (m * sah - sa * sh) / den;
    height += oldestTipHeight(w, k);
    ++count;
  }
  if (count == 0) return kNaN;
  drift /= count;
  // Attached only while it carries the wake away from the rotor: the tip filaments' oldest
  // nodes lie on the side they drift to.
  if (f.downstream_only && !(drift < 0.0)) return kNaN;
  return drift * height > 0.0 ? drift : kNaN;
}

double UvlmSolver::farGamma(const WakeState& w, int ns, int j) const {
  return wakeGamma(w, ns, options_.far_wake.quasi_steady ? 0 : w.rows - 2, j);
}

bool UvlmSolver::farWakeAttached(const WakeState& w, double drift) const {
  return std::isfinite(drift) && w.truncated && w.rows >= 2;
}

void UvlmSolver::appendFarWake(SegmentSoA& s, const WakeState& w, std::size_t surface, double drift) const {
  const HelicalFarWake& f = options_.far_wake;
  const int ns = static_cast<int>(surfaces_[surface].stations.size());
  const Eigen::Vector3d axis = f.axis.normalized();
  const int n = farWakeSegments(w, surface, drift);
  const double step_age = farStepAge();
  const int last = w.rows - 1;
  const double age0 = w.age[static_cast<std::size_t>(last)];
  const double growth = 4.0 * kSquireAlpha * options_.core_growth_delta * options_.kinematic_viscosity;
  // Node q of filament j: the oldest free node turned back by Omega da about the axis and moved
  // by drift da along it, da = q step_age.
  auto node = [&](int q, int j) {
    const Eigen::Vector3d x0 = vec(w.nodes, static_cast<std::size_t>(last * (ns + 1) + j));
    const double da = q * step_age;
    return Eigen::Vector3d(f.centre + Eigen::AngleAxisd(-f.rotation_rate * da, axis) * (x0 - f.centre) +
                           drift * da * axis);
  };
  auto gamma = [&](int j) { return j < 0 || j >= ns ? 0.0 : farGamma(w, ns, j); };
  for (int j = 0; j <= ns; ++j) {
    const double g = gamma(j - 1) - gamma(j);
    const double c0 = 0.5 * (w.core0[static_cast<std::size_t>(std::max(j - 1, 0))] +
                             w.core0[static_cast<std::size_t>(std::min(j, ns - 1))]);
    Eigen::Vector3d a = node(0, j);
    for (int q = 1; q <= n; ++q) {
      const Eigen::Vector3d b = node(q, j);
      push(s, a, b, g, c0 * c0 + growth * (age0 + (q - 0.5) * step_age));
      a = b;
    }
  }
  // The far end closes the rings (the starting vortex, now far away).
  for (int j = 0; j < ns; ++j) {
    const double c0 = w.core0[static_cast<std::size_t>(j)];
    push(s, node(n, j), node(n, j + 1), -gamma(j), c0 * c0 + growth * (age0 + n * step_age));
  }
}

double UvlmSolver::farStepAge() const {
  const HelicalFarWake& f = options_.far_wake;
  return 2.0 * std::numbers::pi / std::abs(f.rotation_rate) / f.segments_per_revolution;
}

double UvlmSolver::oldestTipHeight(const WakeState& w, std::size_t surface) const {
  const HelicalFarWake& f = options_.far_wake;
  const int ns = static_cast<int>(surfaces_[surface].stations.size());
  return f.axis.normalized().dot(vec(w.nodes, static_cast<std::size_t>((w.rows - 1) * (ns + 1) + ns)) - f.centre);
}

int UvlmSolver::farWakeSegments(const WakeState& w, std::size_t surface, double drift) const {
  const HelicalFarWake& f = options_.far_wake;
  const int per_rev = f.segments_per_revolution;
  int n = std::max(1, static_cast<int>(std::ceil(f.revolutions * per_rev)));
  if (f.min_depth > 0.0) {
    // The far end sits at the oldest tip node's height plus drift times the far wake's age span.
    const double per_segment = std::abs(drift) * farStepAge();  // m along the axis
    const double missing = f.min_depth - std::abs(oldestTipHeight(w, surface));
    const int cap = static_cast<int>(std::ceil(f.max_revolutions * per_rev));
    if (missing > 0.0 && per_segment > 0.0) n = std::max(n, std::min(cap, static_cast<int>(std::ceil(missing / per_segment))));
  }
  return n;
}

UvlmSolver::FarWakeExtent UvlmSolver::farWakeExtent(std::size_t surface) const {
  const WakeState& w = state_.wakes.at(surface);
  const double drift = farWakeDrift(state_.wakes);
  if (!farWakeAttached(w, drift)) return {};
  const int n = farWakeSegments(w, surface, drift);
  // Downstream is where the wake drifts (drift and the height share their sign when attached).
  return {static_cast<double>(n) / options_.far_wake.segments_per_revolution,
          std::abs(oldestTipHeight(w, surface) + drift * n * farStepAge())};
}

void UvlmSolver::appendWakeNodes(PointSoA& targets) const {
  for (const WakeState& w : state_.wakes) {
    for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) targets.push(w.nodes[3 * i], w.nodes[3 * i + 1], w.nodes[3 * i + 2]);
  }
}

std::vector<Eigen::Vector3d> UvlmSolver::allNodes() const {
  std::vector<Eigen::Vector3d> x;
  for (const auto& lat : lattices_) x.insert(x.end(), lat.nodes.begin(), lat.nodes.end());
  return x;
}

bool UvlmSolver::latticeMovedRigidly() const {
  const std::vector<Eigen::Vector3d> x = allNodes();
  const std::vector<Eigen::Vector3d>& y = lu_nodes_;
  if (x.size() != y.size() || x.empty()) return false;
  // Kabsch: the best rotation and translation taking the factored lattice onto the current one.
  Eigen::Vector3d cx = Eigen::Vector3d::Zero(), cy = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    cx += x[i];
    cy += y[i];
  }
  cx /= static_cast<double>(x.size());
  cy /= static_cast<double>(y.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double size = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    h += (y[i] - cy) * (x[i] - cx).transpose();
    size = std::max(size, (y[i] - cy).norm());
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if ((r * (y[i] - cy) + cx - x[i]).norm() > options_.rigid_tolerance * size) return false;
  }
  return true;
}

Eigen::MatrixXd UvlmSolver::influenceMatrix(const Eigen::Vector3d* steady_direction, double steady_length) const {
  // Unit-circulation rings, as segments, in global panel order (surface, then i*ns+j).
  struct Ring {
    Eigen::Vector3d p[4];
    double core2[4];
    bool steady_te;
    Eigen::Vector3d w[4];  // the steady wake ring attached to a trailing-edge ring
    double wcore2;
  };
  std::vector<Ring> rings;
  std::vector<Eigen::Vector3d> xc, nc_;
  for (std::size_t k = 0; k < lattices_.size(); ++k) {
    const Lattice& lat = lattices_[k];
    for (int i = 0; i < lat.nc; ++i) {
      for (int j = 0; j < lat.ns; ++j) {
        Ring ring{};
        ring.p[0] = lat.node(i, j);
        ring.p[1] = lat.node(i, j + 1);
        ring.p[2] = lat.node(i + 1, j + 1);
        ring.p[3] = lat.node(i + 1, j);
        ring.core2[0] = ring.core2[2] = boundCore2(lat, j, false);
        ring.core2[1] = boundCore2(lat, j + 1, true);
        ring.core2[3] = boundCore2(lat, j, true);
        ring.steady_te = steady_direction != nullptr && i == lat.nc - 1;
        if (ring.steady_te) {
          const Eigen::Vector3d d = steady_length * *steady_direction;
          ring.w[0] = ring.p[3];
          ring.w[1] = ring.p[2];
          ring.w[2] = ring.p[2] + d;
          ring.w[3] = ring.p[3] + d;
          const double rc = options_.wake_core_fraction * lat.element_size[static_cast<std::size_t>(j)];
          ring.wcore2 = rc * rc;
        }
        rings.push_back(ring);
        const auto p = static_cast<std::size_t>(i * lat.ns + j);
        xc.push_back(lat.collocation[p]);
        nc_.push_back(lat.normal[p]);
      }
    }
  }
  const auto n = static_cast<std::ptrdiff_t>(rings.size());
  Eigen::MatrixXd a(n, n);
  const CoreModel model = options_.core_model;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      const Ring& ring = rings[static_cast<std::size_t>(k)];
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      // A trailing-edge ring with its steady wake is a horseshoe: the two coincident trailing-edge
      // segments cancel exactly, so neither is evaluated.
      for (int e = 0; e < 4; ++e) {
        if (ring.steady_te && e == 2) continue;
        Eigen::Vector3d dv;
        segmentVelocity(xc[ui].data(), ring.p[e].data(), ring.p[(e + 1) % 4].data(), 1.0, ring.core2[e], model,
                        dv.data());
        v += dv;
      }
      if (ring.steady_te) {
        for (int e = 1; e < 4; ++e) {
          Eigen::Vector3d dv;
          segmentVelocity(xc[ui].data(), ring.w[e].data(), ring.w[(e + 1) % 4].data(), 1.0, ring.wcore2, model,
                          dv.data());
          v += dv;
        }
      }
      a(i, k) = v.dot(nc_[ui]);
    }
  }
  return a;
}

WakeConvection UvlmSolver::convection() const {
  if (options_.prescribed_start) {
    for (const WakeState& w : state_.wakes) {
      if (!w.truncated) return WakeConvection::kPrescribed;
    }
  }
  return options_.convection;
}

void UvlmSolver::advanceWake(const Eigen::Vector3d& free_stream, double dt) {
  const auto conv = convection();
  std::vector<WakeState>& wakes = state_.wakes;
  if (conv == WakeConvection::kPrescribed) {
    const Eigen::Vector3d u = free_stream + options_.prescribed_inflow;
    for (auto& w : wakes) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) setVec(w.nodes, i, vec(w.nodes, i) + dt * u);
    }
    return;
  }
  if (conv == WakeConvection::kRungeKutta2) {
    // Heun: predictor at the stored velocity, corrector with the velocity of the predicted wake
    // and the surface at its new position with its last circulation (so the corrector needs no
    // geometry beyond the saved state).
    std::vector<WakeState> predicted = wakes;
    for (auto& w : predicted) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) setVec(w.nodes, i, vec(w.nodes, i) + dt * vec(w.velocity, i));
      for (double& a : w.age) a += dt;
    }
    SegmentSoA segs;
    // The predicted first row has left the trailing edge, so it is not merged into the bound TE.
    appendBoundSegments(segs, nullptr, nullptr);
    appendWakeSegments(segs, predicted, false);
    PointSoA targets, u;
    for (const auto& w : predicted) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) targets.push(w.nodes[3 * i], w.nodes[3 * i + 1], w.nodes[3 * i + 2]);
    }
    evaluator_->evaluate(segs, targets, options_.core_model, u);
    std::size_t t = 0;
    for (auto& w : wakes) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i, ++t) {
        const Eigen::Vector3d ustar = free_stream + Eigen::Vector3d(u.x[t], u.y[t], u.z[t]);
        setVec(w.nodes, i, vec(w.nodes, i) + 0.5 * dt * (vec(w.velocity, i) + ustar));
      }
    }
  } else {
    const double ratio = state_.last_dt > 0.0 ? dt / state_.last_dt : 1.0;
    for (auto& w : wakes) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) {
        const Eigen::Vector3d un = vec(w.velocity, i);
        const Eigen::Vector3d up = vec(w.velocity_prev, i);
        Eigen::Vector3d step = un;
        // Variable-step Adams-Bashforth 2; Euler for a node's first move.
        if (conv == WakeConvection::kAdamsBashforth2 && up.allFinite()) {
          step = (1.0 + 0.5 * ratio) * un - 0.5 * ratio * up;
        }
        setVec(w.nodes, i, vec(w.nodes, i) + dt * step);
      }
    }
  }
  for (auto& w : wakes) w.velocity_prev = w.velocity;
}

void UvlmSolver::shed(double dt) {
  for (std::size_t k = 0; k < surfaces_.size(); ++k) {
    const Lattice& lat = lattices_[k];
    WakeState& w = state_.wakes[k];
    const int ns = lat.ns;
    const auto row = static_cast<std::size_t>(ns + 1);
    const std::size_t old_rows = static_cast<std::size_t>(w.rows);
    WakeState n;
    n.rows = w.rows + 1;
    n.nodes.resize(3 * row * static_cast<std::size_t>(n.rows));
    n.velocity.assign(n.nodes.size(), kNaN);
    n.velocity_prev.assign(n.nodes.size(), kNaN);
    for (int j = 0; j <= ns; ++j) setVec(n.nodes, static_cast<std::size_t>(j), lat.node(lat.nc, j));
    std::copy(w.nodes.begin(), w.nodes.end(), n.nodes.begin() + static_cast<std::ptrdiff_t>(3 * row));
    if (w.velocity_prev.size() == w.nodes.size()) {
      std::copy(w.velocity_prev.begin(), w.velocity_prev.end(),
                n.velocity_prev.begin() + static_cast<std::ptrdiff_t>(3 * row));
    }
    // Kutta: the new wake ring carries the trailing-edge circulation of the last step.
    const auto& g = state_.bound_gamma[k];
    for (int j = 0; j < ns; ++j) n.gamma.push_back(g[static_cast<std::size_t>((lat.nc - 1) * ns + j)]);
    n.gamma.insert(n.gamma.end(), w.gamma.begin(), w.gamma.end());
    n.age.push_back(0.0);
    for (std::size_t r = 0; r < old_rows; ++r) n.age.push_back(w.age[r] + dt);
    n.core0 = w.core0;
    // Truncation of the far wake by age and by ring-row count.
    while (n.rows > 1 && (n.age.back() > options_.max_wake_age || n.rows - 1 > options_.max_wake_rows)) {
      --n.rows;
      n.nodes.resize(3 * row * static_cast<std::size_t>(n.rows));
      n.velocity.resize(n.nodes.size());
      n.velocity_prev.resize(n.nodes.size());
      n.age.pop_back();
      n.gamma.resize(static_cast<std::size_t>((n.rows - 1) * ns));
      n.truncated = true;
    }
    n.truncated = n.truncated || w.truncated;
    w = std::move(n);
  }
}

std::vector<Eigen::Vector3d> UvlmSolver::inducedVelocity(std::span<const Eigen::Vector3d> points) const {
  SegmentSoA segs;
  if (!lattices_.empty()) appendBoundSegments(segs, &state_.wakes, nullptr);
  appendWakeSegments(segs, state_.wakes, !lattices_.empty());
  PointSoA t, u;
  for (const auto& p : points) t.push(p.x(), p.y(), p.z());
  evaluator_->evaluate(segs, t, options_.core_model, u);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < points.size(); ++i) out.emplace_back(u.x[i], u.y[i], u.z[i]);
  return out;
}

void UvlmSolver::computeLoads(const SegmentSoA& all, const PointSoA& u, const Eigen::Vector3d& free_stream,
                              const std::vector<std::vector<double>>* previous_gamma, double dt) {
  const double rho = options_.density;
  std::vector<std::vector<Eigen::Vector3d>> vrel_sum(lattices_.size());
  std::vector<std::vector<int>> vrel_count(lattices_.size());
  for (std::size_t k = 0; k < lattices_.size(); ++k) {
    for (auto& l : loads_[k]) l = StationLoad{};
    pressure_jump_[k].assign(static_cast<std::size_t>(lattices_[k].nc * lattices_[k].ns), 0.0);
    vrel_sum[k].assign(static_cast<std::size_t>(lattices_[k].ns), Eigen::Vector3d::Zero());
    vrel_count[k].assign(static_cast<std::size_t>(lattices_[k].ns), 0);
  }
  // Kutta-Joukowski on every bound segment with its local relative velocity.
  for (std::size_t s = 0; s < bound_owner_.size(); ++s) {
    const BoundOwner& o = bound_owner_[s];
    const auto k = static_cast<std::size_t>(o.surface);
    const Lattice& lat = lattices_[k];
    const Eigen::Vector3d a(all.x1[s], all.y1[s], all.z1[s]);
    const Eigen::Vector3d b(all.x2[s], all.y2[s], all.z2[s]);
    const Eigen::Vector3d mid = 0.5 * (a + b);
    Eigen::Vector3d vsurf = lat.pointVelocity(o.column_a, mid);
    if (o.column_b >= 0) vsurf = 0.5 * (vsurf + lat.pointVelocity(o.column_b, mid));
    const Eigen::Vector3d vrel = free_stream + Eigen::Vector3d(u.x[s], u.y[s], u.z[s]) - vsurf;
    const Eigen::Vector3d f = rho * all.gamma[s] * vrel.cross(b - a);
    const double share = o.column_b >= 0 ? 0.5 : 1.0;
    for (int c : {o.column_a, o.column_b}) {
      if (c < 0) continue;
      StationLoad& l = loads_[k][static_cast<std::size_t>(c)];
      l.force += share * f;
      l.moment += (mid - lat.reference[static_cast<std::size_t>(c)]).cross(share * f);
    }
    // Pressure jump of the panel whose leading segment this is (the trailing-edge line belongs to
    // the last panel): the normal force over the panel area.
    if (o.row >= 0) {
      const auto p = static_cast<std::size_t>(std::min(o.row, lat.nc - 1) * lat.ns + o.column_a);
      pressure_jump_[k][p] += f.dot(lat.normal[p]) / lat.area[p];
    }
    // Relative flow of the section: the spanwise bound segments ahead of the trailing-edge line.
    if (o.row >= 0 && o.row < lat.nc) {
      vrel_sum[k][static_cast<std::size_t>(o.column_a)] += vrel;
      ++vrel_count[k][static_cast<std::size_t>(o.column_a)];
    }
  }
  for (std::size_t k = 0; k < lattices_.size(); ++k) {
    const Lattice& lat = lattices_[k];
    const auto& g = state_.bound_gamma[k];
    const auto ns = static_cast<std::size_t>(lat.ns);
    // Unsteady term: rho dGamma/dt times the panel area along its normal.
    if (previous_gamma != nullptr && dt > 0.0) {
      const auto& gp = (*previous_gamma)[k];
      for (std::size_t p = 0; p < g.size(); ++p) {
        const std::size_t j = p % ns;
        const Eigen::Vector3d f = rho * (g[p] - gp[p]) / dt * lat.area[p] * lat.normal[p];
        pressure_jump_[k][p] += rho * (g[p] - gp[p]) / dt;
        StationLoad& l = loads_[k][j];
        l.force += f;
        l.force_unsteady += f;
        l.moment += (lat.panel_centre[p] - lat.reference[j]).cross(f);
      }
    }
    for (std::size_t j = 0; j < ns; ++j) {
      StationLoad& l = loads_[k][j];
      const auto& st = surfaces_[k].stations[j];
      l.circulation = g[(static_cast<std::size_t>(lat.nc) - 1) * ns + j];
      const Eigen::Vector3d v = vrel_sum[k][j] / std::max(vrel_count[k][j], 1);
      const Eigen::Vector3d e1 = lat.frame[j].col(0), e2 = lat.frame[j].col(1), e3 = lat.frame[j].col(2);
      const Eigen::Vector3d v2 = v - v.dot(e1) * e1;  // section-plane flow
      // docs/FRAMES.md: positive when the relative air meets the section from below (-e3 side),
      // i.e. v has a +e3 component, while the section moves toward its leading edge (+e2).
      l.alpha = std::atan2(v.dot(e3), -v.dot(e2));
      l.mach = v2.norm() / options_.speed_of_sound;
      if (surfaces_[k].profile_drag && v2.norm() > 0.0) {
        const double cd = surfaces_[k].profile_drag(l.alpha, l.mach);
        const Eigen::Vector3d f = 0.5 * rho * v2.squaredNorm() * st.chord * (st.span_end - st.span_start) * cd *
                                  v2.normalized();
        l.force += f;
      }
    }
  }
}

void UvlmSolver::step(std::span<const std::vector<StationKinematics>> kinematics, const Eigen::Vector3d& free_stream,
                      double dt) {
  if (!free_stream.allFinite()) throw std::invalid_argument("vlm: NaN free stream");
  const bool first = state_.steps == 0;
  if (!first && !(dt > 0.0 && std::isfinite(dt))) throw std::invalid_argument("vlm: dt must be > 0");
  buildLattices(kinematics);
  if (!first) advanceWake(free_stream, dt);
  if (first) {
    for (std::size_t k = 0; k < surfaces_.size(); ++k) {
      const Lattice& lat = lattices_[k];
      WakeState& w = state_.wakes[k];
      w = WakeState{};
      w.rows = 1;
      for (int j = 0; j <= lat.ns; ++j) {
        const Eigen::Vector3d& x = lat.node(lat.nc, j);
        w.nodes.insert(w.nodes.end(), {x.x(), x.y(), x.z()});
      }
      w.age.push_back(0.0);
      for (double size : lat.element_size) w.core0.push_back(options_.wake_core_fraction * size);
      w.velocity.assign(w.nodes.size(), kNaN);
      w.velocity_prev.assign(w.nodes.size(), kNaN);
    }
  } else {
    shed(dt);
  }
  const std::vector<std::vector<double>> previous = state_.bound_gamma;
  solveCirculation(kinematics, free_stream);
  evaluateSystem(free_stream, first ? nullptr : &previous, dt, true);
  ++state_.steps;
  if (!first) {
    state_.time += dt;
    state_.last_dt = dt;
  }
}

void UvlmSolver::solveFrozenWake(std::span<const std::vector<StationKinematics>> kinematics,
                                 const Eigen::Vector3d& free_stream) {
  if (!free_stream.allFinite()) throw std::invalid_argument("vlm: NaN free stream");
  for (const WakeState& w : state_.wakes) {
    if (w.rows < 1) throw std::invalid_argument("vlm: solveFrozenWake needs a wake (step once, or restoreState)");
  }
  buildLattices(kinematics);
  solveCirculation(kinematics, free_stream);
  evaluateSystem(free_stream, nullptr, 0.0, false);
}

void UvlmSolver::solveCirculation(std::span<const std::vector<StationKinematics>> kinematics,
                                  const Eigen::Vector3d& free_stream) {
  // The influence matrix is invariant under rigid motion of the whole lattice (a rotor turning
  // at constant pitch), so its factorization is kept until the shape changes. It depends on the
  // lattice alone, so a new one is built and factored on its own thread while the wake's
  // influence on the collocation points (the right-hand side) is summed: the surface solve runs
  // in parallel with the wake evaluation (a deforming blade refactors every step).
  std::future<void> factorization;
  if (!lu_valid_ || !latticeMovedRigidly()) {
    state_.factored_kinematics.assign(kinematics.begin(), kinematics.end());
    factorization = std::async(std::launch::async, [this] {
      lu_.compute(influenceMatrix(nullptr, 0.0));
      lu_nodes_ = allNodes();
    });
  }
  // No penetration: influence of the wake (known circulation) at the collocation points.
  PointSoA xc, uw;
  for (const auto& lat : lattices_) {
    for (const auto& x : lat.collocation) xc.push(x.x(), x.y(), x.z());
  }
  {
    SegmentSoA ws;
    appendWakeSegments(ws, state_.wakes, false);
    evaluator_->evaluate(ws, xc, options_.core_model, uw);
  }
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(panels_));
  {
    Eigen::Index i = 0;
    for (const auto& lat : lattices_) {
      for (std::size_t p = 0; p < lat.collocation.size(); ++p, ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const Eigen::Vector3d vs = lat.pointVelocity(static_cast<int>(p % static_cast<std::size_t>(lat.ns)), lat.collocation[p]);
        rhs(i) = -(free_stream + Eigen::Vector3d(uw.x[ui], uw.y[ui], uw.z[ui]) - vs).dot(lat.normal[p]);
      }
    }
  }
  if (factorization.valid()) {
    factorization.get();  // rethrows what the factorization threw
    lu_valid_ = true;
    ++factorizations_;
  }
  const Eigen::VectorXd gamma = lu_.solve(rhs);
  Eigen::Index i = 0;
  for (auto& g : state_.bound_gamma) {
    for (double& v : g) v = gamma(i++);
  }
}

void UvlmSolver::evaluateSystem(const Eigen::Vector3d& free_stream,
                                const std::vector<std::vector<double>>* previous_gamma, double dt,
                                bool wake_velocity) {
  // One evaluation of the whole vortex system: bound-segment midpoints (loads) and wake nodes
  // (next convection).
  SegmentSoA all;
  appendBoundSegments(all, &state_.wakes, &bound_owner_);
  const std::size_t nb = all.size();
  appendWakeSegments(all, state_.wakes, true);
  PointSoA targets, u;
  for (std::size_t s = 0; s < nb; ++s) {
    targets.push(0.5 * (all.x1[s] + all.x2[s]), 0.5 * (all.y1[s] + all.y2[s]), 0.5 * (all.z1[s] + all.z2[s]));
  }
  // The next step's convection decides whether the wake nodes need their velocity.
  const bool free_wake = wake_velocity && convection() != WakeConvection::kPrescribed;
  if (free_wake) appendWakeNodes(targets);
  evaluator_->evaluate(all, targets, options_.core_model, u);
  if (free_wake) {
    std::size_t t = nb;
    for (auto& w : state_.wakes) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i, ++t) {
        setVec(w.velocity, i, free_stream + Eigen::Vector3d(u.x[t], u.y[t], u.z[t]));
      }
    }
  } else if (wake_velocity && options_.convection != WakeConvection::kPrescribed) {
    // Prescribed start of a free wake: the velocity it moved at, so that the first free step
    // (Adams-Bashforth 2) has a history.
    const Eigen::Vector3d v = free_stream + options_.prescribed_inflow;
    for (auto& w : state_.wakes) {
      for (std::size_t i = 0; i < w.nodes.size() / 3; ++i) setVec(w.velocity, i, v);
    }
  }
  computeLoads(all, u, free_stream, previous_gamma, dt);
}

void UvlmSolver::solveSteady(std::span<const std::vector<StationKinematics>> kinematics,
                             const Eigen::Vector3d& free_stream, double wake_length) {
  if (!free_stream.allFinite() || !(free_stream.norm() > 0.0) || !(wake_length > 0.0)) {
    throw std::invalid_argument("vlm: steady solve needs a free stream and a wake length");
  }
  buildLattices(kinematics);
  const Eigen::Vector3d dir = free_stream.normalized();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(influenceMatrix(&dir, wake_length));
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(panels_));
  Eigen::Index i = 0;
  for (const auto& lat : lattices_) {
    for (std::size_t p = 0; p < lat.collocation.size(); ++p, ++i) {
      const Eigen::Vector3d vs = lat.pointVelocity(static_cast<int>(p % static_cast<std::size_t>(lat.ns)), lat.collocation[p]);
      rhs(i) = -(free_stream - vs).dot(lat.normal[p]);
    }
  }
  const Eigen::VectorXd gamma = lu.solve(rhs);
  i = 0;
  for (auto& g : state_.bound_gamma) {
    for (double& v : g) v = gamma(i++);
  }
  // The flat steady wake as one ring row per surface, for the loads.
  std::vector<WakeState> wakes(surfaces_.size());
  for (std::size_t k = 0; k < surfaces_.size(); ++k) {
    const Lattice& lat = lattices_[k];
    WakeState& w = wakes[k];
    w.rows = 2;
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j <= lat.ns; ++j) {
        const Eigen::Vector3d x = lat.node(lat.nc, j) + (r * wake_length) * dir;
        w.nodes.insert(w.nodes.end(), {x.x(), x.y(), x.z()});
      }
    }
    w.age = {0.0, 0.0};
    for (int j = 0; j < lat.ns; ++j) {
      w.gamma.push_back(state_.bound_gamma[k][static_cast<std::size_t>((lat.nc - 1) * lat.ns + j)]);
      w.core0.push_back(options_.wake_core_fraction * lat.element_size[static_cast<std::size_t>(j)]);
    }
  }
  SegmentSoA all;
  appendBoundSegments(all, &wakes, &bound_owner_);
  const std::size_t nb = all.size();
  appendWakeSegments(all, wakes, true);
  PointSoA targets, u;
  for (std::size_t s = 0; s < nb; ++s) {
    targets.push(0.5 * (all.x1[s] + all.x2[s]), 0.5 * (all.y1[s] + all.y2[s]), 0.5 * (all.z1[s] + all.z2[s]));
  }
  evaluator_->evaluate(all, targets, options_.core_model, u);
  computeLoads(all, u, free_stream, nullptr, 0.0);
}

void UvlmSolver::restoreState(const SolverState& state) {
  if (state.wakes.size() != surfaces_.size() || state.bound_gamma.size() != surfaces_.size()) {
    throw std::invalid_argument("vlm: state has the wrong number of surfaces");
  }
  for (std::size_t k = 0; k < surfaces_.size(); ++k) {
    const auto ns = surfaces_[k].stations.size();
    const WakeState& w = state.wakes[k];
    const auto rows = static_cast<std::size_t>(std::max(w.rows, 0));
    if (state.bound_gamma[k].size() != ns * static_cast<std::size_t>(surfaces_[k].chordwise_panels) ||
        w.nodes.size() != 3 * rows * (ns + 1) || w.velocity.size() != w.nodes.size() ||
        w.velocity_prev.size() != w.nodes.size() || w.age.size() != rows ||
        w.gamma.size() != (rows > 0 ? rows - 1 : 0) * ns || (rows > 0 && w.core0.size() != ns)) {
      throw std::invalid_argument("vlm: state does not match surface " + std::to_string(k));
    }
  }
  const auto& fk = state.factored_kinematics;
  if (!fk.empty()) {
    if (fk.size() != surfaces_.size()) {
      throw std::invalid_argument("vlm: state's factored kinematics has the wrong number of surfaces");
    }
    for (std::size_t k = 0; k < surfaces_.size(); ++k) {
      if (fk[k].size() != surfaces_[k].stations.size()) {
        throw std::invalid_argument("vlm: state's factored kinematics does not match surface " + std::to_string(k));
      }
    }
    // The same lattice and the same factorization code give the same bits as when it was saved.
    buildLattices(fk);
    lu_.compute(influenceMatrix(nullptr, 0.0));
    lu_nodes_ = allNodes();
    lu_valid_ = true;
  } else {
    lu_valid_ = false;
  }
  state_ = state;
}

}  // namespace swashplate::vlm
