// AVX2/FMA Biot-Savart kernel. This translation unit alone is compiled for x86-64-v3 (see
// CMakeLists.txt); biot_savart.cpp dispatches to it only when the CPU has AVX2 and FMA.
//
// Layout: 4 targets per register (lanes), segments broadcast one at a time, so the inner loop has
// no gathers, no tails and no branches. Per-segment quantities (r0 = b - a, |r0|^2, the core term,
// Gamma/4pi) are computed once per call, not per interaction.
//
// Operation count per interaction (lane), the basis of kFlopsPerInteraction* (add/sub/mul/max = 1,
// fma = 2, sqrt = 1, div = 1):
//   r1 = p - a 3, r2 = r1 - r0 3, c = r1 x r2 9, |c|^2 5, |r1|^2 5, |r2|^2 5, 2 sqrt 2,
//   r0.r1 5, r0.r2 5, num 3, ex 4, cs 2, cmp 1, n1 n2 1, r1.r2 5, numer 3, den 2 -> 63 common
//   Vatistas:   q 2, n12 den sqrt 2, sqrt 1, max 1, g numer 1, div 1, accumulate 6 -> 14, total 77
//   Lamb-Oseen: nd 1, den 1, max 1, div 1, x 2, series 22, min 1, exp 35, 1-e 1, div 1,
//               select 2, scale 3, accumulate 6                                -> 77, total 140
// (the 18 of ex .. den are the core on the distance to the segment, see kernelScale).
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <type_traits>
#include <vector>

#include "solvers/aero/vlm/biot_savart.hpp"

