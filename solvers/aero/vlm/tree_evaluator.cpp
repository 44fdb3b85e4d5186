// Barnes-Hut tree code for regularized vortex segments.
//
// Far field. Segment k (a -> b, circulation G) is a line of vorticity G t dl. About a cell centre X
// its vorticity moments are exact in closed form (L = b - a, d = (a + b)/2 - X):
//   M0_n = G L_n,   M1_nj = G L_n d_j,   M2_njk = G L_n (d_j d_k + L_j L_k / 12),
//   M3_njkl = G L_n (d_j d_k d_l + (L_j L_k d_l + L_j d_k L_l + d_j L_k L_l) / 12).
// With R = x - X, r = |R| and the Green's function 1/r, the Biot-Savart integral
//   u(x) = 1/(4 pi) int grad(1/|x - y|) x omega(y) dy
// expanded to third order in (y - X) is
//   u_m = 1/(4 pi) eps_min [ D1_i M0_n - D2_ij M1_nj + 1/2 D3_ijk M2_njk - 1/6 D4_ijkl M3_njkl ],
//   D1_i = -R_i/r^3,  D2_ij = 3 R_i R_j/r^5 - delta_ij/r^3,
//   D3_ijk = -15 R_i R_j R_k/r^7 + 3 (delta_ij R_k + delta_ik R_j + delta_jk R_i)/r^5,
//   D4_ijkl = 105 R_i R_j R_k R_l/r^9 - 15 (delta_ij R_k R_l + 5 more pairs)/r^7
//             + 3 (delta_ij delta_kl + delta_ik delta_jl + delta_il delta_jk)/r^5,
// with a truncation error of order (rho/r)^4 of the cell's own contribution (rho: the cell's
// radius). The octupole is kept because rotor wakes concentrate their circulation in tip vortices:
// a small cell on a tip vortex next to a target contributes a sizeable fraction of the largest
// speed, and quadrupole order needed theta ~ 0.2 for 1e-4 there. The moments are the segments' own, not those of point particles, so a segment that is
// long against its cell is still represented to that order.
//
// Regularization. The multipoles are the singular kernel. Cores are small against the distances
// at which a cell is accepted (the opening criterion keeps every accepted cell core_guard core
// radii from the nearest target), where the Vatistas factor 1/sqrt(1 + (rc/h)^4) is 1 to within
// (1/core_guard)^4/2 and Lamb-Oseen's 1 - exp(-h^2/rc^2) to within exp(-core_guard^2). h is the
// distance to the segment (biot_savart.hpp), so this holds for targets near a segment's line
// extension too; with the former line-distance core it did not, and the guard had to be 40.
// Everything nearer goes through the direct kernel's algebra with the segments' own cores, so the
// near field is regularized exactly as without the tree (in single precision by default, below).
//
// Vectorization. The far field of a cell is rewritten as one polynomial in R and 1/r^2 per
// output (farCoefficients, 108 coefficients), evaluated for 8 targets per AVX2 register in single
// precision (farFieldAvx2; its dot products run as short independent FMA chains beside the
// reciprocal square root); farField is the scalar double form for CPUs without AVX2.
//
// Precision (session 6). Both kernels of an evaluation run in single precision on AVX2, 8 lanes
// instead of 4, with positions relative to a nearby centre (the first target of a far-field call,
// the source leaf's centre in the near field) and float sums flushed into double every 16-32
// terms. The tree's error bound is 1e-4 of the largest speed and its truncation error 3e-5 to
// 8e-5; single precision adds ~1e-7 to 2e-6 (tests ThetaToZeroGivesTheDirectSumToRoundOff,
// SinglePrecisionNearFieldKeepsNodesOnTheirSegments), and the max errors of the tests and of
// vlm_bench's wakes moved by at most 1e-7 with it (6.46e-5 -> 6.45e-5). The near field falls back to the double
// kernel for Lamb-Oseen cores, out-of-range inputs (floatRangeSafe, floatCoresSafe; the far field
// then runs its scalar double form) or
// TreeOptions::single_precision = false.
//
// Upward pass. A leaf's moments are summed over its segments; every other cell's are its
// children's, shifted to its centre (shiftAddMoments, exact: the moments are polynomial), so a
// segment is summed once, not once per tree level (which cost a quarter of an evaluation).
//
// Parallelism. The targets get their own octree; each leaf (a group of nearby targets) walks the
// source tree once, with the criterion applied to its bounding sphere, and collects a far list of
// cells and a near list of segment ranges (the segments are in tree order, so a leaf is a range
// and neighbouring leaves merge). A source leaf that fails the criterion for the group's sphere
// but would pass it at the group's centre is decided again for every block of 4 of the group's
// targets with the block's own sphere (one third fewer near interactions on a rotor wake, for 9%
// more far evaluations; blocks of 8 in single precision, the kernel's width, which also lowered
// the errors: fewer leaves pass for 8 targets than for 4). The groups are shared among the OpenMP threads; each group's near field
// runs the vectorized kernel on those ranges on one thread, with the segments prepared once per
// evaluation (gathering them per group cost 4x the direct sum on a rotor wake). The setup is one
// parallel region: the target tree is a task beside the source tree, the upward pass runs its
// subtrees as tasks, and the storage of an evaluation is kept per calling thread (reallocating it
// every call cost page faults). Fewer than min_targets targets skip all this for the direct kernel.
#include "solvers/aero/vlm/tree_evaluator.hpp"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::vlm {

