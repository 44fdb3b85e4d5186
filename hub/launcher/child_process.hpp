// A child process started by `swashplate run`: fork/exec, death signal tied to the parent, and
// non-blocking reaping. Also used by the integration tests to start real servers.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace swashplate::launcher {

class ChildProcess {
 public:
  // Starts argv[0] with argv. The child gets SIGTERM if this process dies (PR_SET_PDEATHSIG),
  // so a killed launcher leaves no orphans.
  explicit ChildProcess(std::string name, const std::vector<std::string>& argv);
  ChildProcess(ChildProcess&&) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ~ChildProcess();  // SIGKILLs and reaps a child still running

  const std::string& name() const noexcept { return name_; }
  pid_t pid() const noexcept { return pid_; }
  bool running() const noexcept { return !status_.has_value(); }
  // Wait status once it has exited (see describeStatus).
  std::optional<int> status() const noexcept { return status_; }

  // Non-blocking: true when the child has exited (now or before).
  bool reap();
  // Blocks up to `timeout`; true when it has exited.
  bool waitFor(std::chrono::milliseconds timeout);
  void signal(int sig) const;

 private:
  std::string name_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// "exited with code 3", "was killed by signal 9 (Killed)".
std::string describeStatus(int wait_status);

}  // namespace swashplate::launcher