namespace swashplate::vlm::detail {

namespace {

constexpr double kInvFourPi = 0.25 / std::numbers::pi;

// Lane types: the kernel's algebra below is written once, for 4 doubles per register (the direct
// kernel) and for 8 floats (the tree code's single-precision near field, accumulateFloatBlockAvx2).
struct D4 {
  using V = __m256d;
  using S = double;
  static constexpr S kTiny = 1e-300;
  static V set1(S x) { return _mm256_set1_pd(x); }
  static V bcast(const S* p) { return _mm256_broadcast_sd(p); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V max(V a, V b) { return _mm256_max_pd(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
  static V fmsub(V a, V b, V c) { return _mm256_fmsub_pd(a, b, c); }
  static V sqrt(V a) { return _mm256_sqrt_pd(a); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V positive(V a) { return _mm256_cmp_pd(a, _mm256_setzero_pd(), _CMP_GT_OQ); }  // mask a > 0
  static V select(V if_false, V if_true, V mask) { return _mm256_blendv_pd(if_false, if_true, mask); }
};
struct F8 {
  using V = __m256;
  using S = float;
  static constexpr S kTiny = 1e-30f;
  static V set1(S x) { return _mm256_set1_ps(x); }
  static V bcast(const S* p) { return _mm256_broadcast_ss(p); }
  static V add(V a, V b) { return _mm256_add_ps(a, b); }
  static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V max(V a, V b) { return _mm256_max_ps(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V fmsub(V a, V b, V c) { return _mm256_fmsub_ps(a, b, c); }
  static V sqrt(V a) { return _mm256_sqrt_ps(a); }
  static V div(V a, V b) { return _mm256_div_ps(a, b); }
  static V positive(V a) { return _mm256_cmp_ps(a, _mm256_setzero_ps(), _CMP_GT_OQ); }
  static V select(V if_false, V if_true, V mask) { return _mm256_blendv_ps(if_false, if_true, mask); }
};

using SegmentPre = PreparedSegments;

// exp(-y) for y in [0, 700]: Cody-Waite reduction by ln 2 and a degree-12 Taylor polynomial on
// |r| <= ln2/2 (truncation 2e-17 relative), scaled by 2^n through the exponent bits.
inline __m256d expNeg(__m256d y) {
  const __m256d z = _mm256_sub_pd(_mm256_setzero_pd(), y);
  const __m256d n = _mm256_round_pd(_mm256_mul_pd(z, _mm256_set1_pd(std::numbers::log2e)),
                                    _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(6.93147180369123816490e-01), z);
  r = _mm256_fnmadd_pd(n, _mm256_set1_pd(1.90821492927058770002e-10), r);
  __m256d e = _mm256_set1_pd(1.0 / 479001600.0);  // 1/12!
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 39916800.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 3628800.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 362880.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 40320.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 5040.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 720.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 120.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 24.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0 / 6.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(0.5));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0));
  e = _mm256_fmadd_pd(e, r, _mm256_set1_pd(1.0));
  const __m256i ni = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(n));
  const __m256i bits = _mm256_slli_epi64(_mm256_add_epi64(ni, _mm256_set1_epi64x(1023)), 52);
  return _mm256_mul_pd(e, _mm256_castsi256_pd(bits));
}

// (1 - exp(-x)) / x for x >= 0, branch-free: a series below 0.1 (where 1 - exp loses digits),
// the exponential above, blended.
inline __m256d oneMinusExpOverX(__m256d x) {
  static constexpr double kSeries[12] = {1.0,
                                         -1.0 / 2.0,
                                         1.0 / 6.0,
                                         -1.0 / 24.0,
                                         1.0 / 120.0,
                                         -1.0 / 720.0,
                                         1.0 / 5040.0,
                                         -1.0 / 40320.0,
                                         1.0 / 362880.0,
                                         -1.0 / 3628800.0,
                                         1.0 / 39916800.0,
                                         -1.0 / 479001600.0};
  __m256d s = _mm256_set1_pd(kSeries[11]);
  for (int k = 10; k >= 0; --k) s = _mm256_fmadd_pd(s, x, _mm256_set1_pd(kSeries[k]));
  const __m256d xe = _mm256_max_pd(_mm256_min_pd(x, _mm256_set1_pd(700.0)), _mm256_set1_pd(0.1));
  const __m256d big = _mm256_div_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), expNeg(xe)), _mm256_max_pd(x, xe));
  const __m256d small = _mm256_cmp_pd(x, _mm256_set1_pd(0.1), _CMP_LT_OQ);
  return _mm256_blendv_pd(big, s, small);
}

// The regularized kernel's scale for 4 lanes (see segmentVelocityT in biot_savart.cpp for the
// algebra): the core acts on the distance h_s from p to the segment, cs = h_s^2 |r0|^2 =
// |c|^2 + ex^2, ex = max(0, -r0.r1) + max(0, r0.r2); inside the segment's span the singular factor
// is num / (|r1| |r2| |c|^2), past its ends (|r1| + |r2|) / (|r1| |r2| (|r1| |r2| + r1.r2)), both
// free of cancellation where they are used. Still one divide and no extra square root.
template <class L, CoreModel kModel>
inline typename L::V kernelScale(typename L::V r1x, typename L::V r1y, typename L::V r1z, typename L::V r2x,
                                 typename L::V r2y, typename L::V r2z, typename L::V c2, typename L::V n1,
                                 typename L::V n2, typename L::V d1, typename L::V d2, typename L::V g,
                                 typename L::V core) {
  using V = typename L::V;
  const V zero = L::set1(0);
  const V ex = L::add(L::max(zero, L::sub(zero, d1)), L::max(zero, d2));
  const V cs = L::fmadd(ex, ex, c2);
  const V outside = L::positive(ex);
  const V n12 = L::mul(n1, n2);
  const V dot12 = L::fmadd(r1z, r2z, L::fmadd(r1y, r2y, L::mul(r1x, r2x)));
  const V num = L::fmsub(d1, n2, L::mul(d2, n1));
  const V numer = L::select(num, L::mul(L::add(n1, n2), cs), outside);
  const V den = L::select(L::set1(1), L::add(n12, dot12), outside);
  const V tiny = L::set1(L::kTiny);
  if constexpr (kModel == CoreModel::kVatistas) {
    const V q = L::fmadd(cs, cs, core);  // core = (rc^2 r0^2)^2
    const V rad = L::max(L::mul(L::mul(n12, den), L::sqrt(q)), tiny);
    return L::div(L::mul(g, numer), rad);
  } else {
    static_assert(std::is_same_v<L, D4>, "Lamb-Oseen runs in double only");
    const __m256d nd = _mm256_mul_pd(n12, den);
    const __m256d d = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_max_pd(_mm256_mul_pd(core, nd), tiny));
    const __m256d xx = _mm256_mul_pd(_mm256_mul_pd(cs, d), nd);  // core = rc^2 r0^2: xx = h_s^2 / rc^2
    return _mm256_mul_pd(_mm256_mul_pd(g, numer), _mm256_mul_pd(oneMinusExpOverX(xx), d));
  }
}