namespace {

constexpr double kInvFourPi = 0.25 / std::numbers::pi;
constexpr double kTwelfth = 1.0 / 12.0;

struct Node {
  std::uint32_t begin = 0, end = 0;  // range in the tree order
  std::uint32_t first_child = 0;     // children are contiguous; child_count 0: leaf
  std::uint32_t child_count = 0;
};

// Octree over points; `order` is the permutation into tree order, each node a contiguous range.
struct Octree {
  std::vector<Node> nodes;
  std::vector<std::uint32_t> order;
};

// Cubes are split at their centre; a leaf holds at most `leaf` points (or sits at the depth limit,
// which only coincident points reach).
void split(Octree& t, const std::vector<double>& px, const std::vector<double>& py, const std::vector<double>& pz,
           std::vector<std::uint32_t>& scratch, std::uint32_t node, double cx, double cy, double cz, double half,
           int leaf, int depth) {
  const std::uint32_t begin = t.nodes[node].begin, end = t.nodes[node].end;
  if (end - begin <= static_cast<std::uint32_t>(leaf) || depth >= 48) return;
  std::array<std::uint32_t, 9> count{};
  auto octant = [&](std::uint32_t i) {
    return (px[i] >= cx ? 1 : 0) | (py[i] >= cy ? 2 : 0) | (pz[i] >= cz ? 4 : 0);
  };
  for (std::uint32_t k = begin; k < end; ++k) ++count[static_cast<std::size_t>(octant(t.order[k])) + 1];
  for (std::size_t o = 1; o < 9; ++o) count[o] += count[o - 1];
  std::array<std::uint32_t, 9> start = count;
  for (std::uint32_t k = begin; k < end; ++k) {
    const std::uint32_t i = t.order[k];
    scratch[begin + start[static_cast<std::size_t>(octant(i))]++] = i;
  }
  std::copy(scratch.begin() + begin, scratch.begin() + end, t.order.begin() + begin);
  const auto first = static_cast<std::uint32_t>(t.nodes.size());
  std::uint32_t children = 0;
  for (std::size_t o = 0; o < 8; ++o) {
    if (count[o + 1] == count[o]) continue;
    Node c;
    c.begin = begin + count[o];
    c.end = begin + count[o + 1];
    t.nodes.push_back(c);
    ++children;
  }
  t.nodes[node].first_child = first;
  t.nodes[node].child_count = children;
  const double h = 0.5 * half;
  std::uint32_t c = first;
  for (std::size_t o = 0; o < 8; ++o) {
    if (count[o + 1] == count[o]) continue;
    split(t, px, py, pz, scratch, c++, cx + ((o & 1) ? h : -h), cy + ((o & 2) ? h : -h), cz + ((o & 4) ? h : -h), h,
          leaf, depth + 1);
  }
}

// Builds the octree of the points into t, reusing its storage and `scratch`.
void buildOctree(const std::vector<double>& px, const std::vector<double>& py, const std::vector<double>& pz,
                 int leaf, Octree& t, std::vector<std::uint32_t>& scratch) {
  const std::size_t n = px.size();
  t.nodes.clear();
  t.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) t.order[i] = static_cast<std::uint32_t>(i);
  Node root;
  root.end = static_cast<std::uint32_t>(n);
  t.nodes.push_back(root);
  if (n == 0) return;
  double lo[3] = {px[0], py[0], pz[0]}, hi[3] = {px[0], py[0], pz[0]};
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], px[i]);
    hi[0] = std::max(hi[0], px[i]);
    lo[1] = std::min(lo[1], py[i]);
    hi[1] = std::max(hi[1], py[i]);
    lo[2] = std::min(lo[2], pz[i]);
    hi[2] = std::max(hi[2], pz[i]);
  }
  const double half = 0.5 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  scratch.resize(n);
  split(t, px, py, pz, scratch, 0, 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]), half, leaf,
        0);
}

// A source cell: expansion centre, radius, largest core and the moments about the centre.
struct Cell {
  double x = 0.0, y = 0.0, z = 0.0;  // m, centroid of the segment midpoints
  double rho = 0.0;                  // m, centre to the farthest segment end point
  double core = 0.0;                 // m, largest core radius
  double m0[3] = {};                 // m^3/s
  double m1[3][3] = {};              // [n][j]
  double m2[3][3][3] = {};           // [n][j][k], symmetric in j, k
  double m3[3][3][3][3] = {};        // [n][j][k][l], symmetric in j, k, l
  double t3[3][3] = {};              // [n][j] = M3_njkk
};

// Centre, radius and largest core of the cell of segments [begin, end).
void cellGeometry(const SegmentSoA& s, std::uint32_t begin, std::uint32_t end, Cell& c) {
  double cx = 0.0, cy = 0.0, cz = 0.0;
  for (std::uint32_t k = begin; k < end; ++k) {
    cx += 0.5 * (s.x1[k] + s.x2[k]);
    cy += 0.5 * (s.y1[k] + s.y2[k]);
    cz += 0.5 * (s.z1[k] + s.z2[k]);
  }
  const double inv = 1.0 / static_cast<double>(end - begin);
  c.x = cx * inv;
  c.y = cy * inv;
  c.z = cz * inv;
  double rho2 = 0.0, core2 = 0.0;
  for (std::uint32_t k = begin; k < end; ++k) {
    const double a[3] = {s.x1[k] - c.x, s.y1[k] - c.y, s.z1[k] - c.z};
    const double b[3] = {s.x2[k] - c.x, s.y2[k] - c.y, s.z2[k] - c.z};
    rho2 = std::max({rho2, a[0] * a[0] + a[1] * a[1] + a[2] * a[2], b[0] * b[0] + b[1] * b[1] + b[2] * b[2]});
    core2 = std::max(core2, s.core2[k]);
  }
  c.rho = std::sqrt(rho2);
  c.core = std::sqrt(core2);
}

// M2 and M3 from their sorted-index entries (j <= k <= l), and the trace T3.
void symmetrizeMoments(Cell& c) {
  for (int n = 0; n < 3; ++n) {
    for (int j = 0; j < 3; ++j) {
      for (int k2 = 0; k2 < j; ++k2) c.m2[n][j][k2] = c.m2[n][k2][j];
    }
    for (int j = 0; j < 3; ++j) {
      for (int k2 = 0; k2 < 3; ++k2) {
        for (int l2 = 0; l2 < 3; ++l2) {
          int i0 = j, i1 = k2, i2 = l2;
          if (i0 > i1) std::swap(i0, i1);
          if (i1 > i2) std::swap(i1, i2);
          if (i0 > i1) std::swap(i0, i1);
          c.m3[n][j][k2][l2] = c.m3[n][i0][i1][i2];
        }
      }
    }
  }
}

void traceMoments(Cell& c) {
  for (int n = 0; n < 3; ++n) {
    for (int j = 0; j < 3; ++j) c.t3[n][j] = c.m3[n][j][0][0] + c.m3[n][j][1][1] + c.m3[n][j][2][2];
  }
}

