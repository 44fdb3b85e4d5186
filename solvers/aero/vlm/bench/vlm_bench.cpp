// vlm_bench: Biot-Savart kernel throughput (scalar, AVX2, AVX2 on 2 threads) against the
// machine's measured FMA peak and sqrt/divide throughput, and the wall time per developed
// revolution of the OLAF reference rotor (../shared/peers/olaf-rotor.md), with the direct kernel and
// with the tree code, the same for the four-blade hover rotor with 4 revolutions of free wake, and
// the tree code against the direct kernel on 1e4 to 1e6-element rotor wakes. Ends with RESULT lines.
//
// Usage: vlm_bench [--only kernel,ref-rotor,hover-rotor,rotor-tree,rotor-sweep,tree,sweep] [--skip-1e6]. The
// default runs kernel, ref-rotor, hover-rotor and tree (the 1e6 tree row takes minutes); --only runs the listed parts, --skip-1e6
// leaves out the 1e6 row, and only the RESULT lines of the parts that ran are printed. `sweep`
// (development, not in the default) runs the tree's theta / core guard / leaf settings on the
// reference rotor's wake (1.3e4 segments, one thread) against the direct kernel. `rotor-tree`
// (development, for profiling) runs only the tree half of ref-rotor; `rotor-sweep` (development)
// runs tree settings on the reference rotor's own free wake (rotorSweep).
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "solvers/aero/vlm/bench/peak_kernels.hpp"
#include "solvers/aero/vlm/biot_savart.hpp"
#include "solvers/aero/vlm/tests/test_rotors.hpp"
#include "solvers/aero/vlm/tests/test_wakes.hpp"
#include "solvers/aero/vlm/tree_evaluator.hpp"
#include "solvers/aero/vlm/uvlm_solver.hpp"

namespace {

using swashplate::vlm::CoreModel;
using swashplate::vlm::bench::fmaPeakGflops;
using swashplate::vlm::bench::sqrtDivThroughput;
using swashplate::vlm::PointSoA;
using swashplate::vlm::SegmentSoA;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// CPU time of the whole process (all threads), s. On a shared machine the wall time of a phase
// follows the other users' load; its CPU time is the work done, so ratios of CPU times compare two
// phases of one run that the load met differently.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <class F>
double interactionsPerSecond(F&& run, double interactions) {
  double best = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = Clock::now();
    int calls = 0;
    double t = 0.0;
    do {
      run();
      ++calls;
      t = seconds(t0, Clock::now());
    } while (t < 0.4);
    best = std::max(best, interactions * calls / t);
  }
  return best;
}

// OLAF reference rotor: 3 blades, R 4.91 m, hub 0.5 m, chord 0.27 m, twist 10 -> 2 deg, 8 m/s
// axial, 9.781 rad/s, 14 x 1 panels, 5 degree steps, 144 wake rows, one velocity evaluation per
// step (Adams-Bashforth 2). The rotor turns about +z; the wind blows along -z, which is the mirror
// image (symmetric section) of OLAF's windmill in our frame convention.
// Counts the interactions the solver asks for (as direct sums), then forwards to `inner`.
class CountingEvaluator final : public swashplate::vlm::VelocityEvaluator {
 public:
  explicit CountingEvaluator(const swashplate::vlm::VelocityEvaluator* inner) : inner_(inner) {}
  void evaluate(const SegmentSoA& segments, const PointSoA& targets, CoreModel model, PointSoA& out) const override {
    interactions += static_cast<double>(segments.size()) * static_cast<double>(targets.size());
    const auto t0 = Clock::now();
    inner_->evaluate(segments, targets, model, out);
    evaluate_seconds += seconds(t0, Clock::now());
    if (capture != nullptr && targets.size() >= 1024) {
      capture->first = segments;
      capture->second = targets;
    }
  }
  // Non-null: the inputs of the last evaluation with at least 1024 targets (a wake-node call).
  std::pair<SegmentSoA, PointSoA>* capture = nullptr;
  mutable double interactions = 0.0;
  mutable double evaluate_seconds = 0.0;  // wall time inside evaluate
  const swashplate::vlm::VelocityEvaluator* inner_;
};