// The common tail of both paths: r0, r1 = p - a, r2 = p - b and |r1|, |r2| of the lanes given,
// adds the velocity of a segment with (broadcast) Gamma/(4 pi) g and core term `core` to (ux, uy, uz).
template <class L, CoreModel kModel>
inline void addSegment(typename L::V r0x, typename L::V r0y, typename L::V r0z, typename L::V r1x,
                       typename L::V r1y, typename L::V r1z, typename L::V r2x, typename L::V r2y,
                       typename L::V r2z, typename L::V n1, typename L::V n2, typename L::V g, typename L::V core,
                       typename L::V& ux, typename L::V& uy, typename L::V& uz) {
  using V = typename L::V;
  const V cx = L::fmsub(r1y, r2z, L::mul(r1z, r2y));
  const V cy = L::fmsub(r1z, r2x, L::mul(r1x, r2z));
  const V cz = L::fmsub(r1x, r2y, L::mul(r1y, r2x));
  const V c2 = L::fmadd(cz, cz, L::fmadd(cy, cy, L::mul(cx, cx)));
  const V d1 = L::fmadd(r0z, r1z, L::fmadd(r0y, r1y, L::mul(r0x, r1x)));
  const V d2 = L::fmadd(r0z, r2z, L::fmadd(r0y, r2y, L::mul(r0x, r2x)));
  const V scale = kernelScale<L, kModel>(r1x, r1y, r1z, r2x, r2y, r2z, c2, n1, n2, d1, d2, g, core);
  ux = L::fmadd(scale, cx, ux);
  uy = L::fmadd(scale, cy, uy);
  uz = L::fmadd(scale, cz, uz);
}

// The double form for segment k of the prepared segments.
template <CoreModel kModel>
inline void addSegment(const SegmentPre& s, std::size_t k, __m256d r0x, __m256d r0y, __m256d r0z, __m256d r1x,
                       __m256d r1y, __m256d r1z, __m256d r2x, __m256d r2y, __m256d r2z, __m256d n1, __m256d n2,
                       __m256d& ux, __m256d& uy, __m256d& uz) {
  addSegment<D4, kModel>(r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z, n1, n2, D4::bcast(&s.g[k]),
                         D4::bcast(&s.core[k]), ux, uy, uz);
}

