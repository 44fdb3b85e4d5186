// Reference-blade benchmark (../shared/peers/beamdyn-blade.md): a 4.66 m uniform twisted blade
// clamped at a root spinning at 44.4 rad/s, generalized-alpha rho_inf = 0.6, dt = 3.93e-4 s (one
// degree of azimuth), 1,440 steps, no loads. The root is a clamped node whose rotation is
// prescribed (eliminated, no multipliers); the blade starts in rigid rotation, undeformed.
// Runs seven two-node and seven three-node elements, each with full and modified Newton, and
// prints the cost split. The RESULT lines report the faster variant whose tip motion agrees with
// full Newton.
#include "solvers/structure/dynamic_solver.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace {

using namespace swashplate::structure;

constexpr double kLength = 4.66;
constexpr double kOmega = 44.4;
constexpr double kStep = 3.93e-4;
constexpr int kSteps = 1440;

struct RunResult {
  bool ok = false;
  double seconds = 0.0;
  double realTimeFactor = 0.0;
  Vec3 tip = Vec3::Zero();  // tip position in the rotating root frame
  DynamicStats stats;
};

RunResult run(int nodesPerElement, bool modifiedNewton) {
  const int elements = 7;
  const int nodes = elements * (nodesPerElement - 1) + 1;
  const double twistRoot = -8.0 * std::numbers::pi / 180.0;
  StructuralModel model;
  for (int i = 0; i < nodes; ++i) {
    const double s = static_cast<double>(i) / (nodes - 1);
    model.addNode(Vec3(s * kLength, 0.0, 0.0), expMap(Vec3(twistRoot * (1.0 - s), 0.0, 0.0)));
  }
  // Our order [EA, GA2, GA3, GJ, EI2, EI3]: flap is bending about the chordwise local y (out of the
  // rotor plane), lag about local z; the small rotary inertia 0.002 goes with flap (about y).
  const BeamSection section = diagonalSection(1.1e8, 1.0e8, 1.0e8, 1.0e5, 2.5e5, 2.5e6, 6.5, 0.002, 0.018);
  for (int e = 0; e < elements; ++e) {
    if (nodesPerElement == 2) {
      model.addBeam2({e, e + 1}, section);
    } else {
      model.addBeam3({2 * e, 2 * e + 1, 2 * e + 2}, section);
    }
  }
  model.prescribeNodeRotation(0, Vec3::UnitZ(), TimeFunction::constantRate(0.0, kOmega));
  model.finalize();
  const Vec3 w(0.0, 0.0, kOmega);
  for (int i = 0; i < nodes; ++i) {
    const Vec3 x = model.state()[static_cast<std::size_t>(i)].position;
    model.velocities()[static_cast<std::size_t>(i)] << w.cross(x), w;
    model.accelerations()[static_cast<std::size_t>(i)] << w.cross(w.cross(x)), Vec3::Zero();
  }
  DynamicSolverOptions opt;
  opt.rhoInf = 0.6;
  opt.timeStep = kStep;
  opt.residualTolerance = 1e-6;
  opt.incrementTolerance = 1e-6;
  opt.modifiedNewton = modifiedNewton;
  DynamicSolver solver(model, opt);
  RunResult r;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < kSteps; ++s) {
    const DynamicStepReport rep = solver.step();
    if (!rep.converged) {
      std::printf("  step %d failed: %s\n", s, rep.failure.c_str());
      return r;
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ok = true;
  r.realTimeFactor = kSteps * kStep / r.seconds;
  const NodeState& root = model.state().front();
  r.tip = root.rotation.transpose() * model.state().back().position;
  r.stats = solver.stats();
  return r;
}

void print(const char* label, const RunResult& r) {
  if (!r.ok) {
    std::printf("%-28s FAILED\n", label);
    return;
  }
  const DynamicStats& s = r.stats;
  const double us = 1e6 / static_cast<double>(s.steps);
  std::printf("%-28s %8.1f us/step  %6.1f us/iter  %.2f iter/step  %.2f matrices/step | residual %6.1f  "
              "matrix %7.1f  factor %6.1f  solve %5.1f us/step | real-time x%.2f | tip (rotating) "
              "%.6f %+.3e %+.3e m\n",
              label, r.seconds * us, r.seconds * 1e6 / static_cast<double>(s.iterations),
              static_cast<double>(s.iterations) / static_cast<double>(s.steps),
              static_cast<double>(s.jacobianEvaluations) / static_cast<double>(s.steps), s.residualSeconds * us,
              s.jacobianSeconds * us, s.factorSeconds * us, s.solveSeconds * us, r.realTimeFactor, r.tip.x(),
              r.tip.y(), r.tip.z());
}

// Modified Newton counts only if it lands on the full-Newton answer (to the Newton tolerance).
double best(const RunResult& full, const RunResult& modified) {
  const bool agree = modified.ok && full.ok && (modified.tip - full.tip).norm() < 1e-5 * kLength;
  if (agree && modified.realTimeFactor > full.realTimeFactor) return modified.realTimeFactor;
  return full.ok ? full.realTimeFactor : 0.0;
}

}  // namespace

int main() {
  std::printf("reference blade: 4.66 m, 44.4 rad/s, rho_inf 0.6, dt %.3g s, %d steps (%.3f s simulated); "
              "BeamDyn: x2.26 (order 7), x0.56 (order 14)\n",
              kStep, kSteps, kSteps * kStep);
  const RunResult full2 = run(2, false);
  print("7 x 2-node, full Newton", full2);
  const RunResult mod2 = run(2, true);
  print("7 x 2-node, modified Newton", mod2);
  const RunResult full3 = run(3, false);
  print("7 x 3-node, full Newton", full3);
  const RunResult mod3 = run(3, true);
  print("7 x 3-node, modified Newton", mod3);
  const double f2 = best(full2, mod2);
  const double f3 = best(full3, mod3);
  std::printf("vs BeamDyn: 2-node x%.2f / 2.26 = %.2f, 3-node x%.2f / 0.56 = %.2f (target: 10)\n", f2, f2 / 2.26,
              f3, f3 / 0.56);
  std::printf("RESULT structure_ref_blade_realtime_factor=%.3f\n", f2);
  std::printf("RESULT structure_ref_blade_3node_realtime_factor=%.3f\n", f3);
  return full2.ok && full3.ok ? 0 : 1;
}
