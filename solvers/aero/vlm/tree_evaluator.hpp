// Barnes-Hut tree code for the Biot-Savart sum over regularized vortex segments: an octree over
// the segment midpoints with octupole-order vorticity moments per cell, a second octree over the
// targets (its leaves are the groups that walk the source tree together), the existing direct
// kernel for the near field, and an optional sampled check against direct summation.
#pragma once

#include <cstddef>

#include "solvers/aero/vlm/biot_savart.hpp"

namespace swashplate::vlm {

struct TreeOptions {
  // Opening parameter: a source cell of radius rho (centre to its farthest segment end point) is
  // taken as one multipole when rho < theta * (distance from the target group to the cell centre).
  // The truncation error of the octupole expansion falls as theta^4 (see tree_evaluator.cpp).
  // 0.27 with leaves of 32: 6.1e-5 and 6.5e-5 of the largest speed on the 1.3e4- and 2e4-element
  // rotor wakes (0.3 with leaves of 64: 8.3e-5 and 1.02e-4, over the bound), and the fastest of
  // the settings that meet it there (docs/PERFORMANCE.md). Since the near leaves are tested
  // again per block of 4 targets (tree_evaluator.cpp, session 5): 6.5e-5 and 8.0e-5; with blocks
  // of 8 in single precision (session 6): 6.1e-5 and 8.0e-5 (4.3e-5 on the reference rotor's own
  // free wake; theta 0.29 would give 8.4e-5 on the first, too close to the bound).
  double theta = 0.27;  // -
  // The multipoles are singular, so a cell is taken as one only when the nearest target is at
  // least core_guard core radii (the cell's largest) outside it: the Vatistas factor
  // 1/sqrt(1 + (rc/h)^4) is then 1 to within (1/core_guard)^4 / 2 and Lamb-Oseen's to
  // exp(-core_guard^2). The kernels' cores act on the distance to the segment, not its line
  // (biot_savart.hpp), so this holds past the segments' ends too, and the opening criterion, not
  // the guard, sets the error: on the rotor wake the error is the same at guards 2, 4 and 10
  // (8.3e-5 at theta 0.3); with the former line-distance core it was 3.3e-4 at 4 and needed 40.
  double core_guard = 4.0;   // -
  int leaf_segments = 32;     // segments per source leaf, at most
  int leaf_targets = 64;      // targets per target group, at most
  int threads = 0;            // OpenMP threads over target groups; <= 0: OpenMP default
  // Below this many targets the evaluation is the direct kernel: building the trees, moments and
  // end-point nodes is O(segments) and costs more than a short direct sum. On a 1.3e4-segment rotor
  // wake (one thread) the tree took 64x the direct time at 42 targets, 8x at 129, 2x at 300, 1.2x
  // at 1000 and 0.4x at 3000. The solver's right-hand side (collocation points) and load
  // evaluations are such calls. 0: always the tree.
  int min_targets = 1024;
  // The near field (the exact regularized kernel on the segments near a target group) in single
  // precision, 8 targets per AVX2 register, where that is safe (Vatistas core, AVX2, cores and
  // lengths within float range: tree_evaluator.cpp); false: in double, equal to the direct kernel
  // to rounding. The far field is single precision on AVX2 either way (its truncation error is
  // ~1e-5, rounding ~1e-7). Single precision changes a rotor wake's velocities by ~1e-6 of the
  // largest speed (docs/PERFORMANCE.md, session 6).
  bool single_precision = true;
  // Debug: after every evaluation, check this many targets (evenly spaced in the input order)
  // against direct summation and keep the result in lastCheck(). 0 switches the check off.
  int check_samples = 0;
};

// The sampled error of one evaluation: max |u_tree - u_direct| over the sampled targets, relative
// to the largest induced speed |u| over all targets of the evaluation.
struct TreeErrorCheck {
  std::size_t samples = 0;
  double max_abs_error = 0.0;   // m/s
  double max_speed = 0.0;       // m/s
  double max_rel_error = 0.0;   // -
};

class TreeEvaluator final : public VelocityEvaluator {
 public:
  // Throws std::invalid_argument naming the field when an option is out of range.
  explicit TreeEvaluator(const TreeOptions& options = {});
  void evaluate(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                PointSoA& out) const override;
  // The check of the last evaluation (samples = 0 when check_samples is 0).
  const TreeErrorCheck& lastCheck() const { return last_check_; }
  const TreeOptions& options() const { return options_; }
  // Work of the last evaluation: exact segment interactions and multipole evaluations.
  double lastNearInteractions() const { return last_near_; }
  double lastFarInteractions() const { return last_far_; }

 private:
  TreeOptions options_;
  mutable TreeErrorCheck last_check_;
  mutable double last_near_ = 0.0;
  mutable double last_far_ = 0.0;
};

// Samples `samples` targets (evenly spaced) of an evaluation `out` of `segments` at `targets`,
// computes them by direct summation and compares. Used by TreeEvaluator's check and the benchmark.
TreeErrorCheck checkAgainstDirect(const SegmentSoA& segments, const PointSoA& targets, CoreModel model,
                                  const PointSoA& out, std::size_t samples, int threads = 0);

}  // namespace swashplate::vlm