// A leaf's moments about its centre (cellGeometry first), from its segments.
void leafMoments(const SegmentSoA& s, std::uint32_t begin, std::uint32_t end, Cell& c) {
  for (std::uint32_t k = begin; k < end; ++k) {
    const double a[3] = {s.x1[k] - c.x, s.y1[k] - c.y, s.z1[k] - c.z};
    const double b[3] = {s.x2[k] - c.x, s.y2[k] - c.y, s.z2[k] - c.z};
    const double g = s.gamma[k];
    const double l[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double d[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    for (int n = 0; n < 3; ++n) {
      const double gl = g * l[n];
      c.m0[n] += gl;
      for (int j = 0; j < 3; ++j) {
        c.m1[n][j] += gl * d[j];
        for (int k2 = j; k2 < 3; ++k2) {
          c.m2[n][j][k2] += gl * (d[j] * d[k2] + l[j] * l[k2] * kTwelfth);
          for (int l2 = k2; l2 < 3; ++l2) {
            c.m3[n][j][k2][l2] += gl * (d[j] * d[k2] * d[l2] +
                                        (l[j] * l[k2] * d[l2] + l[j] * d[k2] * l[l2] + d[j] * l[k2] * l[l2]) * kTwelfth);
          }
        }
      }
    }
  }
  symmetrizeMoments(c);
  traceMoments(c);
}

// Adds the moments of `child` (about its centre) to `parent` about the parent's centre (M2M):
// with e = child centre - parent centre, the moments of (s + e) expand binomially,
//   M1'_nj = M1_nj + M0_n e_j,  M2'_njk = M2_njk + M1_nj e_k + M1_nk e_j + M0_n e_j e_k,
//   M3'_njkl = M3_njkl + (M2_njk e_l + M2_njl e_k + M2_nkl e_j)
//              + (M1_nj e_k e_l + M1_nk e_j e_l + M1_nl e_j e_k) + M0_n e_j e_k e_l.
// Exact: the moments of the segments are polynomial, so a parent's equal those summed over its
// segments directly (to rounding), at a cost per child instead of per segment and level.
void shiftAddMoments(const Cell& child, Cell& parent) {
  const double e[3] = {child.x - parent.x, child.y - parent.y, child.z - parent.z};
  for (int n = 0; n < 3; ++n) {
    const double m0 = child.m0[n];
    parent.m0[n] += m0;
    for (int j = 0; j < 3; ++j) {
      parent.m1[n][j] += child.m1[n][j] + m0 * e[j];
      for (int k = 0; k < 3; ++k) {
        parent.m2[n][j][k] += child.m2[n][j][k] + child.m1[n][j] * e[k] + child.m1[n][k] * e[j] + m0 * e[j] * e[k];
        for (int l = 0; l < 3; ++l) {
          parent.m3[n][j][k][l] += child.m3[n][j][k][l] + child.m2[n][j][k] * e[l] + child.m2[n][j][l] * e[k] +
                                   child.m2[n][k][l] * e[j] + child.m1[n][j] * e[k] * e[l] +
                                   child.m1[n][k] * e[j] * e[l] + child.m1[n][l] * e[j] * e[k] +
                                   m0 * e[j] * e[k] * e[l];
        }
      }
    }
  }
}

// The far field of a cell as one polynomial per output in R = x - X and 1/r^2, the constants and
// 1/(4 pi) folded in (same formulas as farField below), for the AVX2 evaluation: with
// W_in = R_i A_n + B_ni the velocity is u = R x A + (B_21 - B_12, B_02 - B_20, B_10 - B_01), and
//   A_n = r^-3 (-M0_n + r^-2 (1.5 tr M2_n - 3 M1_n.R + r^-2 (7.5 T3_n.R - 7.5 R.M2_n.R
//         + r^-2 (-17.5 M3_n:RRR)))),
//   B_ni = r^-3 (M1_ni + r^-2 (-1.5 T3_ni + 3 M2_ni.R + r^-2 7.5 M3_ni:RR)).
// RR and RRR enter through their 6 and 10 distinct products, the multiplicities folded into the
// coefficients. 108 doubles per cell: centre 3, A 3 x 24, antisymmetric B 3 x 11.
constexpr int kFarCoefs = 108;
struct alignas(32) FarCoefs {
  float c[kFarCoefs];  // single precision (farFieldAvx2); c[0..2] unused (the centre is the Cell's)
};

void farCoefficients(const Cell& c, FarCoefs& f) {
  double o[kFarCoefs] = {};
  // Distinct index pairs (xx, yy, zz, xy, xz, yz) and triples, with their multiplicities.
  static constexpr int kPair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  static constexpr double kPairMult[6] = {1, 1, 1, 2, 2, 2};
  static constexpr int kTriple[10][3] = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {0, 0, 1}, {0, 0, 2},
                                         {0, 1, 1}, {1, 1, 2}, {0, 2, 2}, {1, 2, 2}, {0, 1, 2}};
  static constexpr double kTripleMult[10] = {1, 1, 1, 3, 3, 3, 3, 3, 3, 6};
  const double k = kInvFourPi;
  for (int n = 0; n < 3; ++n) {
    double* a = o + 3 + 24 * n;
    a[0] = -k * c.m0[n];
    a[1] = 1.5 * k * (c.m2[n][0][0] + c.m2[n][1][1] + c.m2[n][2][2]);
    for (int j = 0; j < 3; ++j) a[2 + j] = -3.0 * k * c.m1[n][j];
    for (int j = 0; j < 3; ++j) a[5 + j] = 7.5 * k * c.t3[n][j];
    for (int q = 0; q < 6; ++q) a[8 + q] = -7.5 * k * kPairMult[q] * c.m2[n][kPair[q][0]][kPair[q][1]];
    for (int q = 0; q < 10; ++q) {
      a[14 + q] = -17.5 * k * kTripleMult[q] * c.m3[n][kTriple[q][0]][kTriple[q][1]][kTriple[q][2]];
    }
  }
  // u_m gets B_{na ia} - B_{nb ib}.
  static constexpr int kAnti[3][4] = {{2, 1, 1, 2}, {0, 2, 2, 0}, {1, 0, 0, 1}};
  for (int m = 0; m < 3; ++m) {
    const int na = kAnti[m][0], ia = kAnti[m][1], nb = kAnti[m][2], ib = kAnti[m][3];
    double* b = o + 75 + 11 * m;
    b[0] = k * (c.m1[na][ia] - c.m1[nb][ib]);
    b[1] = -1.5 * k * (c.t3[na][ia] - c.t3[nb][ib]);
    for (int j = 0; j < 3; ++j) b[2 + j] = 3.0 * k * (c.m2[na][ia][j] - c.m2[nb][ib][j]);
    for (int q = 0; q < 6; ++q) {
      const int j = kPair[q][0], l = kPair[q][1];
      b[5 + q] = 7.5 * k * kPairMult[q] * (c.m3[na][ia][j][l] - c.m3[nb][ib][j][l]);
    }
  }
  for (int q = 0; q < kFarCoefs; ++q) f.c[q] = static_cast<float>(o[q]);
}

[[gnu::target("avx2,fma")]] inline __m256 broadcastAvx2(const float* c, int q) { return _mm256_broadcast_ss(c + q); }

// acc + sum over t < N of c[q + t] v[t]. N is a template argument so that the loop unrolls and
// v stays in registers: with a run-time count GCC kept the loops and spilled v to the stack
// (the far field ran at a third of its FMA rate, session 6).
template <int N>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline __m256 dotAvx2(const float* c, int q, const __m256* v,
                                                                      __m256 acc) {
#pragma GCC unroll 16
  for (int t = 0; t < N; ++t) acc = _mm256_fmadd_ps(broadcastAvx2(c, q + t), v[t], acc);
  return acc;
}

// Adds the far field of `count` cells (coefficients f[far[0..count)], centres in cells) at n
// targets, 8 per AVX2 register in single precision (the last block padded by repeating the last
// target). Single precision is far below the error bound: the cell and target positions enter
// relative to the targets' first point (x0), so R = x - X keeps ~1e-7 of its length, 1/r is
// rsqrt refined by one Newton step (~1e-7), each cell's contribution is at most the largest speed
// and keeps ~1e-6 of itself, and the sums go into double every kFlush cells (docs/PERFORMANCE.md,
// session 6: max error unchanged to 2 digits on the rotor wake). Cells outer, so that a cell's
// coefficients are read from L2 once and broadcast from L1 for every block.
[[gnu::target("avx2,fma")]] void farFieldAvx2(const Cell* cells, const FarCoefs* f, const std::uint32_t* far,
                                               std::size_t count, const double* px, const double* py,
                                               const double* pz, std::size_t n, double* ux, double* uy, double* uz) {
  constexpr std::size_t kMaxBlocks = 32, kLanes = 8, kFlush = 32;
  alignas(32) float bx[kLanes * kMaxBlocks], by[kLanes * kMaxBlocks], bz[kLanes * kMaxBlocks];
  alignas(32) float ox[kLanes * kMaxBlocks], oy[kLanes * kMaxBlocks], oz[kLanes * kMaxBlocks];
  if (n == 0 || count == 0) return;
  const double x0 = px[0], y0 = py[0], z0 = pz[0];
  for (std::size_t i0 = 0; i0 < n; i0 += kLanes * kMaxBlocks) {
    const std::size_t m = std::min(n - i0, kLanes * kMaxBlocks);
    const std::size_t padded = (m + kLanes - 1) & ~(kLanes - 1);
    for (std::size_t l = 0; l < padded; ++l) {
      const std::size_t i = i0 + std::min(l, m - 1);
      bx[l] = static_cast<float>(px[i] - x0);
      by[l] = static_cast<float>(py[i] - y0);
      bz[l] = static_cast<float>(pz[i] - z0);
    }
    for (std::size_t c0 = 0; c0 < count; c0 += kFlush) {
      for (std::size_t l = 0; l < padded; ++l) ox[l] = oy[l] = oz[l] = 0.0f;
      const std::size_t c1 = std::min(count, c0 + kFlush);
      for (std::size_t ci = c0; ci < c1; ++ci) {
        const Cell& cell = cells[far[ci]];
        const float* c = f[far[ci]].c;
        const __m256 cx = _mm256_set1_ps(static_cast<float>(cell.x - x0));
        const __m256 cy = _mm256_set1_ps(static_cast<float>(cell.y - y0));
        const __m256 cz = _mm256_set1_ps(static_cast<float>(cell.z - z0));
        for (std::size_t l = 0; l < padded; l += kLanes) {
          const __m256 rx = _mm256_sub_ps(_mm256_load_ps(bx + l), cx);
          const __m256 ry = _mm256_sub_ps(_mm256_load_ps(by + l), cy);
          const __m256 rz = _mm256_sub_ps(_mm256_load_ps(bz + l), cz);
          const __m256 r2 = _mm256_fmadd_ps(rz, rz, _mm256_fmadd_ps(ry, ry, _mm256_mul_ps(rx, rx)));
          // 1/r: rsqrt (12 bits) and one Newton step, y (1.5 - 0.5 r2 y^2).
          const __m256 y = _mm256_rsqrt_ps(r2);
          const __m256 hy = _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f), r2), y);
          const __m256 ir = _mm256_mul_ps(y, _mm256_fnmadd_ps(hy, y, _mm256_set1_ps(1.5f)));
          const __m256 ir2 = _mm256_mul_ps(ir, ir);
          const __m256 ir3 = _mm256_mul_ps(ir2, ir);
          const __m256 xx = _mm256_mul_ps(rx, rx), yy = _mm256_mul_ps(ry, ry), zz = _mm256_mul_ps(rz, rz);
          const __m256 xy = _mm256_mul_ps(rx, ry), xz = _mm256_mul_ps(rx, rz), yz = _mm256_mul_ps(ry, rz);
          const __m256 r3[3] = {rx, ry, rz};
          const __m256 rr[6] = {xx, yy, zz, xy, xz, yz};
          const __m256 rrr[10] = {_mm256_mul_ps(xx, rx), _mm256_mul_ps(yy, ry), _mm256_mul_ps(zz, rz),
                                  _mm256_mul_ps(xx, ry), _mm256_mul_ps(xx, rz), _mm256_mul_ps(yy, rx),
                                  _mm256_mul_ps(yy, rz), _mm256_mul_ps(zz, rx), _mm256_mul_ps(zz, ry),
                                  _mm256_mul_ps(xy, rz)};
          __m256 A[3], B[3];
          // The polynomial dots do not depend on 1/r and run as short independent chains (at most 5
          // dependent FMAs) beside the reciprocal square root; only the Horner steps in 1/r^2 are
          // serial. One long chain per output was latency-bound (measured 1.5x slower).
#pragma GCC unroll 3
          for (int nn = 0; nn < 3; ++nn) {
            const int q = 3 + 24 * nn;
            const __m256 z = _mm256_setzero_ps();
            const __m256 d3 = _mm256_add_ps(dotAvx2<5>(c, q + 14, rrr, z), dotAvx2<5>(c, q + 19, rrr + 5, z));
            const __m256 d2 = _mm256_add_ps(dotAvx2<3>(c, q + 5, r3, dotAvx2<2>(c, q + 8, rr, z)),
                                            dotAvx2<4>(c, q + 10, rr + 2, z));
            const __m256 d1 = dotAvx2<3>(c, q + 2, r3, broadcastAvx2(c, q + 1));
            const __m256 g = _mm256_fmadd_ps(d3, ir2, d2);
            const __m256 be = _mm256_fmadd_ps(g, ir2, d1);
            A[nn] = _mm256_mul_ps(ir3, _mm256_fmadd_ps(be, ir2, broadcastAvx2(c, q)));
            const int p = 75 + 11 * nn;
            const __m256 e = _mm256_add_ps(dotAvx2<3>(c, p + 5, rr, z), dotAvx2<3>(c, p + 8, rr + 3, z));
            const __m256 h1 = dotAvx2<3>(c, p + 2, r3, broadcastAvx2(c, p + 1));
            const __m256 h = _mm256_fmadd_ps(e, ir2, h1);
            B[nn] = _mm256_mul_ps(ir3, _mm256_fmadd_ps(h, ir2, broadcastAvx2(c, p)));
          }
          const __m256 vx = _mm256_add_ps(_mm256_fmsub_ps(ry, A[2], _mm256_mul_ps(rz, A[1])), B[0]);
          const __m256 vy = _mm256_add_ps(_mm256_fmsub_ps(rz, A[0], _mm256_mul_ps(rx, A[2])), B[1]);
          const __m256 vz = _mm256_add_ps(_mm256_fmsub_ps(rx, A[1], _mm256_mul_ps(ry, A[0])), B[2]);
          _mm256_store_ps(ox + l, _mm256_add_ps(_mm256_load_ps(ox + l), vx));
          _mm256_store_ps(oy + l, _mm256_add_ps(_mm256_load_ps(oy + l), vy));
          _mm256_store_ps(oz + l, _mm256_add_ps(_mm256_load_ps(oz + l), vz));
        }
      }
      for (std::size_t l = 0; l < m; ++l) {
        ux[i0 + l] += static_cast<double>(ox[l]);
        uy[i0 + l] += static_cast<double>(oy[l]);
        uz[i0 + l] += static_cast<double>(oz[l]);
      }
    }
  }
}