// Adds the velocity of segments [k0, k1) at 4 targets to (ox, oy, oz).
template <CoreModel kModel>
inline void block(const SegmentPre& s, std::size_t k0, std::size_t k1, const double* px, const double* py,
                  const double* pz, double* ox, double* oy, double* oz) {
  const __m256d x = _mm256_loadu_pd(px);
  const __m256d y = _mm256_loadu_pd(py);
  const __m256d z = _mm256_loadu_pd(pz);
  __m256d ux = _mm256_loadu_pd(ox);
  __m256d uy = _mm256_loadu_pd(oy);
  __m256d uz = _mm256_loadu_pd(oz);
  for (std::size_t k = k0; k < k1; ++k) {
    const __m256d r0x = _mm256_broadcast_sd(&s.r0x[k]);
    const __m256d r0y = _mm256_broadcast_sd(&s.r0y[k]);
    const __m256d r0z = _mm256_broadcast_sd(&s.r0z[k]);
    const __m256d r1x = _mm256_sub_pd(x, _mm256_broadcast_sd(&s.ax[k]));
    const __m256d r1y = _mm256_sub_pd(y, _mm256_broadcast_sd(&s.ay[k]));
    const __m256d r1z = _mm256_sub_pd(z, _mm256_broadcast_sd(&s.az[k]));
    const __m256d r2x = _mm256_sub_pd(r1x, r0x);
    const __m256d r2y = _mm256_sub_pd(r1y, r0y);
    const __m256d r2z = _mm256_sub_pd(r1z, r0z);
    const __m256d r1s = _mm256_fmadd_pd(r1z, r1z, _mm256_fmadd_pd(r1y, r1y, _mm256_mul_pd(r1x, r1x)));
    const __m256d r2s = _mm256_fmadd_pd(r2z, r2z, _mm256_fmadd_pd(r2y, r2y, _mm256_mul_pd(r2x, r2x)));
    addSegment<kModel>(s, k, r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z, _mm256_sqrt_pd(r1s), _mm256_sqrt_pd(r2s),
                       ux, uy, uz);
  }
  _mm256_storeu_pd(ox, ux);
  _mm256_storeu_pd(oy, uy);
  _mm256_storeu_pd(oz, uz);
}

// Segments are swept in tiles that stay in L2 while a group of target blocks reuses them; a
// wake of 1e4+ segments (64 bytes each in the loop) would otherwise stream from L3 for every 4 targets.
constexpr std::size_t kSegmentTile = 1024;
constexpr std::ptrdiff_t kBlocksPerGroup = 8;

