// Structural benchmark (issue 3), one core, no loads (the structural step alone):
//  1. BO105-like hingeless rotor: four blades on a hub spinning at 44.4 rad/s (prescribed), blade
//     attachment offset 0.25 m (a stiff hub arm, not counted as a blade element), 2.5 deg precone,
//     -8 deg linear twist, 4.66 m of blade (radius 4.91 m) with the sections of the reference blade
//     below; 5, 7, 10, 20 and 40 two-node elements per blade; dt = one degree of azimuth
//     (3.93e-4 s), 1,440 steps (four revolutions), generalized-alpha rho_inf = 0.6. The blades
//     start undeformed in rigid rotation, so the precone and the centrifugal load set them
//     oscillating: Newton has real work to do.
//  2. The reference blade of ../shared/peers/beamdyn-blade.md: the same blade without offset and
//     precone, clamped at a root spinning at 44.4 rad/s, seven two- and three-node elements.
//  3. What each measure bought, A/B in this run: finite-difference rotational tangent columns
//     (the earlier code) against the analytic consistent tangent, full against modified Newton
//     (factorization reused while it converges), and modified Newton with the reused matrix
//     turned with the hub (DynamicSolverOptions::corotationNode), with the extrapolated predictor,
//     and turned node by node (DynamicSolverOptions::corotateNodes); the allocation count of the
//     step loop is printed (malloc interposed below) to show there is none to remove, and each
//     variant's largest tip difference from full Newton over all steps (its accuracy).
// Times: CPU time of the process (what BeamDyn's "simulated s / CPU s" counts, and less exposed to
// the other jobs on this shared machine than wall time, which is printed too). The split into "assembly"
// (residual-only plus residual-and-matrix assemblies), "factor" (KLU numeric refactorization) and
// "solve" (triangular solves) is the solver's wall-clock split, applied as shares to the CPU time;
// per step and per Newton iteration.
// The RESULT lines report, for each case, the fastest of full Newton and the modified-Newton
// variants whose final tip position agrees with full Newton's to 1e-5 of the blade length:
// structure_realtime_factor_7el for the rotor with seven elements per blade,
// structure_ref_blade_realtime_factor for the reference blade with seven two-node elements.
#include "solvers/structure/dynamic_solver.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numbers>
#include <string>
#include <vector>

