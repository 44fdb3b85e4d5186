// The split oscillator over real processes and DDS: the distributed run must reproduce the
// in-process reference bit for bit (determinism), and converge to the analytic solution of the
// monolithic system at the order the scheme predicts.
#include "solvers/testphysics/split_oscillator.hpp"
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <csignal>
#include <thread>
#include <cstdlib>
#include <utility>
#include <sys/wait.h>

namespace swashplate::testing {
namespace {

using testphysics::MassParams;
using testphysics::Scheme;
using namespace std::chrono_literals;

constexpr double kK = 39.47841760435743;  // (2 pi)^2 N/m, as in oscillatorCase()
const MassParams kStructure{1.0, kK, kK, 1.0, 0.0, 1};
const MassParams kAero{1.0, kK, kK, 0.0, 0.0, 1};

Csv runOscillator(const TempDir& dir, const std::string& scheme, double dt, double end, int domain) {
  const auto case_file = dir / (scheme + ".case");
  writeFile(case_file, oscillatorCase(scheme, dt, end));
  const auto out = dir / ("out-" + scheme + "-" + std::to_string(dt));
  const auto r = runSwashplate({"run", case_file.string(), "--output", out.string(), "--domain", std::to_string(domain), "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return readCsv(out / "histories.csv");
}

void expectBitwiseEqual(const Csv& csv, const std::vector<testphysics::Sample>& reference) {
  ASSERT_EQ(csv.rows.size(), reference.size());
  const auto x1 = csv.column("mass1.x"), v1 = csv.column("mass1.v"), x2 = csv.column("mass2.x"),
             v2 = csv.column("mass2.v"), f = csv.column("mass2.force");
  for (std::size_t n = 0; n < reference.size(); ++n) {
    // %.17g round-trips doubles exactly, so equality here is bitwise equality of the states.
    ASSERT_EQ(csv.rows[n][x1], reference[n].x1) << "step " << n;
    ASSERT_EQ(csv.rows[n][v1], reference[n].v1) << "step " << n;
    ASSERT_EQ(csv.rows[n][x2], reference[n].x2) << "step " << n;
    ASSERT_EQ(csv.rows[n][v2], reference[n].v2) << "step " << n;
    // The aero's force channel at level n is F(n), which the structure holds over step n.
    ASSERT_EQ(csv.rows[n][f], reference[n].F) << "step " << n;
  }
}

TEST(OscillatorRun, SerialMatchesInProcessReferenceBitwise) {
  TempDir dir("osc-serial");
  const Csv csv = runOscillator(dir, "SERIAL", 1e-3, 0.5, 41);
  expectBitwiseEqual(csv, testphysics::runStaggered(kStructure, kAero, 1e-3, 500, Scheme::Serial));
}

TEST(OscillatorRun, ParallelMatchesInProcessReferenceBitwise) {
  TempDir dir("osc-parallel");
  const Csv csv = runOscillator(dir, "PARALLEL", 1e-3, 0.5, 42);
  expectBitwiseEqual(csv, testphysics::runStaggered(kStructure, kAero, 1e-3, 500, Scheme::Parallel));
}

// The coupling pipeline's settings (docs/PROTOCOL.md, "Loads routing", "Command lookahead" and
// "Step windows") change when commands and reports go out and who relays the loads, never a
// value: every combination gives the in-process reference bit for bit, in both schemes. The
// orchestrator reads them from its environment, which `swashplate run` inherits from the test.
// Windows of 7 steps do not divide the 200 steps (the last window is short); 64 steps with one
// command ahead still keep the next window out.
TEST(OscillatorRun, EveryPipelineModeMatchesInProcessReferenceBitwise) {
  TempDir dir("osc-pipeline");
  struct Mode {
    const char* lookahead;
    const char* direct_loads;
    const char* window;
  };
  for (const Mode mode : {Mode{"0", "0", "16"}, Mode{"1", "0", "16"}, Mode{"0", "1", "16"}, Mode{"3", "1", "1"},
                          Mode{"2", "1", "7"}, Mode{"1", "1", "64"}}) {
    ::setenv("SWASHPLATE_LOOKAHEAD", mode.lookahead, 1);
    ::setenv("SWASHPLATE_DIRECT_LOADS", mode.direct_loads, 1);
    ::setenv("SWASHPLATE_WINDOW", mode.window, 1);
    for (const auto& [name, scheme] : {std::pair{"SERIAL", Scheme::Serial}, std::pair{"PARALLEL", Scheme::Parallel}}) {
      SCOPED_TRACE(fmt::format("{} lookahead {} direct loads {} window {}", name, mode.lookahead, mode.direct_loads,
                               mode.window));
      const Csv csv = runOscillator(dir, name, 1e-3, 0.2, 3);
      expectBitwiseEqual(csv, testphysics::runStaggered(kStructure, kAero, 1e-3, 200, scheme));
    }
  }
  ::unsetenv("SWASHPLATE_LOOKAHEAD");
  ::unsetenv("SWASHPLATE_DIRECT_LOADS");
  ::unsetenv("SWASHPLATE_WINDOW");
}

double maxErrorX1(const Csv& csv) {
  const testphysics::MonolithicOscillator exact(kStructure, kAero);
  const auto t = csv.column("time"), x1 = csv.column("mass1.x");
  double e = 0.0;
  for (const auto& row : csv.rows) e = std::max(e, std::abs(row[x1] - exact.at(row[t]).x1));
  return e;
}

// Validation against the analytic solution of the monolithic two-mass system, over real
// processes. Theory (solvers/testphysics/split_oscillator.hpp): both explicit staggered schemes
// are first order; the parallel (Jacobi) scheme lags both coupling quantities and the serial
// (Gauss-Seidel) one only the force, so its error constant is larger, by 2.42 asymptotically for
// this system. Tolerances: observed order within 0.9..1.1; ratio within 5% of 2.42.
TEST(OscillatorValidation, ConvergesToMonolithicAtFirstOrder) {
  TempDir dir("osc-validation");
  const double dts[] = {2e-3, 1e-3, 5e-4};
  double serial[3], parallel[3];
  for (int i = 0; i < 3; ++i) {
    serial[i] = maxErrorX1(runOscillator(dir, "SERIAL", dts[i], 2.0, 43));
    parallel[i] = maxErrorX1(runOscillator(dir, "PARALLEL", dts[i], 2.0, 43));
  }
  for (int i = 0; i < 2; ++i) {
    const double order_serial = std::log2(serial[i] / serial[i + 1]);
    const double order_parallel = std::log2(parallel[i] / parallel[i + 1]);
    std::printf("dt %.1e -> %.1e: serial error %.4e -> %.4e (order %.3f), parallel %.4e -> %.4e (order %.3f)\n",
                dts[i], dts[i + 1], serial[i], serial[i + 1], order_serial, parallel[i], parallel[i + 1],
                order_parallel);
    EXPECT_NEAR(order_serial, 1.0, 0.1);
    EXPECT_NEAR(order_parallel, 1.0, 0.1);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(parallel[i], serial[i]);
    EXPECT_NEAR(parallel[i] / serial[i], 2.42, 0.05 * 2.42) << "dt " << dts[i];
  }
  // Converges: at dt = 5e-4 over 2 s the serial error is below 0.6% of the 1 m amplitude.
  EXPECT_LT(serial[2], 6e-3);
}

// A standing server daemon (`swashplate serve` without --once) serves run after run with fresh
// state: a serial run, a run that fails mid-way (its structure injects a failure), then a
// parallel run with another time step. Both good runs must equal their in-process references
// bit for bit, every run must have been served by the same daemon process, and the daemon must
// still be waiting afterwards, until SIGTERM ends it.
TEST(ServerDaemon, ServesConsecutiveRunsWithFreshState) {
  TempDir dir("daemon");
  const int domain = 94;
  auto daemon = startSwashplate("mass2", {"serve", "aero", "--name", "mass2", "--domain", std::to_string(domain)},
                                dir / "mass2.log");
  ASSERT_TRUE(eventually(
      [&] { return readFile(dir / "mass2.log").find("waiting for a run configuration") != std::string::npos; }, 20s));
  const auto run = [&](const std::string& name, const std::string& text) {
    writeFile(dir / (name + ".case"), text);
    return runSwashplate({"run", (dir / (name + ".case")).string(), "--output", (dir / name).string(), "--domain",
                          std::to_string(domain), "-q"});
  };

  const auto serial = run("serial", oscillatorCase("SERIAL", 1e-3, 0.3, /*aero_external=*/true));
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  expectBitwiseEqual(readCsv(dir / "serial" / "histories.csv"),
                     testphysics::runStaggered(kStructure, kAero, 1e-3, 300, Scheme::Serial));

  // The structure fails at time level 20 while the daemon waits for its kinematics.
  std::string failing = oscillatorCase("SERIAL", 1e-3, 0.3, /*aero_external=*/true);
  const std::string structure = "model: \"oscillator_mass\" surfaces: \"interface\"\n  oscillator_mass { mass: 1";
  ASSERT_NE(failing.find(structure), std::string::npos);
  failing.replace(failing.find(structure), failing.find('}', failing.find(structure)) + 1 - failing.find(structure),
                  "model: \"null\" surfaces: \"interface\" null_physics { fail_at_step: 20 }");
  const auto failed = run("failed", failing);
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_NE(failed.output.find("failure injected at step 20"), std::string::npos) << failed.output;

  const auto parallel = run("parallel", oscillatorCase("PARALLEL", 2e-3, 0.3, /*aero_external=*/true));
  ASSERT_EQ(parallel.exit_code, 0) << parallel.output;
  expectBitwiseEqual(readCsv(dir / "parallel" / "histories.csv"),
                     testphysics::runStaggered(kStructure, kAero, 2e-3, 150, Scheme::Parallel));

  for (const char* name : {"serial", "failed", "parallel"})
    EXPECT_EQ(manifestPids(dir / name / "manifest.json").at("mass2"), daemon.pid()) << name;
  const std::string log = readFile(dir / "mass2.log");
  EXPECT_TRUE(processAlive(daemon.pid())) << log;
  EXPECT_TRUE(eventually([&] {
    const std::string l = readFile(dir / "mass2.log");
    return l.rfind("waiting for the next run configuration") > l.rfind("serving run");
  }, 10s)) << log;
  daemon.signal(SIGTERM);
  ASSERT_TRUE(daemon.waitFor(10s));
  EXPECT_TRUE(WIFEXITED(*daemon.status()) && WEXITSTATUS(*daemon.status()) == 128 + SIGTERM)
      << launcher::describeStatus(*daemon.status());
}

// A daemon that starts while two runs wait on its domain gets both run configurations and serves
// the one that names it. (The runtime once kept only the latest configuration: when both arrived
// in one take with the other run's last, the run with its name was lost, as in CI's
// Ctl.SeveralRunsOnOneDomainNeedRun. That needs both in one take, which this test cannot force;
// it covers the daemon's choice, not that race.)
TEST(ServerDaemon, ServesItsRunAmongSeveralOnTheDomain) {
  TempDir dir("daemon-pick");
  const int domain = 31;
  const auto start = [&](const std::string& name, const std::string& text) {
    writeFile(dir / (name + ".case"), text);
    return startSwashplate(name, {"run", (dir / (name + ".case")).string(), "--output", (dir / name).string(),
                                  "--domain", std::to_string(domain), "-q"},
                           dir / (name + ".log"));
  };
  // Both wait for an external aero server: "mass2" (this daemon) and "aero" (never started).
  auto other = start("other", nullCase(1, 0.3, "", "", /*aero_external=*/true));
  auto mine = start("mine", oscillatorCase("SERIAL", 1e-3, 0.3, /*aero_external=*/true));
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(dir / "mine" / "manifest.json") &&
                                      std::filesystem::exists(dir / "other" / "manifest.json"); },
                         20s));
  std::this_thread::sleep_for(500ms);  // both RunConfigs are out (published right after the manifest)
  auto daemon = startSwashplate("mass2", {"serve", "aero", "--name", "mass2", "--domain", std::to_string(domain), "--once"},
                                dir / "mass2.log");
  ASSERT_TRUE(mine.waitFor(20s)) << readFile(dir / "mass2.log");
  EXPECT_EQ(WEXITSTATUS(*mine.status()), 0) << readFile(dir / "mine.log") << readFile(dir / "mass2.log");
  expectBitwiseEqual(readCsv(dir / "mine" / "histories.csv"),
                     testphysics::runStaggered(kStructure, kAero, 1e-3, 300, Scheme::Serial));
  EXPECT_EQ(manifestPids(dir / "mine" / "manifest.json").at("mass2"), daemon.pid());
  ASSERT_TRUE(daemon.waitFor(10s)) << readFile(dir / "mass2.log");  // --once: it ends with its run
  EXPECT_EQ(WEXITSTATUS(*daemon.status()), 0) << readFile(dir / "mass2.log");
  other.signal(SIGTERM);  // still waiting for its "aero"
  ASSERT_TRUE(other.waitFor(10s));
}

}  // namespace
}  // namespace swashplate::testing
