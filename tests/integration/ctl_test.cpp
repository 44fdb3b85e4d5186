// `swashplate ctl` against real runs on loopback (DDS domains 10-12): status, pause, resume,
// swap (refused), stop (exit 3, outputs complete to the stop step), no run, and several runs on
// one domain. Each run is paced, so it is still running while ctl talks to it.
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <thread>

namespace swashplate::testing {
namespace {

using namespace std::chrono_literals;

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

CommandResult ctl(const std::string& action, int domain, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"ctl", action, "--domain", std::to_string(domain), "--timeout", "10"};
  args.insert(args.end(), extra.begin(), extra.end());
  return runSwashplate(args, 30s);
}

// The step a reply or a status names: "accepted at step N" or "step:     N of".
int stepIn(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern + R"(\s*(\d+))"))) return -1;
  return std::stoi(m[1].str());
}

// A long run at 200 steps per wall-clock second (period 5 ms), overruns never fatal.
std::string pacedOscillator() {
  std::string text = oscillatorCase("SERIAL", 1e-3, 1000.0);
  const std::string at = "startup_timeout: 20";
  text.replace(text.find(at), at.size(), at + " pacing { factor: 0.2 fatal_overruns: 0 }");
  return text;
}

struct PacedRun {
  PacedRun(const TempDir& dir, const std::string& case_text, int domain)
      : out(dir / "out"),
        log(dir / "run.log"),
        process((writeFile(dir / "c.case", case_text),
                 startSwashplate("run", {"run", (dir / "c.case").string(), "--output", out.string(), "--domain",
                                         std::to_string(domain), "-q"},
                                 log))) {}
  bool stepping() const {
    return eventually(
        [&] { return std::filesystem::exists(out / "coupling_log.csv") && readCsv(out / "coupling_log.csv").rows.size() > 20; },
        30s);
  }
  std::filesystem::path out, log;
  launcher::ChildProcess process;
};

TEST(Ctl, StatusPauseResumeSwapStopOnARunningRun) {
  TempDir dir("ctl");
  constexpr int kDomain = 10;
  PacedRun run(dir, pacedOscillator(), kDomain);
  ASSERT_TRUE(run.stepping()) << readFile(run.log);

  // RunStatus is refreshed every 0.5 s while stepping (docs/PROTOCOL.md), so the step it names
  // lags by up to that much: wait for one that names a step past the first.
  CommandResult status;
  ASSERT_TRUE(eventually(
      [&] {
        status = ctl("status", kDomain);
        return status.exit_code != 0 || stepIn(status.output, "step:") > 0;
      },
      10s))
      << status.output;
  ASSERT_EQ(status.exit_code, 0) << status.output;
  EXPECT_TRUE(contains(status.output, "run split_oscillator")) << status.output;
  EXPECT_TRUE(contains(status.output, "state:    RUNNING")) << status.output;
  EXPECT_GT(stepIn(status.output, "step:"), 0) << status.output;
  EXPECT_TRUE(contains(status.output, "mass1")) << status.output;
  EXPECT_TRUE(contains(status.output, "mass2")) << status.output;
  EXPECT_TRUE(contains(status.output, "steps/s")) << status.output;

  const auto pause = ctl("pause", kDomain);
  ASSERT_EQ(pause.exit_code, 0) << pause.output;
  const int paused_at = stepIn(pause.output, "accepted at step");
  ASSERT_GT(paused_at, 0) << pause.output;
  const auto paused_since = std::chrono::steady_clock::now();
  // While paused no step is taken: the status and the files stay at the paused step.
  const auto paused1 = ctl("status", kDomain);
  EXPECT_TRUE(contains(paused1.output, "state:    PAUSED")) << paused1.output;
  EXPECT_EQ(stepIn(paused1.output, "step:"), paused_at) << paused1.output;
  const auto again = ctl("pause", kDomain);
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_TRUE(contains(again.output, "already paused at step " + std::to_string(paused_at))) << again.output;
  std::this_thread::sleep_until(paused_since + 1500ms);
  const auto paused2 = ctl("status", kDomain);
  EXPECT_EQ(stepIn(paused2.output, "step:"), paused_at) << paused2.output;
  const Csv log_paused = readCsv(run.out / "coupling_log.csv");
  ASSERT_FALSE(log_paused.rows.empty());
  EXPECT_EQ(log_paused.rows.back()[0], paused_at) << "the coupling log is flushed up to the paused step";
  const double paused_for = std::chrono::duration<double>(std::chrono::steady_clock::now() - paused_since).count();

  const auto resume = ctl("resume", kDomain);
  ASSERT_EQ(resume.exit_code, 0) << resume.output;
  EXPECT_EQ(stepIn(resume.output, "accepted at step"), paused_at) << resume.output;
  ASSERT_TRUE(eventually([&] { return stepIn(ctl("status", kDomain).output, "step:") > paused_at + 10; }, 20s));
  const auto not_paused = ctl("resume", kDomain);
  EXPECT_EQ(not_paused.exit_code, 1) << not_paused.output;
  EXPECT_TRUE(contains(not_paused.output, "is not paused")) << not_paused.output;

  const auto swap = ctl("swap", kDomain);
  EXPECT_EQ(swap.exit_code, 1) << swap.output;
  EXPECT_TRUE(contains(swap.output, "swap: run 'split_oscillator' has no standby aero server")) << swap.output;

  const auto stop = ctl("stop", kDomain);
  ASSERT_EQ(stop.exit_code, 0) << stop.output;
  const int stopped_at = stepIn(stop.output, "accepted at step");
  ASSERT_GT(stopped_at, paused_at) << stop.output;
  ASSERT_TRUE(run.process.waitFor(20s)) << readFile(run.log);
  EXPECT_EQ(WEXITSTATUS(*run.process.status()), 3) << readFile(run.log);

  // Outputs flushed: every time level up to the stop step, and not one more.
  const Csv histories = readCsv(run.out / "histories.csv");
  ASSERT_EQ(histories.rows.size(), static_cast<std::size_t>(stopped_at) + 1);
  EXPECT_EQ(histories.rows.back()[histories.column("step")], stopped_at);
  const Csv coupling = readCsv(run.out / "coupling_log.csv");
  ASSERT_EQ(coupling.rows.size(), static_cast<std::size_t>(stopped_at) + 1);
  // The pause moved the pacing schedule: the first step after it was released on its shifted
  // time, not `paused_for` late as an absolute schedule would have (a behavioural check: the
  // margin is the whole pause, over a second, against a jitter of milliseconds).
  const double jitter_after = coupling.rows.at(static_cast<std::size_t>(paused_at) + 1)[coupling.column("release_jitter")];
  EXPECT_LT(jitter_after, paused_for / 2) << "a burst of catch-up steps after resume";

  const std::string summary = readFile(run.out / "summary.txt");
  EXPECT_TRUE(contains(summary, "status: stopped")) << summary;
  EXPECT_TRUE(contains(summary, "at step " + std::to_string(stopped_at))) << summary;
  EXPECT_TRUE(contains(readFile(run.out / "manifest.json"), "\"status\": \"stopped\""));
  EXPECT_TRUE(contains(readFile(run.log), "stopped by ctl@")) << readFile(run.log);
  // Every request, with the step it was applied at.
  const std::string events = readFile(run.out / "events.csv");
  const std::string p = std::to_string(paused_at), s = std::to_string(stopped_at);
  for (const std::string& row : std::vector<std::string>{p + ",.*,pause,accepted", p + ",.*,pause,refused", p + ",.*,resume,accepted",
                                 ".*,resume,refused", ".*,swap,refused", s + ",.*,stop,accepted"})
    EXPECT_TRUE(std::regex_search(events, std::regex("(^|\n)" + row))) << row << "\n" << events;

  // The run is gone: a clear error.
  const auto none = runSwashplate({"ctl", "status", "--domain", std::to_string(kDomain), "--timeout", "1"});
  EXPECT_EQ(none.exit_code, 3) << none.output;
  EXPECT_TRUE(contains(none.output, "no run found on DDS domain 10")) << none.output;
}