// Counts every heap allocation of the process (operator new ends in malloc, Eigen calls malloc
// directly): glibc's own entry point does the work.
extern "C" void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
namespace {
std::atomic<long> gAllocations{0};
}
extern "C" void* malloc(std::size_t size) noexcept {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

namespace {

using namespace swashplate::structure;

constexpr double kBladeLength = 4.66;
constexpr double kOffset = 0.25;
constexpr double kPrecone = 2.5 * std::numbers::pi / 180.0;
constexpr double kTwistRoot = -8.0 * std::numbers::pi / 180.0;
constexpr double kOmega = 44.4;
constexpr double kStep = 3.93e-4;
constexpr int kSteps = 1440;

struct Variant {
  const char* name;
  bool modifiedNewton;
  bool finiteDifferenceTangent;
  bool corotated;  // modified Newton's reused matrix turned with the hub (corotationNode)
  bool extrapolated = false;  // DynamicPredictor::Extrapolated (in the hub's frame)
  bool nodeCorotated = false;  // each node's blocks turned with its own rotation (corotateNodes)
};
constexpr Variant kFullFd{"FD tangent, full Newton", false, true, false};
constexpr Variant kFull{"analytic, full Newton", false, false, false};
constexpr Variant kModified{"analytic, modified Newton", true, false, false};
constexpr Variant kCorotated{"analytic, modified, co-rotated", true, false, true};
constexpr Variant kExtrapolated{"co-rotated, extrapolated predictor", true, false, true, true};
constexpr Variant kNodeCorotated{"node-co-rotated, extrapolated", true, false, true, true, true};

struct Case {
  int blades = 1;         // 1: the reference blade (root at the shaft, no precone)
  int elements = 7;       // per blade
  int nodesPerElement = 2;
};

struct RunResult {
  bool ok = false;
  int dofs = 0;
  double seconds = 0.0;      // CPU
  double wallSeconds = 0.0;
  double realTimeFactor = 0.0;
  double allocationsPerStep = 0.0;
  long setupAllocations = 0;  // building the model and the solver: shows the counter counts
  Vec3 tip = Vec3::Zero();  // first blade's tip in the rotating hub frame
  std::vector<Vec3> tipHistory;  // the same after every step (reserved before the timed loop)
  DynamicStats stats;
};

// Our section order [EA, GA2, GA3, GJ, EI2, EI3]: flap is bending about the chordwise local y (out
// of the rotor plane), lag about local z; the small rotary inertia 0.002 goes with flap (about y).
BeamSection bladeSection() { return diagonalSection(1.1e8, 1.0e8, 1.0e8, 1.0e5, 2.5e5, 2.5e6, 6.5, 0.002, 0.018); }

// The rotor: hub node at the shaft (prescribed rotation), per blade a hub arm to the attachment
// point and the blade elements.
void buildRotor(const Case& c, StructuralModel& model, int& tipNode) {
  const int hub = model.addNode(Vec3::Zero());
  const BeamSection blade = bladeSection();
  BeamSection arm = blade;  // the hub arm: ten times stiffer than the blade root, same mass
  arm.stiffness *= 10.0;
  const int perBlade = c.elements * (c.nodesPerElement - 1);
  tipNode = -1;
  for (int b = 0; b < c.blades; ++b) {
    const Mat3 azimuth = expMap(Vec3(0.0, 0.0, 2.0 * std::numbers::pi * b / c.blades));
    const Mat3 cone = expMap(Vec3(0.0, -kPrecone, 0.0));  // tip up
    const Vec3 rootPosition = azimuth * Vec3(kOffset, 0.0, 0.0);
    const int root = model.addNode(rootPosition, azimuth * cone * expMap(Vec3(kTwistRoot, 0.0, 0.0)));
    if (c.nodesPerElement == 2) {
      model.addBeam2({hub, root}, arm);
    } else {
      const int mid = model.addNode(0.5 * rootPosition, azimuth * cone * expMap(Vec3(kTwistRoot, 0.0, 0.0)));
      model.addBeam3({hub, mid, root}, arm);
    }
    std::vector<int> nodes{root};
    for (int i = 1; i <= perBlade; ++i) {
      const double s = static_cast<double>(i) / perBlade;
      nodes.push_back(model.addNode(rootPosition + azimuth * cone * Vec3(s * kBladeLength, 0.0, 0.0),
                                    azimuth * cone * expMap(Vec3(kTwistRoot * (1.0 - s), 0.0, 0.0))));
    }
    for (int e = 0; e < c.elements; ++e) {
      const auto at = [&](int k) { return nodes[static_cast<std::size_t>(k)]; };
      if (c.nodesPerElement == 2) {
        model.addBeam2({at(e), at(e + 1)}, blade);
      } else {
        model.addBeam3({at(2 * e), at(2 * e + 1), at(2 * e + 2)}, blade);
      }
    }
    if (b == 0) tipNode = nodes.back();
  }
  model.prescribeNodeRotation(hub, Vec3::UnitZ(), TimeFunction::constantRate(0.0, kOmega));
}

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Modified Newton's refresh threshold (DynamicSolverOptions::reuseContraction); --contraction sets it.
double gReuseContraction = DynamicSolverOptions{}.reuseContraction;

RunResult run(const Case& c, const Variant& v) {
  const long setup0 = gAllocations.load();
  StructuralModel model;
  int tip = 0;
  if (c.blades > 1) {
    buildRotor(c, model, tip);
  } else {
    // Reference blade: root node at the shaft carries the root twist (as in the peer's blade).
    const int nodes = c.elements * (c.nodesPerElement - 1) + 1;
    for (int i = 0; i < nodes; ++i) {
      const double s = static_cast<double>(i) / (nodes - 1);
      model.addNode(Vec3(s * kBladeLength, 0.0, 0.0), expMap(Vec3(kTwistRoot * (1.0 - s), 0.0, 0.0)));
    }
    for (int e = 0; e < c.elements; ++e) {
      if (c.nodesPerElement == 2) {
        model.addBeam2({e, e + 1}, bladeSection());
      } else {
        model.addBeam3({2 * e, 2 * e + 1, 2 * e + 2}, bladeSection());
      }
    }
    model.prescribeNodeRotation(0, Vec3::UnitZ(), TimeFunction::constantRate(0.0, kOmega));
    tip = nodes - 1;
  }
  model.finalize();
  const Vec3 w(0.0, 0.0, kOmega);
  for (int i = 0; i < model.nodeCount(); ++i) {
    const Vec3 x = model.state()[static_cast<std::size_t>(i)].position;
    model.velocities()[static_cast<std::size_t>(i)] << w.cross(x), w;
    model.accelerations()[static_cast<std::size_t>(i)] << w.cross(w.cross(x)), Vec3::Zero();
  }
  DynamicSolverOptions opt;
  opt.rhoInf = 0.6;
  opt.timeStep = kStep;
  opt.residualTolerance = 1e-6;
  opt.incrementTolerance = 1e-6;
  opt.modifiedNewton = v.modifiedNewton;
  opt.finiteDifferenceBeamTangent = v.finiteDifferenceTangent;
  opt.corotationNode = v.corotated ? 0 : -1;  // node 0: the hub (rotor) or the root (reference blade)
  opt.reuseContraction = gReuseContraction;
  if (v.extrapolated) opt.predictor = DynamicPredictor::Extrapolated;
  opt.corotateNodes = v.nodeCorotated;
  DynamicSolver solver(model, opt);
  RunResult r;
  r.dofs = model.freeDofCount();
  r.tipHistory.reserve(kSteps);
  const long allocations0 = gAllocations.load();
  r.setupAllocations = allocations0 - setup0;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpuSeconds();
  for (int s = 0; s < kSteps; ++s) {
    const DynamicStepReport rep = solver.step();
    if (!rep.converged) {
      std::printf("  step %d failed: %s\n", s, rep.failure.c_str());
      return r;
    }
    const auto& q = model.state();
    r.tipHistory.push_back(q.front().rotation.transpose() * q[static_cast<std::size_t>(tip)].position);
  }
  r.seconds = cpuSeconds() - c0;
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.allocationsPerStep = static_cast<double>(gAllocations.load() - allocations0) / kSteps;
  r.ok = true;
  r.realTimeFactor = kSteps * kStep / r.seconds;
  const NodeState& hub = model.state().front();
  r.tip = hub.rotation.transpose() * model.state()[static_cast<std::size_t>(tip)].position;
  r.stats = solver.stats();
  return r;
}

void print(const char* label, const RunResult& r) {
  if (!r.ok) {
    std::printf("%-44s FAILED\n", label);
    return;
  }
  const DynamicStats& s = r.stats;
  const double perStep = 1e6 / static_cast<double>(s.steps);
  const double perIter = 1e6 / static_cast<double>(s.iterations);
  // Wall-clock shares of the solver's split, applied to the CPU time.
  const double toCpu = r.seconds / r.wallSeconds;
  const double assembly = (s.residualSeconds + s.jacobianSeconds) * toCpu;
  const double factor = s.factorSeconds * toCpu;
  const double solve = s.solveSeconds * toCpu;
  std::printf("%-44s %4d dof %8.1f us/step %6.1f us/iter %.2f iter/step %.2f mat/step | per step: assembly "
              "%7.1f factor %6.1f solve %5.1f | per iter: assembly %6.1f factor %5.1f | x%.2f real time "
              "(wall x%.2f) | %.1f alloc/step | tip %.6f %+.3e %+.3e\n",
              label, r.dofs, r.seconds * perStep, r.seconds * perIter,
              static_cast<double>(s.iterations) / static_cast<double>(s.steps),
              static_cast<double>(s.jacobianEvaluations) / static_cast<double>(s.steps), assembly * perStep,
              factor * perStep, solve * perStep, assembly * perIter, factor * perIter, r.realTimeFactor,
              kSteps * kStep / r.wallSeconds, r.allocationsPerStep, r.tip.x(), r.tip.y(), r.tip.z());
}

// Largest distance between two runs' tips over all steps (m).
double largestTipDifference(const RunResult& a, const RunResult& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.tipHistory.size(), b.tipHistory.size()); ++i) {
    d = std::max(d, (a.tipHistory[i] - b.tipHistory[i]).norm());
  }
  return d;
}