template <CoreModel kModel>
void run(const SegmentPre& pre, std::size_t ns, const PointSoA& t, PointSoA& out, int threads) {
  const std::size_t nt = t.size();
  const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>((nt + 3) / 4);
  const std::ptrdiff_t ngroups = (nb + kBlocksPerGroup - 1) / kBlocksPerGroup;
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
  // Dynamic groups: on a shared machine one core is often busy, and a static split would wait for it.
#pragma omp parallel for schedule(dynamic, 2) num_threads(nthreads)
  for (std::ptrdiff_t grp = 0; grp < ngroups; ++grp) {
    const std::ptrdiff_t b0 = grp * kBlocksPerGroup;
    const std::ptrdiff_t b1 = std::min(nb, b0 + kBlocksPerGroup);
    // Targets of the group, padded to whole blocks by repeating the last target.
    double px[4 * kBlocksPerGroup], py[4 * kBlocksPerGroup], pz[4 * kBlocksPerGroup];
    double ox[4 * kBlocksPerGroup] = {}, oy[4 * kBlocksPerGroup] = {}, oz[4 * kBlocksPerGroup] = {};
    const std::size_t i0 = static_cast<std::size_t>(b0) * 4;
    const std::size_t count = static_cast<std::size_t>(b1 - b0) * 4;
    for (std::size_t l = 0; l < count; ++l) {
      const std::size_t i = std::min(i0 + l, nt - 1);
      px[l] = t.x[i];
      py[l] = t.y[i];
      pz[l] = t.z[i];
    }
    for (std::size_t k0 = 0; k0 < ns; k0 += kSegmentTile) {
      const std::size_t k1 = std::min(ns, k0 + kSegmentTile);
      for (std::size_t l = 0; l < count; l += 4) {
        block<kModel>(pre, k0, k1, px + l, py + l, pz + l, ox + l, oy + l, oz + l);
      }
    }
    for (std::size_t l = 0; l < count && i0 + l < nt; ++l) {
      out.x[i0 + l] = ox[l];
      out.y[i0 + l] = oy[l];
      out.z[i0 + l] = oz[l];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Shared-node path. In a lattice or wake grid every node ends about four segments, so |p - node|
// (a sqrt per lane) is computed once per node instead of twice per segment: per interaction the
// sqrt/divide unit then sees about 1.5 sqrt + 1 div instead of 3 sqrt + 1 div, and that unit is
// what bounds this kernel. Chosen automatically when the endpoints are shared enough.

struct NodePre {
  std::vector<double> x, y, z;      // unique endpoints
  std::vector<std::int32_t> i1, i2;  // per segment, indices into the nodes
};

// Merges equal endpoints (==, so -0 and +0 are one node); false when the segments do not share
// enough of them. This is serial work in every call: a hash table with linear probing that gives
// up as soon as the distinct endpoints reach 0.8 per segment, so segments that share nothing (a
// bound vortex lattice, the kernel benchmark) cost a fraction of a millisecond. It was a sort of
// all 2n endpoints, about 2 ms for 4,096 segments, which held the 2-thread scaling of such a call
// at 1.6-1.7 (docs/PERFORMANCE.md, session 5). Node ids follow first appearance; runNodes sums
// per segment, so the numbering does not change any result.
bool buildNodes(const SegmentSoA& s, NodePre& np) {
  const std::size_t n = s.size();
  if (n < 64 || n > (std::size_t{1} << 29)) return false;
  const std::size_t max_nodes = (8 * n - 1) / 10;  // worth it only below 0.8 nodes per segment
  std::size_t capacity = 1;
  while (capacity < 2 * max_nodes + 2) capacity <<= 1;
  thread_local std::vector<std::uint32_t> table;  // node id + 1, 0: empty (kept: page faults cost)
  table.assign(capacity, 0);
  np.x.clear();
  np.y.clear();
  np.z.clear();
  np.x.reserve(max_nodes);
  np.y.reserve(max_nodes);
  np.z.reserve(max_nodes);
  np.i1.resize(n);
  np.i2.resize(n);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v == 0.0 ? 0.0 : v); };
  // The node of one endpoint, or -1 once there are too many.
  const auto node = [&](double x, double y, double z) -> std::int32_t {
    std::uint64_t h = bits(x) * 0x9E3779B97F4A7C15ull ^ bits(y) * 0xC2B2AE3D27D4EB4Full ^ bits(z) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    for (std::size_t slot = h & (capacity - 1);; slot = (slot + 1) & (capacity - 1)) {
      const std::uint32_t v = table[slot];
      if (v == 0) {
        if (np.x.size() >= max_nodes) return -1;
        np.x.push_back(x);
        np.y.push_back(y);
        np.z.push_back(z);
        table[slot] = static_cast<std::uint32_t>(np.x.size());
        return static_cast<std::int32_t>(np.x.size() - 1);
      }
      if (np.x[v - 1] == x && np.y[v - 1] == y && np.z[v - 1] == z) return static_cast<std::int32_t>(v - 1);
    }
  };
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t a = node(s.x1[k], s.y1[k], s.z1[k]);
    const std::int32_t b = a < 0 ? -1 : node(s.x2[k], s.y2[k], s.z2[k]);
    if (b < 0) return false;
    np.i1[k] = a;
    np.i2[k] = b;
  }
  return true;
}

// |p - node| of one node for the 4 lanes, aligned for a single aligned load.
struct alignas(32) Lane4 {
  double v[4];
};

// One segment k with end points (ax, ay, az) and (bx, by, bz) and their precomputed distances n1,
// n2 to the 4 targets (x, y, z), added to (ux, uy, uz): the shared-node paths' inner step.
template <CoreModel kModel>
inline void nodeSegment(const SegmentPre& s, std::size_t k, __m256d x, __m256d y, __m256d z, const double* ax,
                        const double* ay, const double* az, const double* bx, const double* by, const double* bz,
                        const double* norm1, const double* norm2, __m256d& ux, __m256d& uy, __m256d& uz) {
  const __m256d r0x = _mm256_broadcast_sd(&s.r0x[k]);
  const __m256d r0y = _mm256_broadcast_sd(&s.r0y[k]);
  const __m256d r0z = _mm256_broadcast_sd(&s.r0z[k]);
  const __m256d r1x = _mm256_sub_pd(x, _mm256_broadcast_sd(ax));
  const __m256d r1y = _mm256_sub_pd(y, _mm256_broadcast_sd(ay));
  const __m256d r1z = _mm256_sub_pd(z, _mm256_broadcast_sd(az));
  const __m256d r2x = _mm256_sub_pd(x, _mm256_broadcast_sd(bx));
  const __m256d r2y = _mm256_sub_pd(y, _mm256_broadcast_sd(by));
  const __m256d r2z = _mm256_sub_pd(z, _mm256_broadcast_sd(bz));
  addSegment<kModel>(s, k, r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z, _mm256_loadu_pd(norm1),
                     _mm256_loadu_pd(norm2), ux, uy, uz);
}

