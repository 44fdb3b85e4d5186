// Scalar reference Biot-Savart kernel. Written as the same algebra as the SIMD kernel (one shared
// radicand, guarded by a max instead of a branch) so the two agree to rounding.
#include "solvers/aero/vlm/biot_savart.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace swashplate::vlm {

namespace {
constexpr double kInvFourPi = 0.25 / std::numbers::pi;
// Floor of the radicands: keeps 0/0 out of coincident or zero-length geometry (the numerator is
// then exactly zero, so the result is zero, not NaN).
constexpr double kTiny = 1e-300;
}  // namespace

void SegmentSoA::clear() {
  for (auto* v : {&x1, &y1, &z1, &x2, &y2, &z2, &gamma, &core2}) v->clear();
}

void SegmentSoA::reserve(std::size_t n) {
  for (auto* v : {&x1, &y1, &z1, &x2, &y2, &z2, &gamma, &core2}) v->reserve(n);
}

void SegmentSoA::push(const double* a, const double* b, double circulation, double core_radius_squared) {
  x1.push_back(a[0]);
  y1.push_back(a[1]);
  z1.push_back(a[2]);
  x2.push_back(b[0]);
  y2.push_back(b[1]);
  z2.push_back(b[2]);
  gamma.push_back(circulation);
  core2.push_back(core_radius_squared);
}

void PointSoA::resize(std::size_t n) {
  x.resize(n);
  y.resize(n);
  z.resize(n);
}

void PointSoA::clear() {
  x.clear();
  y.clear();
  z.clear();
}

void PointSoA::push(double px, double py, double pz) {
  x.push_back(px);
  y.push_back(py);
  z.push_back(pz);
}

namespace {

// The core model is a template parameter so the reference loop does not branch on it per segment;
// always inlined so the scalar reference is a fair (call-free) baseline for the SIMD kernel.
template <CoreModel kModel>
[[gnu::always_inline]] inline void segmentVelocityT(const double* p, const double* a, const double* b, double gamma, double core2,
                             double* velocity) {
  const double r1x = p[0] - a[0], r1y = p[1] - a[1], r1z = p[2] - a[2];
  const double r2x = p[0] - b[0], r2y = p[1] - b[1], r2z = p[2] - b[2];
  const double r0x = b[0] - a[0], r0y = b[1] - a[1], r0z = b[2] - a[2];
  const double cx = r1y * r2z - r1z * r2y;
  const double cy = r1z * r2x - r1x * r2z;
  const double cz = r1x * r2y - r1y * r2x;
  const double c2 = cx * cx + cy * cy + cz * cz;  // |r1 x r2|^2 = h^2 |r0|^2
  const double r1s = r1x * r1x + r1y * r1y + r1z * r1z;
  const double r2s = r2x * r2x + r2y * r2y + r2z * r2z;
  const double r0s = r0x * r0x + r0y * r0y + r0z * r0z;
  const double n1 = std::sqrt(r1s);
  const double n2 = std::sqrt(r2s);
  const double d1 = r0x * r1x + r0y * r1y + r0z * r1z;  // r0.r1
  const double d2 = r0x * r2x + r0y * r2y + r0z * r2z;  // r0.r2 = r0.r1 - |r0|^2
  // The core acts on the distance to the segment, not to its line: |r0| times the distance past
  // the nearer end along the line is ex (0 when p projects onto the segment), so that
  // cs = |c|^2 + ex^2 = h_s^2 |r0|^2 with h_s the distance from p to the segment.
  const double ex = std::max(0.0, -d1) + std::max(0.0, d2);
  const double cs = c2 + ex * ex;
  // The singular factor: r0.(r1/|r1| - r2/|r2|) / (|r1| |r2| |c|^2) = num / (|r1| |r2| |c|^2) where p
  // projects onto the segment (r0.r1 >= 0 >= r0.r2: no cancellation in num), and the equal
  // (|r1| + |r2|) / (|r1| |r2| (|r1| |r2| + r1.r2)) past its ends (there r1.r2 > 0: no cancellation
  // in the denominator, and no 0/0 on the line's extension). Times the core factor
  // cs / sqrt(cs^2 + rc^4 |r0|^4) (Vatistas) or (1 - exp(-cs / (rc^2 |r0|^2))) (Lamb-Oseen), the
  // |c|^2 = cs of the first form cancels: numer / (|r1| |r2| den) with
  // Selected arithmetically (w is 0 or 1, both forms finite: exact), not by a branch that random
  // segments would mispredict.
  const double w = ex > 0.0 ? 1.0 : 0.0;
  const double dot12 = r1x * r2x + r1y * r2y + r1z * r2z;
  const double numer = w * ((n1 + n2) * cs) + (1.0 - w) * (d1 * n2 - d2 * n1);
  const double den = w * (n1 * n2 + dot12) + (1.0 - w);
  double scale = 0.0;
  if constexpr (kModel == CoreModel::kVatistas) {
    // Vatistas n = 2 on h_s: |c|^2 -> sqrt(cs^2 + rc^4 |r0|^4).
    const double t = core2 * r0s;
    const double q = cs * cs + t * t;
    scale = gamma * kInvFourPi * numer / std::max(den * n1 * n2 * std::sqrt(q), kTiny);
  } else {
    // (1 - exp(-x)) / cs = f(x) / (rc^2 |r0|^2), x = h_s^2/rc^2, f(x) = (1 - e^-x)/x.
    const double d = 1.0 / std::max(r0s * core2 * n1 * n2 * den, kTiny);
    const double x = cs / std::max(r0s * core2, kTiny);
    const double f = x < 1e-12 ? 1.0 - 0.5 * x : -std::expm1(-x) / x;
    scale = gamma * kInvFourPi * numer * f * d;
  }
  velocity[0] = scale * cx;
  velocity[1] = scale * cy;
  velocity[2] = scale * cz;
}

template <CoreModel kModel>
void sumScalar(const SegmentSoA& s, const PointSoA& targets, PointSoA& out) {
  const std::size_t nt = targets.size();
  const std::size_t ns = s.size();
  out.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    const double p[3] = {targets.x[i], targets.y[i], targets.z[i]};
    double u[3] = {0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < ns; ++k) {
      const double a[3] = {s.x1[k], s.y1[k], s.z1[k]};
      const double b[3] = {s.x2[k], s.y2[k], s.z2[k]};
      double v[3];
      segmentVelocityT<kModel>(p, a, b, s.gamma[k], s.core2[k], v);
      u[0] += v[0];
      u[1] += v[1];
      u[2] += v[2];
    }
    out.x[i] = u[0];
    out.y[i] = u[1];
    out.z[i] = u[2];
  }
}

}  // namespace

