// The orchestrator's side of `swashplate ctl` (docs/PROTOCOL.md, "Run control"): it takes
// RunControl requests from DDS, applies them only at a step boundary (before ADVANCE n is sent,
// when time level n is the last accepted one), answers each by id in the RunStatus it publishes,
// and records every request with its step in events.csv, so that a replay can apply them at the
// same step.
//
// What it does: pause (no command is sent until resume; the orchestrator still watches signals,
// lost participants and failed reports), resume (the caller shifts its pacing schedule by the
// time spent paused, so no burst of catch-up steps follows), stop (the run ends cleanly at the
// boundary). What it does not: swap. There is one active aero server per surface and no blending
// or standby catch-up (DESIGN.md section 5), so a swap is refused by name.
#pragma once

#include "hub/protocol/run_control.hpp"
#include "hub/runtime/waiter.hpp"

#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace swashplate::orchestrator {

// What run control needs to know of the run it controls.
struct RunIdentity {
  std::string run;  // the case's name
  uint32_t epoch = 0;
  int32_t steps = 0;  // the last time level of the run
  double start_time = 0.0, dt = 0.0, end_time = 0.0;
  std::filesystem::path output_dir;
  std::vector<std::string> aero_servers;  // every aero server of the run
  std::map<std::string, std::string> active_aero;  // surface -> its active aero server
};

// What the orchestrator lets run control do while it holds a boundary.
struct BoundaryHooks {
  std::function<void()> check;  // throws to end the run (a signal, a lost participant, a failure)
  std::function<void()> flush;  // writes the output rows still pending, so the files are complete
  std::function<std::vector<protocol::ParticipantStatus>()> participants;  // last report of each
};

struct Boundary {
  bool stop = false;                   // a ctl stop was accepted: send no further ADVANCE
  runtime::Clock::duration paused{};   // wall time spent paused at this boundary
};

class RunControl {
 public:
  RunControl(const transport::DomainParticipant& participant, runtime::Waiter& waiter, RunIdentity identity);
  ~RunControl();
  RunControl(const RunControl&) = delete;
  RunControl& operator=(const RunControl&) = delete;

  // The hook of the stepping loop, at the boundary before ADVANCE `step` (the last accepted time
  // level is `step`). Applies the requests that arrived, holds the boundary while paused, and
  // publishes the status now and then (at most every 0.5 s while stepping). Cheap when nothing
  // arrived: a clock read and a comparison.
  Boundary atBoundary(int32_t step, const BoundaryHooks& hooks);

  // Publishes a state outside the stepping loop (starting, finished, failed) with what it means.
  void publishState(protocol::RunState state, int32_t step, const std::string& detail,
                    const std::vector<protocol::ParticipantStatus>& participants = {});

  // When a stop was accepted: who asked and at which step, e.g.
  // "stopped by ctl@host:123 (request ctl@host:123#1) at step 250".
  const std::optional<std::string>& stopped() const noexcept { return stopped_; }

 private:
  void take();
  bool applyPending(int32_t step, const BoundaryHooks& hooks);  // true when anything was pending
  void apply(const protocol::RunRequest& request, int32_t step, const BoundaryHooks& hooks);
  void reply(const protocol::RunRequest& request, bool accepted, std::string reason, int32_t step);
  void publish(const std::vector<protocol::ParticipantStatus>& participants);
  std::string swapRefusal(const std::string& target) const;
  double timeOf(int32_t step) const { return identity_.start_time + static_cast<double>(step) * identity_.dt; }

  runtime::Waiter& waiter_;
  RunIdentity identity_;
  transport::Topic<swashplate_RunControl> request_topic_;
  transport::Topic<swashplate_RunStatus> status_topic_;
  transport::Reader<swashplate_RunControl> requests_;
  transport::Writer<swashplate_RunStatus> status_writer_;
  std::deque<protocol::RunRequest> inbox_;
  protocol::RunStatus status_;
  struct Closer {
    void operator()(std::FILE* f) const noexcept { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> events_;  // events.csv, opened at the first request
  bool paused_ = false;
  std::optional<std::string> stopped_;
  std::string paused_by_;
  // Steps per second over the time spent running (pauses excluded), from the first boundary.
  std::optional<runtime::Clock::time_point> first_boundary_;
  runtime::Clock::duration paused_total_{};
  std::optional<runtime::Clock::time_point> paused_since_;
  runtime::Clock::time_point last_publish_{};
};

}  // namespace swashplate::orchestrator