// `tree` null: the direct kernel. With a tree, one more (untimed) step runs through `check`, a
// tree with the sampled error check on, whose result lands in *check_error.
double olafRotorSecondsPerRev(int threads, const swashplate::vlm::VelocityEvaluator* tree,
                              const swashplate::vlm::TreeEvaluator* check, double* thrust, double* interactions,
                              double* check_error, double* cpu_seconds,
                              std::pair<SegmentSoA, PointSoA>* capture = nullptr) {
  using namespace swashplate::vlm;
  const int nb = 3, ns = 14;
  const double r_tip = 4.91, r_hub = 0.5, chord = 0.27, omega = 9.781;
  const double dpsi = 5.0 * std::numbers::pi / 180.0, dt = dpsi / omega;
  std::vector<SurfaceDefinition> blades(nb);
  for (auto& s : blades) {
    s.chordwise_panels = 1;
    for (int j = 0; j < ns; ++j) {
      StationGeometry g;
      g.span_start = r_hub + (r_tip - r_hub) * j / ns;
      g.span_end = r_hub + (r_tip - r_hub) * (j + 1) / ns;
      g.span_position = 0.5 * (g.span_start + g.span_end);
      g.chord = chord;
      g.twist = (10.0 - 8.0 * (g.span_position - r_hub) / (r_tip - r_hub)) * std::numbers::pi / 180.0;
      s.stations.push_back(g);
    }
  }
  SolverOptions opt;
  opt.max_wake_rows = 144;
  opt.threads = threads;
  UvlmSolver solver(blades, opt);
  const DirectEvaluator direct(threads);
  CountingEvaluator counter(tree != nullptr ? tree : &direct);
  counter.capture = capture;
  solver.setEvaluator(&counter);
  const Eigen::Vector3d wind(0.0, 0.0, -8.0);
  auto kin = [&](int n) {
    std::vector<std::vector<StationKinematics>> k(nb);
    for (int b = 0; b < nb; ++b) {
      const double psi = n * dpsi + 2.0 * std::numbers::pi * b / nb;
      const Eigen::Matrix3d rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (int j = 0; j < ns; ++j) {
        StationKinematics s;
        s.position = rz * Eigen::Vector3d(blades[0].stations[static_cast<std::size_t>(j)].span_position, 0.0, 0.0);
        s.orientation = Eigen::Quaterniond(rz);
        s.angular_velocity = Eigen::Vector3d(0.0, 0.0, omega);
        s.velocity = s.angular_velocity.cross(s.position);
        k[static_cast<std::size_t>(b)].push_back(s);
      }
    }
    return k;
  };
  int n = 0;
  for (; n < 144; ++n) solver.step(kin(n), wind, dt);  // two revolutions: the wake reaches full length
  const auto t0 = Clock::now();
  const double c0 = processCpuSeconds();
  counter.interactions = 0.0;
  counter.evaluate_seconds = 0.0;
  for (; n < 216; ++n) solver.step(kin(n), wind, dt);
  const double t = seconds(t0, Clock::now());
  std::printf("  (velocity evaluations %.3f s of the revolution's %.3f s; the rest is the solver's own work)\n",
              counter.evaluate_seconds, t);
  *cpu_seconds = processCpuSeconds() - c0;
  double fz = 0.0;
  for (int b = 0; b < nb; ++b) {
    for (const auto& l : solver.loads(static_cast<std::size_t>(b))) fz += l.force.z();
  }
  *thrust = -fz;
  *interactions = counter.interactions;
  if (check != nullptr) {
    counter.inner_ = check;
    solver.step(kin(n), wind, dt);
    *check_error = check->lastCheck().max_rel_error;
  }
  return t;
}