void segmentVelocity(const double* p, const double* a, const double* b, double gamma, double core2,
                     CoreModel model, double* velocity) {
  if (model == CoreModel::kVatistas) {
    segmentVelocityT<CoreModel::kVatistas>(p, a, b, gamma, core2, velocity);
  } else {
    segmentVelocityT<CoreModel::kLambOseen>(p, a, b, gamma, core2, velocity);
  }
}

void inducedVelocityScalar(const SegmentSoA& s, const PointSoA& targets, CoreModel model, PointSoA& out) {
  if (model == CoreModel::kVatistas) {
    sumScalar<CoreModel::kVatistas>(s, targets, out);
  } else {
    sumScalar<CoreModel::kLambOseen>(s, targets, out);
  }
}

}  // namespace swashplate::vlm

namespace swashplate::vlm {
namespace detail {
void inducedVelocityAvx2(const SegmentSoA& s, const PointSoA& targets, CoreModel model, PointSoA& out,
                         int threads, bool shared_nodes);
void prepareSegmentsAvx2(const SegmentSoA& s, CoreModel model, PreparedSegments& pre);
void accumulateRangesAvx2(const PreparedSegments& pre, const std::uint32_t* ranges, std::size_t range_count,
                          const double* px, const double* py, const double* pz, std::size_t n, double* ux,
                          double* uy, double* uz);
}  // namespace detail

void prepareSegments(const SegmentSoA& segments, CoreModel model, PreparedSegments& pre) {
  // The same loop either way; it lives in the AVX2 unit only so that both kernels read one layout.
  if (simdAvailable()) {
    detail::prepareSegmentsAvx2(segments, model, pre);
  } else {
    pre.model = model;
    pre.source = &segments;
    pre.g.resize(segments.size());
  }
}

PreparedSegments prepareSegments(const SegmentSoA& segments, CoreModel model) {
  PreparedSegments pre;
  prepareSegments(segments, model, pre);
  return pre;
}

void accumulateSegmentRanges(const PreparedSegments& pre, const std::uint32_t* ranges, std::size_t range_count,
                             const double* px, const double* py, const double* pz, std::size_t n, double* ux,
                             double* uy, double* uz) {
  if (n == 0) return;
  if (simdAvailable()) {
    detail::accumulateRangesAvx2(pre, ranges, range_count, px, py, pz, n, ux, uy, uz);
    return;
  }
  const SegmentSoA& s = *pre.source;
  for (std::size_t i = 0; i < n; ++i) {
    const double p[3] = {px[i], py[i], pz[i]};
    for (std::size_t m = 0; m < range_count; ++m) {
      for (std::uint32_t k = ranges[2 * m]; k < ranges[2 * m + 1]; ++k) {
        const double a[3] = {s.x1[k], s.y1[k], s.z1[k]};
        const double b[3] = {s.x2[k], s.y2[k], s.z2[k]};
        double v[3];
        segmentVelocity(p, a, b, s.gamma[k], s.core2[k], pre.model, v);
        ux[i] += v[0];
        uy[i] += v[1];
        uz[i] += v[2];
      }
    }
  }
}

bool simdAvailable() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

void inducedVelocitySimd(const SegmentSoA& segments, const PointSoA& targets, CoreModel model, PointSoA& out,
                         int threads, bool shared_nodes) {
  if (simdAvailable()) {
    detail::inducedVelocityAvx2(segments, targets, model, out, threads, shared_nodes);
  } else {
    inducedVelocityScalar(segments, targets, model, out);
  }
}

}  // namespace swashplate::vlm
