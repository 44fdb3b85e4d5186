// `swashplate ctl status|pause|resume|swap|stop`: finds the running orchestrators on a DDS domain
// by their RunStatus (transient-local, so a late reader sees the current state at once), sends a
// RunControl request to one of them and waits for its reply (docs/PROTOCOL.md, "Run control").
#pragma once

#include <cstdint>
#include <string>

namespace swashplate::orchestrator {

// Exit codes of `swashplate ctl`.
inline constexpr int kCtlAccepted = 0;   // the request was accepted (status: the status was shown)
inline constexpr int kCtlRefused = 1;    // the orchestrator refused it; the reason is printed
inline constexpr int kCtlBadInput = 2;   // unknown action, --run names no run, or several runs and no --run
inline constexpr int kCtlNoRun = 3;      // no run on the domain (or it ended before it answered)
inline constexpr int kCtlTimeout = 4;    // the run did not answer within --timeout

struct CtlOptions {
  std::string action;  // status, pause, resume, swap, stop
  std::string argument;  // swap: the aero server to make active (optional)
  uint32_t domain = 0;
  std::string profile = "loopback";
  std::string run;        // run name (the case's name); required when several runs are on the domain
  double timeout = 10.0;  // s: for the reply; finding the run waits up to min(timeout, 3 s)
};

// Prints the status or the reply to stdout, errors to stderr; returns one of the codes above.
int runCtl(const CtlOptions& options);

}  // namespace swashplate::orchestrator