// The four-blade hover rotor of cases/vlm_hover_free_wake.case (testing::HoverRotor: R 5 m, chord 0.3142 m, 8 equal
// strips from 0.2 R, -8 deg twist, 6 deg collective, 30 rad/s, one chordwise panel) at 5-degree
// steps with 4 revolutions of free wake (288 node rows per blade, Adams-Bashforth 2). The wake is
// built by the prescribed start (convected at the closed-form momentum inflow, 6.28 m/s, until it
// has its full length: no wake-node evaluations), then one revolution of free wake is timed.
// `tree` null: the direct kernel. Returns wall seconds per revolution; *cpu_seconds, *thrust (N).
double hoverRotorSecondsPerRev(int threads, const swashplate::vlm::VelocityEvaluator* tree, double* cpu_seconds,
                               double* thrust, double* interactions) {
  using namespace swashplate::vlm;
  const testing::HoverRotor rotor;
  const int rows = 288, per_rev = 72;
  const double dpsi = 5.0 * std::numbers::pi / 180.0, dt = dpsi / testing::HoverRotor::kOmega;
  SolverOptions opt;
  opt.max_wake_rows = rows;
  opt.threads = threads;
  opt.prescribed_start = true;
  opt.prescribed_inflow = Eigen::Vector3d(0.0, 0.0, -testing::closedFormInflow());
  UvlmSolver solver(rotor.surfaces(), opt);
  const DirectEvaluator direct(threads);
  CountingEvaluator counter(tree != nullptr ? tree : &direct);
  solver.setEvaluator(&counter);
  int n = 0;
  for (; n <= rows; ++n) solver.step(rotor.kinematics(n * dpsi), Eigen::Vector3d::Zero(), dt);  // full length: free from here
  const auto t0 = Clock::now();
  const double c0 = processCpuSeconds();
  counter.interactions = 0.0;
  for (const int end = n + per_rev; n < end; ++n) solver.step(rotor.kinematics(n * dpsi), Eigen::Vector3d::Zero(), dt);
  const double t = seconds(t0, Clock::now());
  *cpu_seconds = processCpuSeconds() - c0;
  *interactions = counter.interactions;
  *thrust = testing::HoverRotor::thrust(solver);
  return t;
}

struct TreeRow {
  std::size_t segments = 0, targets = 0;
  double tree_s = 0.0, direct_s = 0.0, max_rel_error = 0.0;
  bool direct_sampled = false;
  std::size_t samples = 0;
};

// Tree code against the direct kernel on a rotor wake of about n segments (3 blades, ns panels,
// `rows` node rows over `revolutions` revolutions of wake), targets at the wake nodes, both on `threads` threads. Above
// `full_direct_limit` interactions the direct sum is timed on an evenly spaced sample of targets
// and scaled to all of them, and the error is the sampled one.
TreeRow treeAgainstDirect(int ns, int rows, double revolutions, int threads, double full_direct_limit) {
  using namespace swashplate::vlm;
  TreeRow row;
  SegmentSoA s;
  PointSoA p, tree_u, direct_u;
  swashplate::vlm::testing::helicalWake(3, ns, rows, 2.0 * std::numbers::pi * revolutions / rows, 0.002, s, p);
  row.segments = s.size();
  row.targets = p.size();
  TreeOptions o;
  o.threads = threads;
  const TreeEvaluator tree(o);
  row.tree_s = 1e30;
  // Best of two below 1e6 segments; one at 1e6 (minutes on a loaded machine).
  const int reps = s.size() < 500000 ? 2 : 1;
  for (int rep = 0; rep < reps; ++rep) {
    const auto t0 = Clock::now();
    tree.evaluate(s, p, CoreModel::kVatistas, tree_u);
    row.tree_s = std::min(row.tree_s, seconds(t0, Clock::now()));
  }
  const double inter = static_cast<double>(s.size()) * static_cast<double>(p.size());
  if (inter <= full_direct_limit) {
    const auto t0 = Clock::now();
    inducedVelocitySimd(s, p, CoreModel::kVatistas, direct_u, threads);
    row.direct_s = seconds(t0, Clock::now());
    row.samples = p.size();
    row.max_rel_error = checkAgainstDirect(s, p, CoreModel::kVatistas, tree_u, p.size(), threads).max_rel_error;
  } else {
    row.direct_sampled = true;
    row.samples = static_cast<std::size_t>(full_direct_limit / static_cast<double>(s.size()));
    const auto t0 = Clock::now();
    const TreeErrorCheck c = checkAgainstDirect(s, p, CoreModel::kVatistas, tree_u, row.samples, threads);
    row.direct_s = seconds(t0, Clock::now()) * static_cast<double>(p.size()) / static_cast<double>(row.samples);
    row.max_rel_error = c.max_rel_error;
  }
  return row;
}