// Adds the cell's far-field velocity at p to u (formulas at the top of the file).
inline void farField(const Cell& c, const double* p, double* u) {
  const double R[3] = {p[0] - c.x, p[1] - c.y, p[2] - c.z};
  const double r2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
  const double ir2 = 1.0 / r2;
  const double ir = std::sqrt(ir2);
  const double ir3 = ir * ir2, ir5 = ir3 * ir2, ir7 = ir5 * ir2, ir9 = ir7 * ir2;
  // W[i][n] collects the bracket; u_m = eps_min W_in / (4 pi).
  double W[3][3];
  double pvec[3], q[3], tr[3], sv[3][3];  // sv[n][i] = M2_nik R_k
  double b3[3][3], c3[3], tR[3];            // b3[n][i] = M3_nikl R_k R_l, c3 = b3 . R, tR = t3 . R
  for (int n = 0; n < 3; ++n) {
    for (int i = 0; i < 3; ++i) {
      double acc = 0.0;
      for (int k = 0; k < 3; ++k) {
        acc += (c.m3[n][i][k][0] * R[0] + c.m3[n][i][k][1] * R[1] + c.m3[n][i][k][2] * R[2]) * R[k];
      }
      b3[n][i] = acc;
    }
    c3[n] = b3[n][0] * R[0] + b3[n][1] * R[1] + b3[n][2] * R[2];
    tR[n] = c.t3[n][0] * R[0] + c.t3[n][1] * R[1] + c.t3[n][2] * R[2];
    pvec[n] = c.m1[n][0] * R[0] + c.m1[n][1] * R[1] + c.m1[n][2] * R[2];
    for (int i = 0; i < 3; ++i) sv[n][i] = c.m2[n][i][0] * R[0] + c.m2[n][i][1] * R[1] + c.m2[n][i][2] * R[2];
    q[n] = sv[n][0] * R[0] + sv[n][1] * R[1] + sv[n][2] * R[2];
    tr[n] = c.m2[n][0][0] + c.m2[n][1][1] + c.m2[n][2][2];
  }
  for (int i = 0; i < 3; ++i) {
    for (int n = 0; n < 3; ++n) {
      const double t1 = -R[i] * ir3 * c.m0[n];
      const double t2 = -(3.0 * R[i] * pvec[n] * ir5 - c.m1[n][i] * ir3);
      const double t3 = 0.5 * (-15.0 * R[i] * q[n] * ir7 + 6.0 * sv[n][i] * ir5 + 3.0 * R[i] * tr[n] * ir5);
      const double t4 = -(105.0 * R[i] * c3[n] * ir9 - 45.0 * (b3[n][i] + R[i] * tR[n]) * ir7 +
                          9.0 * c.t3[n][i] * ir5) / 6.0;
      W[i][n] = t1 + t2 + t3 + t4;
    }
  }
  u[0] += kInvFourPi * (W[1][2] - W[2][1]);
  u[1] += kInvFourPi * (W[2][0] - W[0][2]);
  u[2] += kInvFourPi * (W[0][1] - W[1][0]);
}