template <CoreModel kModel>
inline void nodeBlock(const SegmentPre& s, const NodePre& np, std::size_t ns, Lane4* norms, const double* px,
                      const double* py, const double* pz, double* ox, double* oy, double* oz) {
  const __m256d x = _mm256_loadu_pd(px);
  const __m256d y = _mm256_loadu_pd(py);
  const __m256d z = _mm256_loadu_pd(pz);
  const std::size_t nn = np.x.size();
  for (std::size_t m = 0; m < nn; ++m) {
    const __m256d rx = _mm256_sub_pd(x, _mm256_broadcast_sd(&np.x[m]));
    const __m256d ry = _mm256_sub_pd(y, _mm256_broadcast_sd(&np.y[m]));
    const __m256d rz = _mm256_sub_pd(z, _mm256_broadcast_sd(&np.z[m]));
    _mm256_store_pd(norms[m].v,
                    _mm256_sqrt_pd(_mm256_fmadd_pd(rz, rz, _mm256_fmadd_pd(ry, ry, _mm256_mul_pd(rx, rx)))));
  }
  __m256d ux = _mm256_setzero_pd();
  __m256d uy = _mm256_setzero_pd();
  __m256d uz = _mm256_setzero_pd();
  for (std::size_t k = 0; k < ns; ++k) {
    const auto a = static_cast<std::size_t>(np.i1[k]);
    const auto b = static_cast<std::size_t>(np.i2[k]);
    nodeSegment<kModel>(s, k, x, y, z, &np.x[a], &np.y[a], &np.z[a], &np.x[b], &np.y[b], &np.z[b], norms[a].v,
                        norms[b].v, ux, uy, uz);
  }
  _mm256_storeu_pd(ox, ux);
  _mm256_storeu_pd(oy, uy);
  _mm256_storeu_pd(oz, uz);
}

template <CoreModel kModel>
void runNodes(const SegmentPre& pre, const NodePre& np, std::size_t ns, const PointSoA& t, PointSoA& out,
              int threads) {
  const std::size_t nt = t.size();
  const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>((nt + 3) / 4);
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(nthreads)
  {
    // Per-thread node distances of the current 4 targets, 32-byte aligned for aligned loads.
    std::vector<Lane4> norms(np.x.size());
#pragma omp for schedule(dynamic, 8)
    for (std::ptrdiff_t b = 0; b < nb; ++b) {
      const std::size_t i0 = static_cast<std::size_t>(b) * 4;
      double px[4], py[4], pz[4], ox[4], oy[4], oz[4];
      for (std::size_t l = 0; l < 4; ++l) {
        const std::size_t i = std::min(i0 + l, nt - 1);
        px[l] = t.x[i];
        py[l] = t.y[i];
        pz[l] = t.z[i];
      }
      nodeBlock<kModel>(pre, np, ns, norms.data(), px, py, pz, ox, oy, oz);
      for (std::size_t l = 0; l < 4 && i0 + l < nt; ++l) {
        out.x[i0 + l] = ox[l];
        out.y[i0 + l] = oy[l];
        out.z[i0 + l] = oz[l];
      }
    }
  }
}

}  // namespace