// The tree's settings on the rotor-sized wake of helicalWake(3, 14, 145, 5 deg): error, work and
// time against the direct kernel, one thread, best of two evaluations each.
void treeSweep() {
  using namespace swashplate::vlm;
  SegmentSoA s;
  PointSoA p, direct, tree;
  swashplate::vlm::testing::helicalWake(3, 14, 145, 5.0 * std::numbers::pi / 180.0, 0.005, s, p);
  double direct_s = 1e30, direct_cpu = 1e30;
  auto t0 = Clock::now();
  for (int rep = 0; rep < 2; ++rep) {
    t0 = Clock::now();
    const double c0 = processCpuSeconds();
    inducedVelocitySimd(s, p, CoreModel::kVatistas, direct, 1);
    direct_s = std::min(direct_s, seconds(t0, Clock::now()));
    direct_cpu = std::min(direct_cpu, processCpuSeconds() - c0);
  }
  std::printf("tree sweep: %zu segments, %zu targets, direct %.3f s (CPU %.3f s, 1 thread, best of 2; tree: best "
              "of 3)\n", s.size(), p.size(), direct_s, direct_cpu);
  struct Setting {
    double theta, guard;
    int leaf_segments, leaf_targets;
  };
  const Setting settings[] = {{0.3, 4, 64, 64},  {0.27, 4, 32, 64}, {0.29, 4, 32, 64}, {0.3, 4, 32, 64}, {0.27, 4, 32, 32}, {0.27, 4, 32, 48},
                              {0.27, 4, 24, 32}, {0.27, 4, 48, 32}, {0.27, 4, 48, 64}, {0.25, 4, 32, 32}};
  for (const Setting& g : settings) {
    TreeOptions o;
    o.theta = g.theta;
    o.core_guard = g.guard;
    o.leaf_segments = g.leaf_segments;
    o.leaf_targets = g.leaf_targets;
    o.threads = 1;
    const TreeEvaluator t(o);
    double best = 1e30, best_cpu = 1e30;
    for (int rep = 0; rep < 3; ++rep) {
      t0 = Clock::now();
      const double c0 = processCpuSeconds();
      t.evaluate(s, p, CoreModel::kVatistas, tree);
      best = std::min(best, seconds(t0, Clock::now()));
      best_cpu = std::min(best_cpu, processCpuSeconds() - c0);
    }
    const double e = checkAgainstDirect(s, p, CoreModel::kVatistas, tree, p.size(), 1).max_rel_error;
    std::printf("theta %.2f guard %4.0f leaves %2d/%2d: max rel error %.3g, near %.3g, far %.3g, %.3f s "
                "(CPU %.3f s), tree/direct %.3f (CPU %.3f)\n",
                g.theta, g.guard, g.leaf_segments, g.leaf_targets, e, t.lastNearInteractions(),
                t.lastFarInteractions(), best, best_cpu, best / direct_s, best_cpu / direct_cpu);
  }
}