// Appends [begin, end) to a list of ranges, merged with the last one when they touch (leaves met
// in a row are often neighbours in the tree order).
inline void appendRange(std::vector<std::uint32_t>& ranges, std::uint32_t begin, std::uint32_t end) {
  if (!ranges.empty() && ranges.back() == begin) {
    ranges.back() = end;
  } else {
    ranges.push_back(begin);
    ranges.push_back(end);
  }
}

// The near field in single precision (Vatistas core). Every leaf's segments are stored relative to
// the leaf's centre, and each block of targets enters relative to that centre too, so that
// r1 = p - a keeps ~1e-7 of its length (absolute coordinates would lose 1e-6 m, a sizeable part
// of a core of a few centimetres). Both end points are stored, rounded the same way as the
// targets, so that a target on an end point (a wake node on its own segments) has r1 or r2
// exactly 0, as in double: r2 = r1 - r0 left ~1e-7 m, and inside a core the velocity grows with
// that distance (2.6e-5 of the largest speed on a helix filament with groups of 8 targets, 1.5e-4
// with groups of 64; test SinglePrecisionNearFieldKeepsNodesOnTheirSegments). The kernel is
// biot_savart_simd.cpp's, instantiated for 8 floats (detail::accumulateFloatBlockAvx2).
// Segments [begin, end) of s (tree order) into f relative to (ox, oy, oz).
void fillFloatSegments(const SegmentSoA& s, std::uint32_t begin, std::uint32_t end, double ox, double oy, double oz,
                       FloatSegments& f) {
  for (std::uint32_t k = begin; k < end; ++k) {
    const double r0[3] = {s.x2[k] - s.x1[k], s.y2[k] - s.y1[k], s.z2[k] - s.z1[k]};
    const double t = s.core2[k] * (r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2]);
    f.ax[k] = static_cast<float>(s.x1[k] - ox);
    f.ay[k] = static_cast<float>(s.y1[k] - oy);
    f.az[k] = static_cast<float>(s.z1[k] - oz);
    f.bx[k] = static_cast<float>(s.x2[k] - ox);
    f.by[k] = static_cast<float>(s.y2[k] - oy);
    f.bz[k] = static_cast<float>(s.z2[k] - oz);
    f.r0x[k] = static_cast<float>(r0[0]);
    f.r0y[k] = static_cast<float>(r0[1]);
    f.r0z[k] = static_cast<float>(r0[2]);
    f.core[k] = static_cast<float>(t * t);
    f.g[k] = static_cast<float>(s.gamma[k] * kInvFourPi);
  }
}

void resizeFloatSegments(std::size_t n, FloatSegments& f) {
  for (auto* v : {&f.ax, &f.ay, &f.az, &f.bx, &f.by, &f.bz, &f.r0x, &f.r0y, &f.r0z, &f.core, &f.g}) v->resize(n);
}