bool agrees(const RunResult& a, const RunResult& b) {
  return a.ok && b.ok && (a.tip - b.tip).norm() < 1e-5 * kBladeLength;
}

// Modified Newton counts only if it lands on the full-Newton answer (to the Newton tolerance).
double best(const RunResult& full, const RunResult& modified, const RunResult& corotated,
            const RunResult& extrapolated, const RunResult& nodeCorotated) {
  double f = full.ok ? full.realTimeFactor : 0.0;
  for (const RunResult* r : {&modified, &corotated, &extrapolated, &nodeCorotated}) {
    if (agrees(full, *r) && r->realTimeFactor > f) f = r->realTimeFactor;
  }
  return f;
}

std::string label(const Case& c, const Variant& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s%d x %d-node, %s", c.blades > 1 ? "rotor " : "ref blade ", c.elements,
                c.nodesPerElement, v.name);
  return buf;
}

// Runs and prints the variants of one case (the FD tangent only when asked: it is slow).
struct CaseRuns {
  RunResult fd, full, modified, corotated, extrapolated, nodeCorotated;
  double best = 0.0;
};

CaseRuns runCase(const Case& c, bool withFiniteDifferences) {
  CaseRuns r;
  if (withFiniteDifferences) {
    r.fd = run(c, kFullFd);
    print(label(c, kFullFd).c_str(), r.fd);
  }
  r.full = run(c, kFull);
  print(label(c, kFull).c_str(), r.full);
  r.modified = run(c, kModified);
  print(label(c, kModified).c_str(), r.modified);
  r.corotated = run(c, kCorotated);
  print(label(c, kCorotated).c_str(), r.corotated);
  r.extrapolated = run(c, kExtrapolated);
  print(label(c, kExtrapolated).c_str(), r.extrapolated);
  r.nodeCorotated = run(c, kNodeCorotated);
  print(label(c, kNodeCorotated).c_str(), r.nodeCorotated);
  r.best = best(r.full, r.modified, r.corotated, r.extrapolated, r.nodeCorotated);
  std::printf("  tip against full Newton, largest difference over all %d steps: modified %.1e m, co-rotated %.1e m, "
              "extrapolated %.1e m, node-co-rotated %.1e m\n",
              kSteps, largestTipDifference(r.full, r.modified), largestTipDifference(r.full, r.corotated),
              largestTipDifference(r.full, r.extrapolated), largestTipDifference(r.full, r.nodeCorotated));
  return r;
}

}  // namespace

