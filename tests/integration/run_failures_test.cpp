// Bad input and failures, each with real processes: the message names the problem, the exit code
// is nonzero, the servers are stopped, and the outputs written so far are kept.
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <sys/wait.h>

namespace swashplate::testing {
namespace {

using namespace std::chrono_literals;

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

std::vector<std::string> runArgs(const TempDir& dir, const std::string& case_name, int domain) {
  return {"run", (dir / case_name).string(), "--output", (dir / "out").string(), "--domain", std::to_string(domain), "-q"};
}

TEST(BadInput, MalformedCaseNamesFileLineAndColumn) {
  TempDir dir("malformed");
  writeFile(dir / "bad.case", "name: \"x\"\ntime { start: 0 end: 1 dt: 0.1 }\ncoupling { schem: SERIAL }\n");
  for (const auto& args : {std::vector<std::string>{"check", (dir / "bad.case").string()},
                           std::vector<std::string>{"run", (dir / "bad.case").string(), "--domain", "50"}}) {
    const auto r = runSwashplate(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, (dir / "bad.case").string() + ":3:12")) << r.output;
    EXPECT_TRUE(contains(r.output, "schem")) << r.output;
  }
}

TEST(BadInput, InvalidValueSaysWhatWasExpected) {
  TempDir dir("invalid");
  std::string text = oscillatorCase("SERIAL", 1e-3, 1.0);
  text.replace(text.find("dt: 0.001"), 9, "dt: -0.5");
  writeFile(dir / "bad.case", text);
  const auto r = runSwashplate({"run", (dir / "bad.case").string(), "--domain", "51"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "bad.case:2:")) << r.output;
  EXPECT_TRUE(contains(r.output, "time.dt")) << r.output;
  EXPECT_TRUE(contains(r.output, "-0.5")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << "nothing may start on an invalid case";
}

TEST(BadInput, ServerWithAnotherSchemaHashIsRefusedByName) {
  TempDir dir("schema");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 1.0, /*aero_external=*/true));
  auto aero = startSwashplate("mass2", {"serve", "aero", "--name", "mass2", "--domain", "52", "--config-timeout", "30",
                                        "--once",
                                        "--fake-schema-hash", "0123456789abcdef"},
                              dir / "mass2.log");
  ASSERT_TRUE(eventually([&] { return contains(readFile(dir / "mass2.log"), "waiting for a run configuration"); }, 20s));
  const auto r = runSwashplate(runArgs(dir, "c.case", 52));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "participant 'mass2'")) << r.output;
  EXPECT_TRUE(contains(r.output, "schema hash 0123456789abcdef")) << r.output;
  EXPECT_TRUE(contains(r.output, "refused")) << r.output;
  EXPECT_TRUE(aero.waitFor(10s)) << "the refused server must stop when the run does";
}

TEST(BadInput, DuplicateParticipantNameIsRefused) {
  TempDir dir("duplicate");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 20.0, /*aero_external=*/true));
  const std::vector<std::string> serve{"serve", "aero", "--name", "mass2", "--domain", "53", "--config-timeout", "30"};
  auto first = startSwashplate("mass2a", serve, dir / "a.log");
  auto second = startSwashplate("mass2b", serve, dir / "b.log");
  // Both must be up before the run starts, or the second may simply miss the run.
  for (const char* log : {"a.log", "b.log"})
    ASSERT_TRUE(eventually([&] { return contains(readFile(dir / log), "waiting for a run configuration"); }, 20s));
  const auto r = runSwashplate(runArgs(dir, "c.case", 53));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "two processes announce the participant name 'mass2'")) << r.output;
  // The servers are daemons: one that had not yet matched the refused run's endpoints keeps
  // waiting for a run; the ChildProcess destructors stop them.
}

TEST(BadInput, MissingParticipantIsNamedAfterTheStartupTimeout) {
  TempDir dir("missing");
  std::string text = oscillatorCase("SERIAL", 1e-3, 1.0, /*aero_external=*/true);
  text.replace(text.find("startup_timeout: 20"), 19, "startup_timeout: 2");
  writeFile(dir / "c.case", text);
  const auto r = runSwashplate(runArgs(dir, "c.case", 60));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "did not announce themselves within 2 s: mass2")) << r.output;
  EXPECT_TRUE(contains(r.output, "swashplate serve aero --name mass2 --domain 60")) << r.output;
  EXPECT_TRUE(contains(readFile(dir / "out" / "summary.txt"), "before step 0")) << "a failed run says where it stopped";
}