// Single precision is safe for these inputs: every coordinate below 1e4 m and every |Gamma| L
// below 1e8 m^3/s keep the far field's products (octupole moments times R^3, at most ~1e34) and
// the near kernel's well inside the float range. Otherwise both kernels run in double (the far
// field in its scalar form).
bool floatRangeSafe(const SegmentSoA& s, const PointSoA& p) {
  constexpr double kMaxCoordinate = 1e4;  // m
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double l[3] = {s.x2[k] - s.x1[k], s.y2[k] - s.y1[k], s.z2[k] - s.z1[k]};
    const double x = std::max({std::abs(s.x1[k]), std::abs(s.y1[k]), std::abs(s.z1[k]), std::abs(s.x2[k]),
                               std::abs(s.y2[k]), std::abs(s.z2[k])});
    if (!(x < kMaxCoordinate && std::abs(s.gamma[k]) * std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]) < 1e8)) {
      return false;
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(std::max({std::abs(p.x[i]), std::abs(p.y[i]), std::abs(p.z[i])}) < kMaxCoordinate)) return false;
  }
  return true;
}

// The near field's Vatistas core term (rc^2 |r0|^2)^2 stays a normal float (above 1e-30).
bool floatCoresSafe(const SegmentSoA& s) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double l2 = (s.x2[k] - s.x1[k]) * (s.x2[k] - s.x1[k]) + (s.y2[k] - s.y1[k]) * (s.y2[k] - s.y1[k]) +
                      (s.z2[k] - s.z1[k]) * (s.z2[k] - s.z1[k]);
    const double t = s.core2[k] * l2;
    if (!(t * t > 1e-30)) return false;
  }
  return true;
}

// Adds the velocity of the segments of the source leaves leaves[0..count) at n targets to
// (ux, uy, uz), in single precision, 8 targets at a time (the last block padded by repeating the
// last target), each leaf in its own frame.
void nearFieldFloat(const FloatSegments& f, const Cell* cells, const Node* nodes, const std::uint32_t* leaves,
                    std::size_t count, const double* px, const double* py, const double* pz, std::size_t n,
                    double* ux, double* uy, double* uz) {
  constexpr std::size_t kLanes = 8;
  if (n == 0 || count == 0) return;
  for (std::size_t i0 = 0; i0 < n; i0 += kLanes) {
    double ox[kLanes] = {}, oy[kLanes] = {}, oz[kLanes] = {};
    float x[kLanes], y[kLanes], z[kLanes];
    for (std::size_t li = 0; li < count; ++li) {
      const Cell& c = cells[leaves[li]];
      const Node& nd = nodes[leaves[li]];
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t i = std::min(i0 + l, n - 1);
        x[l] = static_cast<float>(px[i] - c.x);
        y[l] = static_cast<float>(py[i] - c.y);
        z[l] = static_cast<float>(pz[i] - c.z);
      }
      detail::accumulateFloatBlockAvx2(f, nd.begin, nd.end, x, y, z, ox, oy, oz);
    }
    for (std::size_t l = 0; l < kLanes && i0 + l < n; ++l) {
      ux[i0 + l] += ox[l];
      uy[i0 + l] += oy[l];
      uz[i0 + l] += oz[l];
    }
  }
}

// The upward pass from `node`: a leaf's geometry and moments from its segments, another cell's
// from its children's (M2M; the radius is still the exact one, over its segments' end points),
// then the cell's far-field coefficients (coefs null: the scalar far field) and, for a leaf, its
// single-precision near-field segments (near null: none). Cells above depth
// kTaskDepth run their children as OpenMP tasks, so the pass needs no barrier per level.
constexpr int kTaskDepth = 2;
constexpr std::size_t kMarginalBlock = 8;
void upwardPass(const Octree& t, const SegmentSoA& s, std::vector<Cell>& cells, FarCoefs* coefs, FloatSegments* near,
                std::uint32_t node, int depth) {
  const Node& n = t.nodes[node];
  Cell& cell = cells[node];
  cell = Cell{};
  if (n.child_count == 0) {
    cellGeometry(s, n.begin, n.end, cell);
    leafMoments(s, n.begin, n.end, cell);
    if (near != nullptr) fillFloatSegments(s, n.begin, n.end, cell.x, cell.y, cell.z, *near);
  } else {
    for (std::uint32_t k = 0; k < n.child_count; ++k) {
      const std::uint32_t child = n.first_child + k;
      if (depth < kTaskDepth) {
#pragma omp task default(shared) firstprivate(child)
        upwardPass(t, s, cells, coefs, near, child, depth + 1);
      } else {
        upwardPass(t, s, cells, coefs, near, child, depth + 1);
      }
    }
    if (depth < kTaskDepth) {
#pragma omp taskwait
    }
    cellGeometry(s, n.begin, n.end, cell);
    for (std::uint32_t k = 0; k < n.child_count; ++k) shiftAddMoments(cells[n.first_child + k], cell);
    traceMoments(cell);
  }
  if (coefs != nullptr) farCoefficients(cell, coefs[node]);
}

// Storage of one evaluation, kept per calling thread between evaluations: reallocating these
// megabytes every call cost page faults (8% of a rotor run's profile).
struct Workspace {
  std::vector<double> mx, my, mz;
  std::vector<std::uint32_t> src_scratch, tgt_scratch, groups;
  Octree src, tgt;
  SegmentSoA s;
  PreparedSegments prepared;
  std::vector<Cell> cells;
  std::vector<FarCoefs> coefs;
  FloatSegments near;
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

}  // namespace

TreeEvaluator::TreeEvaluator(const TreeOptions& options) : options_(options) {
  auto bad = [](const std::string& field, double value, const char* expected) {
    throw std::invalid_argument("TreeOptions." + field + " = " + std::to_string(value) + ": expected " + expected);
  };
  if (!(options_.theta >= 0.0 && options_.theta < 1.0)) bad("theta", options_.theta, "0 <= theta < 1");
  if (!(options_.core_guard >= 1.0) || !std::isfinite(options_.core_guard)) {
    bad("core_guard", options_.core_guard, "a finite value >= 1");
  }
  if (options_.leaf_segments < 1) bad("leaf_segments", options_.leaf_segments, ">= 1");
  if (options_.leaf_targets < 1) bad("leaf_targets", options_.leaf_targets, ">= 1");
  if (options_.min_targets < 0) bad("min_targets", options_.min_targets, ">= 0");
  if (options_.check_samples < 0) bad("check_samples", options_.check_samples, ">= 0");
}

