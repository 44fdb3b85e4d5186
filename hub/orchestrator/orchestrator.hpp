// The master of a run: publishes the run configuration, waits for the participants, drives the
// coupling scheme step by step, routes loads, records outputs, and stops cleanly on any failure.
// docs/PROTOCOL.md gives the step sequence per scheme.
#pragma once

#include "hub/runtime/signals.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace swashplate::casefile {
class Case;
}

namespace swashplate::orchestrator {

struct Recording;

// Something outside DDS that can end a run, checked whenever the orchestrator wakes: the launcher
// reports a local child's exit here (SIGCHLD), which is faster than a liveliness lease.
class RunMonitor {
 public:
  virtual ~RunMonitor() = default;
  // Why the run must stop now, or nothing.
  virtual std::optional<std::string> check() = 0;
  // The run is over (finished or aborting): children exiting from now on are expected.
  virtual void finishing() = 0;
};

struct OrchestratorOptions {
  std::filesystem::path output_dir;
  uint32_t domain = 0;
  std::string profile = "loopback";
  std::chrono::milliseconds lease{4000};
  bool progress = true;          // print step, simulated time, steps/s and ETA to stderr
  std::string resolved_case;     // text of the resolved case, written to the output folder
  std::string case_hash;
  std::string plant_hash;        // cases::plantHash, written to recording.csv
  // Replay (`swashplate replay`): only the case's controllers run; the orchestrator plays this
  // recording's sensor streams into them and compares their outputs with it bit for bit.
  const Recording* replay = nullptr;
};

// Exit code of a run that `swashplate ctl stop` ended cleanly at a step boundary: distinct from
// a finished run (0), a failure (1), bad input (2) and a signal (128 + signal).
inline constexpr int kExitStoppedByCtl = 3;

// Returns the process exit code: 0 when the run finished, 1 when it was stopped by a failure,
// kExitStoppedByCtl (3) after a `ctl stop`, 128 + signal when interrupted. Outputs written so far are kept in every case. A replay returns
// 0 when the controllers' outputs equal the recording bit for bit, 1 when they differ (or the run
// failed), 2 when the recording does not fit the case's controllers.
int runOrchestrator(const casefile::Case& resolved, const OrchestratorOptions& options, runtime::SignalWatcher& signals,
                    RunMonitor* monitor);

}  // namespace swashplate::orchestrator
