// Biot-Savart law for straight vortex segments with a regularizing core, in two versions that give
// the same numbers: a scalar reference and an AVX2/FMA kernel threaded over the target points.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace swashplate::vlm {

// Both cores act on h, the distance from the target to the segment (to its nearer end point past
// its ends), not to the segment's infinite line. Where the target projects onto the segment that
// is the distance to the line, so a straight filament is regularized as before; past the ends a
// segment is singular once h exceeds a few core radii, so that a tree code's (singular) multipoles
// agree with it there. With the line distance the next nodes of a curved filament, close to the
// line's extension, saw their neighbours' segments damped, which forced the tree's core guard to
// 40 core radii (docs/PERFORMANCE.md).
enum class CoreModel {
  kVatistas,   // Vatistas n = 2: u_theta = Gamma h / (2 pi sqrt(h^4 + rc^4))
  kLambOseen,  // u_theta = Gamma / (2 pi h) (1 - exp(-h^2 / rc^2)); rc grows with age (see Wake)
};

// Segments as structure of arrays: segment k goes from (x1,y1,z1)[k] to (x2,y2,z2)[k] and carries
// circulation gamma[k] (m^2/s, right-handed about the direction 1 -> 2) with a core radius whose
// square is core2[k] (m^2). core2 = 0 gives the singular kernel (kVatistas only; Lamb-Oseen needs > 0).
struct SegmentSoA {
  std::vector<double> x1, y1, z1;  // m, start point
  std::vector<double> x2, y2, z2;  // m, end point
  std::vector<double> gamma;       // m^2/s
  std::vector<double> core2;       // m^2

  std::size_t size() const { return gamma.size(); }
  void clear();
  void reserve(std::size_t n);
  void push(const double* a, const double* b, double circulation, double core_radius_squared);
};

// Points (targets) and velocities, structure of arrays.
struct PointSoA {
  std::vector<double> x, y, z;  // m or m/s
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  void clear();
  void push(double px, double py, double pz);
};

// Flops the kernels execute per interaction (add, sub, mul = 1; fma = 2; sqrt, div = 1 each), from
// the operation list in biot_savart_simd.cpp (independent-segment path). The benchmark divides by
// these. The shared-node path does 65 per interaction plus 9 per node and target.
inline constexpr int kFlopsPerInteractionVatistas = 77;
inline constexpr int kFlopsPerInteractionScalarVatistas = 87;  // reference: no fma, r0 per interaction
inline constexpr int kFlopsPerInteractionLambOseen = 140;
// Of those, the ones that go to the (slow, unpipelined) sqrt/divide unit.
inline constexpr int kSqrtDivPerInteractionVatistas = 4;
inline constexpr int kSqrtDivPerInteractionLambOseen = 4;

// Velocity (m/s) induced at point p by one segment a -> b. Reference implementation.
void segmentVelocity(const double* p, const double* a, const double* b, double gamma, double core2,
                     CoreModel model, double* velocity);

// out = sum over all segments of the velocity induced at each target (out is resized).
// Scalar reference, single thread.
void inducedVelocityScalar(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                           PointSoA& out);

// Same sum, vectorized (4 targets per AVX2 register, no branches in the segment loop) and threaded
// over targets with OpenMP. threads <= 0 uses the OpenMP default. When the segments share their
// end points (lattices, wake grids: below 0.8 unique nodes per segment) and there are at least 256
// targets (the detection sorts the end points, which fewer targets do not repay) the node distances are
// computed once per node, which takes 1.5 of the 3 square roots per interaction off the critical
// unit. Calls the scalar kernel when the CPU lacks AVX2/FMA (best effort: x86-64-v3 is the
// supported minimum, see README). shared_nodes = false skips the shared-node detection (a sort of
// the end points), which does not pay for few targets per call (the tree code's near field).
void inducedVelocitySimd(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                         PointSoA& out, int threads = 0, bool shared_nodes = true);

// Segment data prepared once for many partial sums (the tree code's near field): per segment the
// start point, r0 = b - a, the core term ((rc^2 |r0|^2)^2 for Vatistas, rc^2 |r0|^2 for
// Lamb-Oseen) and Gamma/(4 pi), in the vectorized kernel's layout.
struct PreparedSegments {
  std::vector<double> ax, ay, az, r0x, r0y, r0z, core, g;
  CoreModel model = CoreModel::kVatistas;
  const SegmentSoA* source = nullptr;  // the segments themselves (scalar fallback); must outlive this
  std::size_t size() const { return g.size(); }
};
PreparedSegments prepareSegments(const SegmentSoA& segments, CoreModel model);
// The same into `out`, reusing its storage (the tree code prepares its segments every evaluation).
void prepareSegments(const SegmentSoA& segments, CoreModel model, PreparedSegments& out);


// Adds to (ux, uy, uz)[i] the velocity the segments [ranges[2m], ranges[2m+1]), m < range_count,
// induce at the n targets (px, py, pz)[i]. One thread, the independent-segment kernel (the
// scalar one without AVX2), no copies: the tree code's near field runs on contiguous ranges of
// its tree-ordered segments instead of gathering them per target group.
void accumulateSegmentRanges(const PreparedSegments& prepared, const std::uint32_t* ranges, std::size_t range_count,
                             const double* px, const double* py, const double* pz, std::size_t n, double* ux,
                             double* uy, double* uz);

// True when the running CPU can execute the AVX2/FMA translation unit.
bool simdAvailable();

// Segments in single precision for the tree code's near field (tree_evaluator.cpp fills them per
// source leaf, relative to the leaf's centre): start and end points (both, so that a target on an
// end point gets exactly r = 0 as in double), r0 = b - a, the Vatistas core term
// (rc^2 |r0|^2)^2 and Gamma/(4 pi).
struct FloatSegments {
  std::vector<float> ax, ay, az, bx, by, bz, r0x, r0y, r0z, core, g;
};

namespace detail {
// Adds the velocity of segments [k0, k1) of f (Vatistas core) at the 8 targets (px, py, pz)[0..8),
// in the same frame as f, to (ox, oy, oz)[0..8): the direct kernel's algebra in single precision,
// 8 targets per AVX2 register, summed into double every 16 segments. AVX2 CPUs only
// (simdAvailable()).
void accumulateFloatBlockAvx2(const FloatSegments& f, std::size_t k0, std::size_t k1, const float* px,
                              const float* py, const float* pz, double* ox, double* oy, double* oz);
}  // namespace detail

// Extension point for a fast (tree or multipole) summation: anything that can evaluate the sum
// above. The solver calls it for all its induced velocities; the default is the direct SIMD kernel.
class VelocityEvaluator {
 public:
  virtual ~VelocityEvaluator() = default;
  virtual void evaluate(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                        PointSoA& out) const = 0;
};

class DirectEvaluator final : public VelocityEvaluator {
 public:
  explicit DirectEvaluator(int threads = 0) : threads_(threads) {}
  void evaluate(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                PointSoA& out) const override {
    inducedVelocitySimd(segments, targets, model, out, threads_);
  }

 private:
  int threads_;
};

}  // namespace swashplate::vlm