void TreeEvaluator::evaluate(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                             PointSoA& out) const {
  const std::size_t ns = segments.size(), nt = targets.size();
  out.resize(nt);
  std::fill(out.x.begin(), out.x.end(), 0.0);
  std::fill(out.y.begin(), out.y.end(), 0.0);
  std::fill(out.z.begin(), out.z.end(), 0.0);
  last_near_ = last_far_ = 0.0;
  last_check_ = TreeErrorCheck{};
  if (ns == 0 || nt == 0) return;
  if (ns >= std::numeric_limits<std::uint32_t>::max() || nt >= std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("TreeEvaluator: more than 2^32 segments or targets");
  }
  const int nthreads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  if (nt < static_cast<std::size_t>(options_.min_targets)) {
    inducedVelocitySimd(segments, targets, model, out, options_.threads);
    last_near_ = static_cast<double>(ns) * static_cast<double>(nt);
    if (options_.check_samples > 0) {
      last_check_ = checkAgainstDirect(segments, targets, model, out,
                                       static_cast<std::size_t>(options_.check_samples), options_.threads);
    }
    return;
  }

  Workspace& w = workspace();
  // The far field runs the AVX2 polynomial form (single precision) where the CPU has it and the
  // inputs are in float range, the scalar double one otherwise.
  const bool vector_far = simdAvailable() && floatRangeSafe(segments, targets);
  bool float_near = false;  // the near field in single precision (set in the setup region)
  // One parallel region sets everything up: a task builds the target tree (its leaves are the
  // groups) while this thread builds the source tree over the segment midpoints and copies the
  // segments into tree order (every cell a contiguous range), then the upward pass and the
  // near-field preparation run as tasks.
#pragma omp parallel num_threads(nthreads)
#pragma omp single
  {
#pragma omp task default(shared)
    {
      buildOctree(targets.x, targets.y, targets.z, options_.leaf_targets, w.tgt, w.tgt_scratch);
      w.groups.clear();
      for (std::uint32_t g = 0; g < w.tgt.nodes.size(); ++g) {
        if (w.tgt.nodes[g].child_count == 0) w.groups.push_back(g);
      }
    }
    w.mx.resize(ns);
    w.my.resize(ns);
    w.mz.resize(ns);
    for (std::size_t k = 0; k < ns; ++k) {
      w.mx[k] = 0.5 * (segments.x1[k] + segments.x2[k]);
      w.my[k] = 0.5 * (segments.y1[k] + segments.y2[k]);
      w.mz[k] = 0.5 * (segments.z1[k] + segments.z2[k]);
    }
    buildOctree(w.mx, w.my, w.mz, options_.leaf_segments, w.src, w.src_scratch);
    w.s.clear();
    w.s.reserve(ns);
    for (std::uint32_t k : w.src.order) {
      const double a[3] = {segments.x1[k], segments.y1[k], segments.z1[k]};
      const double b[3] = {segments.x2[k], segments.y2[k], segments.z2[k]};
      w.s.push(a, b, segments.gamma[k], segments.core2[k]);
    }
    // The near field runs the independent-segment kernel: a shared-node variant (|p - node| once
    // per node of a group's near ranges) was measured 13% slower in CPU time on the rotor wake,
    // its per-group node numbering and the end-point sort costing more than the square roots it
    // saved. In single precision the upward pass stores each leaf's segments for it; in double
    // they are prepared once here, and the near field of every group runs on ranges of these.
    float_near = vector_far && options_.single_precision && model == CoreModel::kVatistas && floatCoresSafe(w.s);
    if (float_near) {
      resizeFloatSegments(ns, w.near);
    } else {
#pragma omp task default(shared)
      prepareSegments(w.s, model, w.prepared);
    }
    w.cells.resize(w.src.nodes.size());
    w.coefs.resize(vector_far ? w.cells.size() : 0);
    upwardPass(w.src, w.s, w.cells, vector_far ? w.coefs.data() : nullptr, float_near ? &w.near : nullptr, 0, 0);
#pragma omp taskwait
  }
  const Octree& src = w.src;
  const Octree& tgt = w.tgt;
  const std::vector<Cell>& cells = w.cells;
  const std::vector<FarCoefs>& coefs = w.coefs;
  const std::vector<std::uint32_t>& groups = w.groups;
  const PreparedSegments& prepared = w.prepared;
  const double theta = options_.theta, guard = options_.core_guard;
  const FloatSegments& near_float = w.near;
  const auto ngroups = static_cast<std::ptrdiff_t>(groups.size());
  double near_total = 0.0, far_total = 0.0;
#pragma omp parallel num_threads(nthreads) reduction(+ : near_total, far_total)
  {
    std::vector<std::uint32_t> stack, far, near;  // near: [begin, end) pairs in the tree order
    std::vector<std::uint32_t> marginal, block_far, block_near;
    std::vector<std::uint32_t> near_leaves;  // float_near: the near list as leaves
    PointSoA gp, gu;
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t gi = 0; gi < ngroups; ++gi) {
      const Node& g = tgt.nodes[groups[static_cast<std::size_t>(gi)]];
      gp.clear();
      double gx = 0.0, gy = 0.0, gz = 0.0;
      for (std::uint32_t k = g.begin; k < g.end; ++k) {
        const std::uint32_t i = tgt.order[k];
        gp.push(targets.x[i], targets.y[i], targets.z[i]);
        gx += targets.x[i];
        gy += targets.y[i];
        gz += targets.z[i];
      }
      const double inv = 1.0 / static_cast<double>(g.end - g.begin);
      gx *= inv;
      gy *= inv;
      gz *= inv;
      double rt2 = 0.0;
      for (std::size_t k = 0; k < gp.size(); ++k) {
        const double dx = gp.x[k] - gx, dy = gp.y[k] - gy, dz = gp.z[k] - gz;
        rt2 = std::max(rt2, dx * dx + dy * dy + dz * dz);
      }
      const double rt = std::sqrt(rt2);
      // Walk the source tree with the group's bounding sphere.
      near.clear();
      near_leaves.clear();
      far.clear();
      marginal.clear();
      std::size_t near_segments = 0;
      stack.assign(1, 0);
      while (!stack.empty()) {
        const std::uint32_t ci = stack.back();
        stack.pop_back();
        const Cell& c = cells[ci];
        const Node& n = src.nodes[ci];
        const double dx = c.x - gx, dy = c.y - gy, dz = c.z - gz;
        const double gap = std::sqrt(dx * dx + dy * dy + dz * dz) - rt;  // nearest target to the centre
        if (c.rho < theta * gap && gap - c.rho > guard * c.core) {
          far.push_back(ci);
        } else if (n.child_count == 0) {
          if (rt > 0.0 && c.rho < theta * (gap + rt) && gap + rt - c.rho > guard * c.core) {
            // The leaf may pass for a smaller sphere than the group's: decided per block of 4 targets below.
            marginal.push_back(ci);
          } else {
            if (float_near) {
              near_leaves.push_back(ci);
            } else {
              appendRange(near, n.begin, n.end);
            }
            near_segments += n.end - n.begin;
          }
        } else {
          for (std::uint32_t k = 0; k < n.child_count; ++k) stack.push_back(n.first_child + k);
        }
      }
      // Near field: the direct kernel, same cores; one thread (the groups are the parallel loop).
      gu.x.assign(gp.size(), 0.0);
      gu.y.assign(gp.size(), 0.0);
      gu.z.assign(gp.size(), 0.0);
      if (float_near) {
        nearFieldFloat(near_float, cells.data(), src.nodes.data(), near_leaves.data(), near_leaves.size(),
                      gp.x.data(), gp.y.data(), gp.z.data(), gp.size(), gu.x.data(), gu.y.data(), gu.z.data());
      } else {
        accumulateSegmentRanges(prepared, near.data(), near.size() / 2, gp.x.data(), gp.y.data(), gp.z.data(),
                                gp.size(), gu.x.data(), gu.y.data(), gu.z.data());
      }
      // Far field of the cells in `list` at targets [k0, k0 + m) of the group.
      auto addFar = [&](const std::vector<std::uint32_t>& list, std::size_t k0, std::size_t m) {
        if (vector_far) {
          farFieldAvx2(cells.data(), coefs.data(), list.data(), list.size(), gp.x.data() + k0, gp.y.data() + k0,
                       gp.z.data() + k0, m, gu.x.data() + k0, gu.y.data() + k0, gu.z.data() + k0);
          return;
        }
        for (std::size_t k = k0; k < k0 + m; ++k) {
          const double p[3] = {gp.x[k], gp.y[k], gp.z[k]};
          double u[3] = {gu.x[k], gu.y[k], gu.z[k]};
          for (std::uint32_t ci : list) farField(cells[ci], p, u);
          gu.x[k] = u[0];
          gu.y[k] = u[1];
          gu.z[k] = u[2];
        }
      };
      addFar(far, 0, gp.size());
      near_total += static_cast<double>(near_segments) * static_cast<double>(gp.size());
      far_total += static_cast<double>(far.size()) * static_cast<double>(gp.size());
      // Leaves that the group's sphere keeps near but that a block of 4 of its targets may take
      // as one multipole: the same criterion with the block's own bounding sphere.
      const std::size_t block = float_near ? kMarginalBlock : 4;
      for (std::size_t k0 = 0; !marginal.empty() && k0 < gp.size(); k0 += block) {
        const std::size_t m = std::min(block, gp.size() - k0);
        double bx = 0.0, by = 0.0, bz = 0.0;
        for (std::size_t k = k0; k < k0 + m; ++k) {
          bx += gp.x[k];
          by += gp.y[k];
          bz += gp.z[k];
        }
        bx /= static_cast<double>(m);
        by /= static_cast<double>(m);
        bz /= static_cast<double>(m);
        double rb2 = 0.0;
        for (std::size_t k = k0; k < k0 + m; ++k) {
          const double dx = gp.x[k] - bx, dy = gp.y[k] - by, dz = gp.z[k] - bz;
          rb2 = std::max(rb2, dx * dx + dy * dy + dz * dz);
        }
        const double rb = std::sqrt(rb2);
        block_far.clear();
        block_near.clear();
        std::size_t block_near_segments = 0;
        for (std::uint32_t ci : marginal) {
          const Cell& c = cells[ci];
          const double dx = c.x - bx, dy = c.y - by, dz = c.z - bz;
          const double gap = std::sqrt(dx * dx + dy * dy + dz * dz) - rb;
          if (c.rho < theta * gap && gap - c.rho > guard * c.core) {
            block_far.push_back(ci);
          } else {
            if (float_near) {
              block_near.push_back(ci);  // leaves
            } else {
              appendRange(block_near, src.nodes[ci].begin, src.nodes[ci].end);
            }
            block_near_segments += src.nodes[ci].end - src.nodes[ci].begin;
          }
        }
        if (float_near) {
          nearFieldFloat(near_float, cells.data(), src.nodes.data(), block_near.data(), block_near.size(),
                        gp.x.data() + k0, gp.y.data() + k0, gp.z.data() + k0, m, gu.x.data() + k0,
                        gu.y.data() + k0, gu.z.data() + k0);
        } else {
          accumulateSegmentRanges(prepared, block_near.data(), block_near.size() / 2, gp.x.data() + k0,
                                  gp.y.data() + k0, gp.z.data() + k0, m, gu.x.data() + k0, gu.y.data() + k0,
                                  gu.z.data() + k0);
        }
        addFar(block_far, k0, m);
        near_total += static_cast<double>(block_near_segments) * static_cast<double>(m);
        far_total += static_cast<double>(block_far.size()) * static_cast<double>(m);
      }
      for (std::size_t k = 0; k < gp.size(); ++k) {
        const std::uint32_t i = tgt.order[g.begin + k];
        out.x[i] = gu.x[k];
        out.y[i] = gu.y[k];
        out.z[i] = gu.z[k];
      }
    }
  }
  last_near_ = near_total;
  last_far_ = far_total;
  if (options_.check_samples > 0) {
    last_check_ = checkAgainstDirect(segments, targets, model, out, static_cast<std::size_t>(options_.check_samples),
                                     options_.threads);
  }
}