void prepareSegmentsAvx2(const SegmentSoA& s, CoreModel model, PreparedSegments& pre) {
  const std::size_t ns = s.size();
  for (auto* v : {&pre.ax, &pre.ay, &pre.az, &pre.r0x, &pre.r0y, &pre.r0z, &pre.core, &pre.g}) v->resize(ns);
  for (std::size_t k = 0; k < ns; ++k) {
    pre.ax[k] = s.x1[k];
    pre.ay[k] = s.y1[k];
    pre.az[k] = s.z1[k];
    pre.r0x[k] = s.x2[k] - s.x1[k];
    pre.r0y[k] = s.y2[k] - s.y1[k];
    pre.r0z[k] = s.z2[k] - s.z1[k];
    const double r0s = pre.r0x[k] * pre.r0x[k] + pre.r0y[k] * pre.r0y[k] + pre.r0z[k] * pre.r0z[k];
    const double t = s.core2[k] * r0s;
    pre.core[k] = model == CoreModel::kVatistas ? t * t : t;
    pre.g[k] = s.gamma[k] * kInvFourPi;
  }
  pre.model = model;
  pre.source = &s;
}

void accumulateRangesAvx2(const PreparedSegments& pre, const std::uint32_t* ranges, std::size_t range_count,
                          const double* px, const double* py, const double* pz, std::size_t n, double* ux,
                          double* uy, double* uz) {
  for (std::size_t i0 = 0; i0 < n; i0 += 4) {
    // One block of 4 targets, padded by repeating the last; only the real lanes are written back.
    double x[4], y[4], z[4], ox[4], oy[4], oz[4];
    for (std::size_t l = 0; l < 4; ++l) {
      const std::size_t i = std::min(i0 + l, n - 1);
      x[l] = px[i];
      y[l] = py[i];
      z[l] = pz[i];
      ox[l] = ux[i];
      oy[l] = uy[i];
      oz[l] = uz[i];
    }
    for (std::size_t m = 0; m < range_count; ++m) {
      if (pre.model == CoreModel::kVatistas) {
        block<CoreModel::kVatistas>(pre, ranges[2 * m], ranges[2 * m + 1], x, y, z, ox, oy, oz);
      } else {
        block<CoreModel::kLambOseen>(pre, ranges[2 * m], ranges[2 * m + 1], x, y, z, ox, oy, oz);
      }
    }
    for (std::size_t l = 0; l < 4 && i0 + l < n; ++l) {
      ux[i0 + l] = ox[l];
      uy[i0 + l] = oy[l];
      uz[i0 + l] = oz[l];
    }
  }
}

