// `swashplate run`: starts the servers a case needs as child processes on this host, watches
// them, and stops them all when the run ends, fails or is interrupted.
#pragma once

#include "hub/launcher/child_process.hpp"
#include "hub/orchestrator/orchestrator.hpp"

#include <chrono>
#include <string>
#include <vector>

namespace swashplate::launcher {

struct ServerLaunch {
  std::string name;
  std::vector<std::string> argv;
};

class Launcher final : public orchestrator::RunMonitor {
 public:
  explicit Launcher(runtime::SignalWatcher& signals) : signals_(signals) {}
  ~Launcher() override { stopAll(std::chrono::seconds(0)); }

  void start(const std::vector<ServerLaunch>& servers);

  // A child that exits before the run is over ends the run (its exit arrives as SIGCHLD).
  std::optional<std::string> check() override;
  void finishing() override { finishing_ = true; }

  // Waits `grace` for children to exit by themselves (they do after FINISH), then SIGTERM, then
  // SIGKILL, and reaps them all.
  void stopAll(std::chrono::milliseconds grace);

  const std::vector<ChildProcess>& children() const noexcept { return children_; }

 private:
  runtime::SignalWatcher& signals_;
  std::vector<ChildProcess> children_;
  unsigned seen_child_events_ = 0;
  bool finishing_ = false;
};

}  // namespace swashplate::launcher