// The tree's settings on the reference rotor's own free wake (the wake-node evaluation of the
// last step of a tree run of ref-rotor, about 1.3e4 segments and 6.5e3 targets): error against the
// direct sum over every target, work, and the CPU time of one evaluation on 1 and 2 threads.
void rotorSweep() {
  using namespace swashplate::vlm;
  std::pair<SegmentSoA, PointSoA> wake;
  {
    TreeOptions o;
    o.threads = 2;
    const TreeEvaluator t(o);
    double thrust = 0.0, inter = 0.0, err = 0.0, cpu = 0.0;
    olafRotorSecondsPerRev(2, &t, nullptr, &thrust, &inter, &err, &cpu, &wake);
  }
  const SegmentSoA& s = wake.first;
  const PointSoA& p = wake.second;
  PointSoA direct, tree;
  inducedVelocitySimd(s, p, CoreModel::kVatistas, direct, 2);
  // Best of 5 in process CPU time (on a shared machine the wall time follows the other users' load;
  // on 2 threads it includes the threads' spinning at the evaluation's serial steps).
  auto best = [&](auto&& run) {
    double b = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
      const double c0 = processCpuSeconds();
      run();
      b = std::min(b, processCpuSeconds() - c0);
    }
    return b;
  };
  const double d1 = best([&] { inducedVelocitySimd(s, p, CoreModel::kVatistas, direct, 1); });
  const double d2 = best([&] { inducedVelocitySimd(s, p, CoreModel::kVatistas, direct, 2); });
  std::printf("rotor sweep: %zu segments, %zu targets (the rotor's last wake-node call), direct %.4f s CPU (1 thread) "
              "%.4f s CPU (2 threads)\n", s.size(), p.size(), d1, d2);
  const TreeOptions defaults;
  struct Setting {
    double theta;
    int leaf_segments, leaf_targets;
  };
  const Setting settings[] = {{defaults.theta, defaults.leaf_segments, defaults.leaf_targets}, {0.27, 32, 32}, {0.27, 32, 128}, {0.27, 24, 64}, {0.27, 48, 64}, {0.29, 32, 64}};
  for (const Setting& g : settings) {
    TreeOptions o;
    o.theta = g.theta;
    o.leaf_segments = g.leaf_segments;
    o.leaf_targets = g.leaf_targets;
    o.threads = 1;
    const TreeEvaluator t1(o);
    o.threads = 2;
    const TreeEvaluator t2(o);
    const double s1 = best([&] { t1.evaluate(s, p, CoreModel::kVatistas, tree); });
    const double s2 = best([&] { t2.evaluate(s, p, CoreModel::kVatistas, tree); });
    const double e = checkAgainstDirect(s, p, CoreModel::kVatistas, tree, p.size(), 2).max_rel_error;
    std::printf("theta %.3f leaves %2d/%2d: max rel error %.3g, near %.3g, far %.3g, CPU %.4f s (1 thread) %.4f s "
                "(2 threads), tree/direct CPU %.3f (1 thread)\n",
                g.theta, g.leaf_segments, g.leaf_targets, e, t2.lastNearInteractions(), t2.lastFarInteractions(), s1,
                s2, s1 / d1);
  }
}
}  // namespace