TreeErrorCheck checkAgainstDirect(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                                  const PointSoA& out, std::size_t samples, int threads) {
  TreeErrorCheck r;
  const std::size_t nt = targets.size();
  if (nt == 0 || samples == 0) return r;
  samples = std::min(samples, nt);
  PointSoA p, ref;
  std::vector<std::size_t> idx(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    idx[k] = k * nt / samples;
    p.push(targets.x[idx[k]], targets.y[idx[k]], targets.z[idx[k]]);
  }
  inducedVelocitySimd(segments, p, model, ref, threads);
  double speed2 = 0.0, err2 = 0.0;
  for (std::size_t i = 0; i < nt; ++i) {
    speed2 = std::max(speed2, out.x[i] * out.x[i] + out.y[i] * out.y[i] + out.z[i] * out.z[i]);
  }
  for (std::size_t k = 0; k < samples; ++k) {
    const std::size_t i = idx[k];
    const double dx = out.x[i] - ref.x[k], dy = out.y[i] - ref.y[k], dz = out.z[i] - ref.z[k];
    err2 = std::max(err2, dx * dx + dy * dy + dz * dz);
    speed2 = std::max(speed2, ref.x[k] * ref.x[k] + ref.y[k] * ref.y[k] + ref.z[k] * ref.z[k]);
  }
  r.samples = samples;
  r.max_abs_error = std::sqrt(err2);
  r.max_speed = std::sqrt(speed2);
  r.max_rel_error = r.max_speed > 0.0 ? r.max_abs_error / r.max_speed : 0.0;
  return r;
}

}  // namespace swashplate::vlm