// Options (for profiling and tuning; the default is the whole benchmark):
//   --rotor N         only the rotor with N elements per blade (all three Newton variants)
//   --contraction C   modified Newton's refresh threshold (default DynamicSolverOptions: 0.5)
//   --profile N       only the fastest variant (modified Newton co-rotated node by node, extrapolated
//                     predictor) of the rotor with N elements (for valgrind and perf)
//   --variant V       with --profile: `nodes` (default, the above) or `hub` (session 4's fastest: the
//                     kept matrix turned with the hub only), for same-minute A/B runs
int main(int argc, char** argv) {
  int only = 0;
  int profile = 0;
  const Variant* profileVariant = &kNodeCorotated;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--rotor") {
      only = std::atoi(argv[i + 1]);
    } else if (key == "--profile") {
      profile = std::atoi(argv[i + 1]);
    } else if (key == "--variant") {
      const std::string v = argv[i + 1];
      if (v == "nodes") {
        profileVariant = &kNodeCorotated;
      } else if (v == "hub") {
        profileVariant = &kExtrapolated;
      } else {
        std::fprintf(stderr, "structure_bench: --variant expects 'nodes' or 'hub', found '%s'\n", v.c_str());
        return 2;
      }
    } else if (key == "--contraction") {
      gReuseContraction = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "structure_bench: unknown option '%s' (expected --rotor N, --profile N, --variant V or --contraction C)\n",
                   key.c_str());
      return 2;
    }
  }
  if ((argc - 1) % 2 != 0 || only < 0 || profile < 0 || !(gReuseContraction > 0.0 && gReuseContraction < 1.0)) {
    std::fprintf(stderr, "structure_bench: expected option pairs --rotor N (N > 0) and --contraction C (0 < C < 1)\n");
    return 2;
  }
  std::printf("dt %.3g s (1 deg at %.1f rad/s), %d steps (%.3f s simulated), rho_inf 0.6, one core, modified Newton "
              "refresh below contraction %.2f\n\n",
              kStep, kOmega, kSteps, kSteps * kStep, gReuseContraction);
  if (profile > 0) {
    const RunResult r = run(Case{4, profile, 2}, *profileVariant);
    print(label(Case{4, profile, 2}, *profileVariant).c_str(), r);
    return r.ok ? 0 : 1;
  }
  if (only > 0) {
    const CaseRuns runs = runCase(Case{4, only, 2}, false);
    std::printf("RESULT structure_realtime_factor_%del=%.3f\n", only, runs.best);
    return runs.full.ok ? 0 : 1;
  }
  bool allOk = true;

  std::printf("BO105-like four-blade rotor, elements per blade (2-node):\n");
  const int sizes[] = {5, 7, 10, 20, 40};
  std::vector<double> perStepUs;
  std::vector<double> factors;
  double rotor7 = 0.0;
  for (const int n : sizes) {
    const CaseRuns runs = runCase(Case{4, n, 2}, false);
    allOk = allOk && runs.full.ok;
    const double f = runs.best;
    factors.push_back(f);
    perStepUs.push_back(f > 0.0 ? 1e6 * kStep / f : 0.0);
    if (n == 7) {
      rotor7 = f;
      std::printf("  (allocations: %ld while building the 7-element model and solver, %.1f per step after)\n",
                  runs.modified.setupAllocations, runs.modified.allocationsPerStep);
    }
  }
  std::printf("\nlinear growth (best agreeing variant): elements/blade, us/step, us/step per element, "
              "cost ratio to 5 elements (linear: elements/5)\n");
  for (std::size_t i = 0; i < perStepUs.size(); ++i) {
    const double total = 4.0 * sizes[i];
    std::printf("  %3d  %9.1f us/step  %6.2f us/element  ratio %5.2f (linear %4.1f)  x%.2f real time\n", sizes[i],
                perStepUs[i], perStepUs[i] / total, perStepUs[i] / perStepUs[0], sizes[i] / 5.0, factors[i]);
  }

  std::printf("\nA/B, what each measure bought (same run):\n");
  const Case rotorCase{4, 7, 2};
  const RunResult rotorFd = run(rotorCase, kFullFd);
  print(label(rotorCase, kFullFd).c_str(), rotorFd);
  std::printf("\nreference blade (../shared/peers/beamdyn-blade.md; BeamDyn x2.26 at order 7, x0.56 at order 14):\n");
  double ref[2] = {0.0, 0.0};
  for (const int npe : {2, 3}) {
    const CaseRuns runs = runCase(Case{1, 7, npe}, true);
    allOk = allOk && runs.full.ok && agrees(runs.fd, runs.full);
    if (!agrees(runs.fd, runs.full)) std::printf("  FD and analytic tangents end at different tips\n");
    ref[npe - 2] = runs.best;
  }
  std::printf("\nvs BeamDyn: 2-node x%.2f / 2.26 = %.2f, 3-node x%.2f / 0.56 = %.2f (target: 10)\n", ref[0],
              ref[0] / 2.26, ref[1], ref[1] / 0.56);
  std::printf("RESULT structure_ref_blade_3node_realtime_factor=%.3f\n", ref[1]);
  std::printf("RESULT structure_realtime_factor_7el=%.3f\n", rotor7);
  std::printf("RESULT structure_ref_blade_realtime_factor=%.3f\n", ref[0]);
  return allOk ? 0 : 1;
}