int main(int argc, char** argv) {
  using namespace swashplate::vlm;
  // Line-buffered: the tree rows at 1e6 take minutes, and the lines before them should be visible.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const std::set<std::string> parts_known = {"kernel", "ref-rotor", "hover-rotor", "rotor-tree", "rotor-sweep",
                                               "tree", "sweep"};
  std::set<std::string> parts = {"kernel", "ref-rotor", "hover-rotor", "tree"};
  bool skip_1e6 = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--skip-1e6") == 0) {
      skip_1e6 = true;
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      parts.clear();
      std::stringstream list(argv[++i]);
      for (std::string part; std::getline(list, part, ',');) {
        if (parts_known.count(part) == 0) {
          std::fprintf(stderr, "vlm_bench: --only %s: unknown part '%s' (expected kernel, ref-rotor, hover-rotor, rotor-tree, rotor-sweep, tree, sweep)\n",
                       argv[i], part.c_str());
          return 2;
        }
        parts.insert(part);
      }
    } else {
      std::fprintf(stderr, "vlm_bench: unknown argument '%s' (usage: vlm_bench [--only kernel,ref-rotor,hover-rotor,rotor-tree,rotor-sweep,tree,sweep] "
                           "[--skip-1e6])\n", argv[i]);
      return 2;
    }
  }
  const bool run_kernel = parts.count("kernel") > 0, run_rotor = parts.count("ref-rotor") > 0,
             run_tree = parts.count("tree") > 0, run_rotor_tree_only = !run_rotor && parts.count("rotor-tree") > 0;
  if (parts.count("sweep") > 0) treeSweep();
  if (parts.count("rotor-sweep") > 0) rotorSweep();
  double scalar = 0.0, simd1 = 0.0, simd2 = 0.0, node1 = 0.0, peak1 = 0.0;
  if (run_kernel) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    SegmentSoA s;
    const std::size_t nseg = 4096, ntgt = 2048;
    for (std::size_t k = 0; k < nseg; ++k) {
      const double a[3] = {u(rng), u(rng), u(rng)};
      const double b[3] = {a[0] + 0.1 * u(rng), a[1] + 0.1 * u(rng), a[2] + 0.1 * u(rng)};
      s.push(a, b, u(rng), 1e-4);
    }
    PointSoA p, out;
    for (std::size_t i = 0; i < ntgt; ++i) p.push(u(rng), u(rng), u(rng));
    const double inter = static_cast<double>(nseg * ntgt);

    peak1 = fmaPeakGflops(1);
    const double peak2 = fmaPeakGflops(2);
    const double sqrt_rate = sqrtDivThroughput(false);
    const double div_rate = sqrtDivThroughput(true);
    scalar = interactionsPerSecond([&] { inducedVelocityScalar(s, p, CoreModel::kVatistas, out); }, inter);
    simd1 = interactionsPerSecond([&] { inducedVelocitySimd(s, p, CoreModel::kVatistas, out, 1); }, inter);
    simd2 = interactionsPerSecond([&] { inducedVelocitySimd(s, p, CoreModel::kVatistas, out, 2); }, inter);
    // A wake-like grid (64 x 64 nodes, 8064 segments, each node shared by up to 4): the kernel's
    // shared-node path, targets at the nodes like a free-wake convection.
    SegmentSoA grid;
    PointSoA grid_targets;
    for (int r = 0; r < 64; ++r) {
      for (int j = 0; j < 64; ++j) {
        const double a[3] = {0.05 * r, 0.05 * j, 0.01 * std::sin(0.2 * r)};
        const double b1[3] = {0.05 * r, 0.05 * (j + 1), 0.01 * std::sin(0.2 * r)};
        const double b2[3] = {0.05 * (r + 1), 0.05 * j, 0.01 * std::sin(0.2 * (r + 1))};
        if (j < 63) grid.push(a, b1, u(rng), 1e-4);
        if (r < 63) grid.push(a, b2, u(rng), 1e-4);
        grid_targets.push(a[0], a[1], a[2]);
      }
    }
    const double grid_inter = static_cast<double>(grid.size() * grid_targets.size());
    node1 = interactionsPerSecond(
        [&] { inducedVelocitySimd(grid, grid_targets, CoreModel::kVatistas, out, 1); }, grid_inter);
    const double node2 = interactionsPerSecond(
        [&] { inducedVelocitySimd(grid, grid_targets, CoreModel::kVatistas, out, 2); }, grid_inter);
    const double lo1 = interactionsPerSecond([&] { inducedVelocitySimd(s, p, CoreModel::kLambOseen, out, 1); }, inter);
    // sqrt and divide share one unit; the kernel needs kSqrtDivPerInteraction of them per lane.
    const double sqrtdiv_bound = 1.0 / (3.0 / sqrt_rate + 1.0 / div_rate);

    std::printf("vlm_bench: %zu segments x %zu targets, Vatistas core\n", nseg, ntgt);
    std::printf("%-28s %14s %10s %12s %14s\n", "kernel", "interact/s", "GFLOP/s", "of FMA peak", "of sqrt/div bnd");
    auto row = [&](const char* name, double rate, int flops, double peak, int threads) {
      std::printf("%-28s %14.4g %10.2f %11.1f%% %13.1f%%\n", name, rate, rate * flops * 1e-9,
                  100.0 * rate * flops * 1e-9 / peak, 100.0 * rate / (sqrtdiv_bound * threads));
    };
    row("scalar reference (1 thr)", scalar, kFlopsPerInteractionScalarVatistas, peak1, 1);
    row("AVX2+FMA (1 thread)", simd1, kFlopsPerInteractionVatistas, peak1, 1);
    row("AVX2+FMA (2 threads)", simd2, kFlopsPerInteractionVatistas, peak2, 2);
    row("AVX2 Lamb-Oseen (1 thread)", lo1, kFlopsPerInteractionLambOseen, peak1, 1);
    std::printf("%-28s %14.4g   (shared nodes: ~1.5 sqrt + 1 div per interaction)\n", "AVX2 wake grid (1 thread)", node1);
    std::printf("%-28s %14.4g\n", "AVX2 wake grid (2 threads)", node2);
    std::printf("flops/interaction: scalar %d, AVX2 Vatistas %d, AVX2 Lamb-Oseen %d (fma = 2, sqrt = div = 1)\n",
                kFlopsPerInteractionScalarVatistas, kFlopsPerInteractionVatistas, kFlopsPerInteractionLambOseen);
    std::printf("FMA peak: %.2f GFLOP/s (1 thread), %.2f GFLOP/s (2 threads)\n", peak1, peak2);
    std::printf("sqrt %.3g/s, div %.3g/s (lanes, 4-wide, 1 thread); Vatistas needs 3 sqrt + 1 div per interaction "
                "-> bound %.3g interactions/s per thread\n",
                sqrt_rate, div_rate, sqrtdiv_bound);
    std::printf("SIMD speedup %.2f, 2-thread scaling %.2f (FMA peak scaling %.2f: below 2 means the cores are shared)\n",
                simd1 / scalar, simd2 / simd1, peak2 / peak1);
  }

  double rev = 0.0, rev_tree = 0.0, rev_cpu_ratio = 0.0;
  // The tree half of ref-rotor; thrust_direct <= 0: no direct run to compare with.
  auto rotorTree = [&](double direct_s, double thrust_direct, double cpu_direct) {
    TreeOptions tree_options;
    tree_options.threads = 2;
    const TreeEvaluator rotor_tree(tree_options);
    tree_options.check_samples = 500;
    const TreeEvaluator rotor_check(tree_options);
    double thrust_tree = 0.0, rotor_check_error = 0.0, interactions = 0.0, cpu_tree = 0.0;
    rev_tree = olafRotorSecondsPerRev(2, &rotor_tree, &rotor_check, &thrust_tree, &interactions, &rotor_check_error,
                                      &cpu_tree);
    std::printf("OLAF reference rotor, tree (theta %.2f, guard %.0f): %.3f s per developed revolution on 2 threads "
                "(OLAF particle tree 4.06 s), CPU %.3f s, thrust %.1f N, sampled max error %.3g of the largest "
                "induced speed (500 targets, one step)\n",
                tree_options.theta, tree_options.core_guard, rev_tree, cpu_tree, thrust_tree, rotor_check_error);
    if (thrust_direct > 0.0) {
      rev_cpu_ratio = cpu_tree / cpu_direct;
      std::printf("  tree/direct %.3f (wall) %.3f (CPU), thrust %.2g relative to the direct run's %.1f N\n",
                  rev_tree / direct_s, rev_cpu_ratio, std::abs(thrust_tree - thrust_direct) / thrust_direct,
                  thrust_direct);
    }
  };
  if (run_rotor) {
    double thrust = 0.0, rotor_interactions = 0.0, unused = 0.0, cpu_direct = 0.0;
    rev = olafRotorSecondsPerRev(2, nullptr, nullptr, &thrust, &rotor_interactions, &unused, &cpu_direct);
    std::printf("OLAF reference rotor: %.3f s per developed revolution on 2 threads (OLAF direct 39.2 s, "
                "%.1fx faster), CPU %.3f s, %.3g interactions per revolution (%.3g/s), thrust %.1f N\n",
                rev, 39.2 / rev, cpu_direct, rotor_interactions, rotor_interactions / rev, thrust);
    rotorTree(rev, thrust, cpu_direct);
  } else if (run_rotor_tree_only) {
    rotorTree(0.0, 0.0, 0.0);
  }

  double hover_direct = 0.0, hover_tree = 0.0;
  if (parts.count("hover-rotor") > 0) {
    TreeOptions tree_options;
    tree_options.threads = 2;
    const TreeEvaluator hover_tree_evaluator(tree_options);
    const double period = 2.0 * std::numbers::pi / testing::HoverRotor::kOmega;  // s, one revolution
    for (const bool with_tree : {false, true}) {
      double cpu = 0.0, thrust = 0.0, interactions = 0.0;
      const double t = hoverRotorSecondsPerRev(2, with_tree ? &hover_tree_evaluator : nullptr, &cpu, &thrust,
                                               &interactions);
      (with_tree ? hover_tree : hover_direct) = t;
      std::printf("four-blade hover rotor (cases/vlm_hover_free_wake.case), 5 deg steps, 4 revolutions of free wake, "
                  "%s: %.3f s per revolution on 2 threads (%.3g x real time), CPU %.3f s, %.3g interactions, "
                  "thrust %.1f N\n",
                  with_tree ? "tree" : "direct", t, period / t, cpu, interactions, thrust);
    }
  }

  // Tree against direct on rotor wakes of 1e4, 2e4, 1e5 and 1e6 segments (2 threads each). Up to
  // 6e9 interactions the direct sum runs over all targets; beyond, on a sample, scaled.
  double speedup[4] = {}, error[4] = {};
  bool ran[4] = {};
  if (run_tree) {
    std::printf("%-10s %-9s %10s %10s %9s %12s  %s\n", "segments", "targets", "tree s", "direct s", "speedup",
                "max rel err", "direct");
    // {spanwise panels, node rows, revolutions}: 4 revolutions of wake, except the 2e4 row, the
    // wake of the vlm_tree_error validation (14 panels, 230 rows at 5 degrees).
    const double grids[4][3] = {{10, 159, 4}, {14, 230, 230.0 * 5.0 / 360.0}, {20, 813, 4}, {40, 4115, 4}};
    for (int g = 0; g < 4; ++g) {
      if (g == 3 && skip_1e6) continue;
      const TreeRow r = treeAgainstDirect(static_cast<int>(grids[g][0]), static_cast<int>(grids[g][1]),
                                          grids[g][2], 2, 6e9);
      std::printf("%-10zu %-9zu %10.4g %10.4g %9.2f %12.3g  %s (%zu targets)\n", r.segments, r.targets, r.tree_s,
                  r.direct_s, r.direct_s / r.tree_s, r.max_rel_error,
                  r.direct_sampled ? "sampled, scaled" : "all targets", r.samples);
      speedup[g] = r.direct_s / r.tree_s;
      error[g] = r.max_rel_error;
      ran[g] = true;
    }
  }

  // Extra figures first; the lines asked for come last, in their fixed order.
  if (run_kernel) {
    std::printf("RESULT vlm_simd_grid_interactions_per_s=%.4g\n", node1);
    std::printf("RESULT vlm_scalar_interactions_per_s=%.4g\n", scalar);
    std::printf("RESULT vlm_simd_interactions_per_s=%.4g\n", simd1);
    std::printf("RESULT vlm_simd_2threads_interactions_per_s=%.4g\n", simd2);
    std::printf("RESULT fma_peak_gflops=%.4g\n", peak1);
  }
  if (run_rotor) {
    std::printf("RESULT vlm_olaf_rotor_s_per_rev=%.4g\n", rev);
    std::printf("RESULT vlm_ref_rotor_tree_over_direct=%.3f\n", rev_tree / rev);
    std::printf("RESULT vlm_ref_rotor_tree_over_direct_cpu=%.3f\n", rev_cpu_ratio);
  }
  if (hover_direct > 0.0) {
    std::printf("RESULT vlm_hover_rotor_s_per_rev_direct=%.4g\n", hover_direct);
    std::printf("RESULT vlm_hover_rotor_s_per_rev_tree=%.4g\n", hover_tree);
  }
  if (ran[0]) std::printf("RESULT vlm_tree_speedup_1e4=%.3f\n", speedup[0]);
  if (ran[1]) {
    std::printf("RESULT vlm_tree_speedup_2e4=%.3f\n", speedup[1]);
    std::printf("RESULT vlm_tree_max_rel_error_2e4=%.3g\n", error[1]);
  }
  if (ran[3]) {
    std::printf("RESULT vlm_tree_speedup_1e6=%.3f\n", speedup[3]);
    std::printf("RESULT vlm_tree_max_rel_error_1e6=%.3g\n", error[3]);
  }
  if (run_kernel) {
    std::printf("RESULT vlm_simd_speedup=%.3f\n", simd1 / scalar);
    std::printf("RESULT vlm_thread_scaling=%.3f\n", simd2 / simd1);
  }
  if (ran[2]) {
    std::printf("RESULT vlm_tree_speedup_1e5=%.3f\n", speedup[2]);
    std::printf("RESULT vlm_tree_max_rel_error_1e5=%.3g\n", error[2]);
  }
  if (run_rotor) std::printf("RESULT vlm_ref_rotor_s_per_rev_direct=%.4g\n", rev);
  if (run_rotor || run_rotor_tree_only) std::printf("RESULT vlm_ref_rotor_s_per_rev_tree=%.4g\n", rev_tree);
  return 0;
}