// The aero's failure injected at time level 25 (ADVANCE 24) stopped the run cleanly: exit 1, the
// participant and the step named, levels 0..24 kept.
void expectStoppedByAeroAtStep24(const CommandResult& r, const TempDir& dir) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "at step 24")) << r.output;
  EXPECT_TRUE(contains(r.output, "[aero]")) << r.output;
  EXPECT_TRUE(contains(r.output, "failure injected at step 25")) << r.output;
  const Csv log = readCsv(dir / "out" / "coupling_log.csv");
  EXPECT_EQ(log.rows.size(), 25u) << "steps 0..24 were accepted and must be kept";
  EXPECT_TRUE(contains(readFile(dir / "out" / "summary.txt"), "status: failed"));
}

TEST(RunFailures, FailedReportStopsCleanlyNamingParticipantAndStep) {
  TempDir dir("failed");
  writeFile(dir / "c.case", nullCase(3, 1.0, "fail_at_step: 25"));
  expectStoppedByAeroAtStep24(runSwashplate(runArgs(dir, "c.case", 54)), dir);
}

// The same failure on the session-3 path (no command lookahead, loads relayed by the
// orchestrator), and in the parallel scheme with lookahead, where the structure can finish step
// 24 before the aero's failure of step 24 arrives and then waits for loads that never come:
// FINISH must end that wait, and the named step and the kept levels must not change. Step
// windows of 7 put step 24 inside a window (21..27) in both schemes: the failed server's held OK
// reports of 21..23 go out before its FAILED report, the other server's within the flush bound.
TEST(RunFailures, FailedReportStopsCleanlyInEveryPipelineMode) {
  struct Mode {
    const char* scheme;
    const char* lookahead;
    const char* direct_loads;
    const char* window;
    int domain;
  };
  for (const Mode mode : {Mode{"SERIAL", "0", "0", "16", 4}, Mode{"PARALLEL", "2", "1", "16", 5},
                          Mode{"PARALLEL", "0", "0", "16", 6}, Mode{"PARALLEL", "2", "1", "1", 27},
                          Mode{"SERIAL", "2", "1", "7", 25}, Mode{"PARALLEL", "2", "1", "7", 26}}) {
    SCOPED_TRACE(std::string(mode.scheme) + " lookahead " + mode.lookahead + " direct loads " + mode.direct_loads +
                 " window " + mode.window);
    TempDir dir("failed-mode");
    std::string text = nullCase(3, 1.0, "fail_at_step: 25");
    text.replace(text.find("scheme: SERIAL"), 14, std::string("scheme: ") + mode.scheme);
    writeFile(dir / "c.case", text);
    ::setenv("SWASHPLATE_LOOKAHEAD", mode.lookahead, 1);
    ::setenv("SWASHPLATE_DIRECT_LOADS", mode.direct_loads, 1);
    ::setenv("SWASHPLATE_WINDOW", mode.window, 1);
    const auto r = runSwashplate(runArgs(dir, "c.case", mode.domain), 30s);
    ::unsetenv("SWASHPLATE_LOOKAHEAD");
    ::unsetenv("SWASHPLATE_DIRECT_LOADS");
    ::unsetenv("SWASHPLATE_WINDOW");
    expectStoppedByAeroAtStep24(r, dir);
    // FINISH ended every server's wait (none needed the launcher's SIGTERM).
    EXPECT_FALSE(contains(r.output, "stopped by signal")) << r.output;
  }
}

TEST(RunFailures, HungSolverIsCaughtByTheStepDeadline) {
  TempDir dir("hung");
  writeFile(dir / "c.case", nullCase(3, 1.0, "hang_at_step: 10", "step_deadline: 2"));
  // runSwashplate's timeout (exit 124) would catch a run that waits for the hung server forever.
  const auto r = runSwashplate(runArgs(dir, "c.case", 55));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "ADVANCE step 9: nothing from aero (report)")) << r.output;
  EXPECT_TRUE(contains(r.output, "hung")) << r.output;
  EXPECT_EQ(readCsv(dir / "out" / "coupling_log.csv").rows.size(), 10u);
}

// Starts a long run in the background and waits until it is stepping.
struct BackgroundRun {
  BackgroundRun(const TempDir& dir, const std::string& case_text, int domain)
      : out(dir / "out"),
        process(startSwashplate("run", {"run", (dir / "c.case").string(), "--output", out.string(), "--domain",
                                        std::to_string(domain), "-q"},
                                dir / "run.log")) {
    (void)case_text;
  }
  bool stepping() const {
    return eventually(
        [&] {
          return std::filesystem::exists(out / "coupling_log.csv") && readFile(out / "coupling_log.csv").size() > 2000;
        },
        20s);
  }
  std::filesystem::path out;
  launcher::ChildProcess process;
};