void accumulateFloatBlockAvx2(const FloatSegments& f, std::size_t k0, std::size_t k1, const float* px,
                              const float* py, const float* pz, double* ox, double* oy, double* oz) {
  // The float sums go into double every kFlush segments: the terms of a filament add coherently.
  constexpr std::size_t kFlush = 16;
  const __m256 x = _mm256_loadu_ps(px), y = _mm256_loadu_ps(py), z = _mm256_loadu_ps(pz);
  __m256d dx[2] = {_mm256_loadu_pd(ox), _mm256_loadu_pd(ox + 4)};
  __m256d dy[2] = {_mm256_loadu_pd(oy), _mm256_loadu_pd(oy + 4)};
  __m256d dz[2] = {_mm256_loadu_pd(oz), _mm256_loadu_pd(oz + 4)};
  for (std::size_t c0 = k0; c0 < k1; c0 += kFlush) {
    __m256 ux = _mm256_setzero_ps(), uy = _mm256_setzero_ps(), uz = _mm256_setzero_ps();
    const std::size_t c1 = std::min(k1, c0 + kFlush);
    for (std::size_t k = c0; k < c1; ++k) {
      const __m256 r1x = _mm256_sub_ps(x, _mm256_broadcast_ss(&f.ax[k]));
      const __m256 r1y = _mm256_sub_ps(y, _mm256_broadcast_ss(&f.ay[k]));
      const __m256 r1z = _mm256_sub_ps(z, _mm256_broadcast_ss(&f.az[k]));
      // r2 from the stored end point, not r1 - r0: a target on it gets exactly 0 (FloatSegments).
      const __m256 r2x = _mm256_sub_ps(x, _mm256_broadcast_ss(&f.bx[k]));
      const __m256 r2y = _mm256_sub_ps(y, _mm256_broadcast_ss(&f.by[k]));
      const __m256 r2z = _mm256_sub_ps(z, _mm256_broadcast_ss(&f.bz[k]));
      const __m256 n1 = _mm256_sqrt_ps(_mm256_fmadd_ps(r1z, r1z, _mm256_fmadd_ps(r1y, r1y, _mm256_mul_ps(r1x, r1x))));
      const __m256 n2 = _mm256_sqrt_ps(_mm256_fmadd_ps(r2z, r2z, _mm256_fmadd_ps(r2y, r2y, _mm256_mul_ps(r2x, r2x))));
      addSegment<F8, CoreModel::kVatistas>(_mm256_broadcast_ss(&f.r0x[k]), _mm256_broadcast_ss(&f.r0y[k]),
                                           _mm256_broadcast_ss(&f.r0z[k]), r1x, r1y, r1z, r2x, r2y, r2z, n1, n2,
                                           _mm256_broadcast_ss(&f.g[k]), _mm256_broadcast_ss(&f.core[k]), ux, uy,
                                           uz);
    }
    dx[0] = _mm256_add_pd(dx[0], _mm256_cvtps_pd(_mm256_castps256_ps128(ux)));
    dx[1] = _mm256_add_pd(dx[1], _mm256_cvtps_pd(_mm256_extractf128_ps(ux, 1)));
    dy[0] = _mm256_add_pd(dy[0], _mm256_cvtps_pd(_mm256_castps256_ps128(uy)));
    dy[1] = _mm256_add_pd(dy[1], _mm256_cvtps_pd(_mm256_extractf128_ps(uy, 1)));
    dz[0] = _mm256_add_pd(dz[0], _mm256_cvtps_pd(_mm256_castps256_ps128(uz)));
    dz[1] = _mm256_add_pd(dz[1], _mm256_cvtps_pd(_mm256_extractf128_ps(uz, 1)));
  }
  _mm256_storeu_pd(ox, dx[0]);
  _mm256_storeu_pd(ox + 4, dx[1]);
  _mm256_storeu_pd(oy, dy[0]);
  _mm256_storeu_pd(oy + 4, dy[1]);
  _mm256_storeu_pd(oz, dz[0]);
  _mm256_storeu_pd(oz + 4, dz[1]);
}

void inducedVelocityAvx2(const SegmentSoA& s, const PointSoA& targets, CoreModel model, PointSoA& out,
                         int threads, bool shared_nodes) {
  const std::size_t ns = s.size();
  // Kept per calling thread between calls: a wake's arrays are fresh pages on every call otherwise,
  // and a page fault is expensive on a virtual machine (the solver calls this every step).
  thread_local SegmentPre pre;
  prepareSegmentsAvx2(s, model, pre);
  out.resize(targets.size());
  if (targets.size() == 0) return;
  thread_local NodePre np;
  // The node sort costs about as much as 50 targets save, so few targets (a collocation solve, a
  // probe) take the independent-segment path; it was a quarter of a prescribed-wake run's time.
  constexpr std::size_t kMinTargetsForSharedNodes = 256;
  if (shared_nodes && targets.size() >= kMinTargetsForSharedNodes && buildNodes(s, np)) {
    if (model == CoreModel::kVatistas) {
      runNodes<CoreModel::kVatistas>(pre, np, ns, targets, out, threads);
    } else {
      runNodes<CoreModel::kLambOseen>(pre, np, ns, targets, out, threads);
    }
  } else if (model == CoreModel::kVatistas) {
    run<CoreModel::kVatistas>(pre, ns, targets, out, threads);
  } else {
    run<CoreModel::kLambOseen>(pre, ns, targets, out, threads);
  }
}

}  // namespace swashplate::vlm::detail