TEST(Ctl, SeveralRunsOnOneDomainNeedRun) {
  TempDir dir_a("ctl-a"), dir_b("ctl-b");
  constexpr int kDomain = 11;
  // Disjoint participant names, so the two runs can share the domain (docs/PROTOCOL.md).
  std::string null_text = nullCase(1, 1000.0, "", "pacing { factor: 0.2 fatal_overruns: 0 }");
  PacedRun a(dir_a, pacedOscillator(), kDomain);
  PacedRun b(dir_b, null_text, kDomain);
  ASSERT_TRUE(a.stepping()) << readFile(a.log);
  ASSERT_TRUE(b.stepping()) << readFile(b.log);
  const auto ambiguous = ctl("stop", kDomain);
  EXPECT_EQ(ambiguous.exit_code, 2) << ambiguous.output;
  EXPECT_TRUE(contains(ambiguous.output, "choose one with --run NAME")) << ambiguous.output;
  EXPECT_TRUE(contains(ambiguous.output, "'split_oscillator'")) << ambiguous.output;
  EXPECT_TRUE(contains(ambiguous.output, "'null_run'")) << ambiguous.output;
  const auto unknown = ctl("status", kDomain, {"--run", "nope"});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_TRUE(contains(unknown.output, "no run named 'nope'")) << unknown.output;
  const auto status = ctl("status", kDomain, {"--run", "null_run"});
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_TRUE(contains(status.output, "run null_run")) << status.output;
  // A paused run stops from its pause; the other run goes on meanwhile.
  const auto pause = ctl("pause", kDomain, {"--run", "null_run"});
  ASSERT_EQ(pause.exit_code, 0) << pause.output;
  const int paused_at = stepIn(pause.output, "accepted at step");
  for (auto* r : {&b, &a}) {
    const auto stop = ctl("stop", kDomain, {"--run", r == &a ? "split_oscillator" : "null_run"});
    EXPECT_EQ(stop.exit_code, 0) << stop.output;
    if (r == &b) {
      EXPECT_EQ(stepIn(stop.output, "accepted at step"), paused_at) << stop.output;
    }
    ASSERT_TRUE(r->process.waitFor(20s)) << readFile(r->log);
    EXPECT_EQ(WEXITSTATUS(*r->process.status()), 3) << readFile(r->log);
  }
  EXPECT_EQ(readCsv(b.out / "histories.csv").rows.size(), static_cast<std::size_t>(paused_at) + 1);
}

}  // namespace
}  // namespace swashplate::testing