TEST(RunFailures, LocalChildKilledMidRunIsNoticedBySigchld) {
  TempDir dir("killed-local");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 1000.0));
  BackgroundRun run(dir, "", 56);
  ASSERT_TRUE(run.stepping()) << readFile(dir / "run.log");
  const auto pids = manifestPids(run.out / "manifest.json");
  ASSERT_TRUE(pids.count("mass2"));
  ::kill(pids.at("mass2"), SIGKILL);
  ASSERT_TRUE(run.process.waitFor(15s));
  EXPECT_EQ(WEXITSTATUS(*run.process.status()), 1);
  const std::string log = readFile(dir / "run.log");
  EXPECT_TRUE(contains(log, "participant 'mass2'")) << log;
  // Only the SIGCHLD path knows the wait status; the liveliness path would say "was lost".
  EXPECT_TRUE(contains(log, "killed by signal 9")) << log;
  EXPECT_FALSE(processAlive(pids.at("mass1"))) << "the other server must be stopped too";
  const Csv h = readCsv(run.out / "histories.csv");
  EXPECT_GT(h.rows.size(), 10u) << "the outputs written so far are kept";
  EXPECT_TRUE(contains(readFile(run.out / "summary.txt"), "status: failed"));
}

TEST(RunFailures, RemoteServerKilledIsNoticedByItsLease) {
  TempDir dir("killed-remote");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 1000.0, /*aero_external=*/true));
  auto aero = startSwashplate("mass2", {"serve", "aero", "--name", "mass2", "--domain", "57", "--config-timeout", "30"},
                              dir / "mass2.log");
  BackgroundRun run(dir, "", 57);
  ASSERT_TRUE(run.stepping()) << readFile(dir / "run.log");
  aero.signal(SIGKILL);
  ASSERT_TRUE(run.process.waitFor(20s));
  EXPECT_EQ(WEXITSTATUS(*run.process.status()), 1);
  const std::string log = readFile(dir / "run.log");
  // Not our child, so no SIGCHLD: the liveliness lease (4 s) or the step deadline notices it.
  EXPECT_TRUE(contains(log, "mass2")) << log;
  EXPECT_TRUE(contains(log, "was lost") || contains(log, "step deadline")) << log;
  EXPECT_GT(readCsv(run.out / "histories.csv").rows.size(), 10u);
}

TEST(RunFailures, CtrlCStopsEveryProcessAndKeepsOutputs) {
  TempDir dir("sigint");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 1000.0));
  BackgroundRun run(dir, "", 58);
  ASSERT_TRUE(run.stepping()) << readFile(dir / "run.log");
  const auto pids = manifestPids(run.out / "manifest.json");
  ASSERT_EQ(pids.size(), 2u);
  run.process.signal(SIGINT);
  ASSERT_TRUE(run.process.waitFor(15s));
  EXPECT_EQ(WEXITSTATUS(*run.process.status()), 128 + SIGINT);
  for (const auto& [name, pid] : pids) EXPECT_TRUE(eventually([&] { return !processAlive(pid); }, 5s)) << name;
  const std::string summary = readFile(run.out / "summary.txt");
  EXPECT_TRUE(contains(summary, "interrupted by signal 2")) << summary;
  EXPECT_GT(readCsv(run.out / "histories.csv").rows.size(), 10u);
}

TEST(RunFailures, KilledLauncherLeavesNoOrphans) {
  TempDir dir("sigkill");
  writeFile(dir / "c.case", oscillatorCase("SERIAL", 1e-3, 1000.0));
  BackgroundRun run(dir, "", 59);
  ASSERT_TRUE(run.stepping()) << readFile(dir / "run.log");
  const auto pids = manifestPids(run.out / "manifest.json");
  ASSERT_EQ(pids.size(), 2u);
  run.process.signal(SIGKILL);
  ASSERT_TRUE(run.process.waitFor(5s));
  // The children were started with PR_SET_PDEATHSIG: they get SIGTERM when the launcher dies.
  for (const auto& [name, pid] : pids) EXPECT_TRUE(eventually([&] { return !processAlive(pid); }, 10s)) << name;
}

}  // namespace
}  // namespace swashplate::testing
