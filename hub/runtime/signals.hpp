// Process signals delivered to a thread instead of an async handler, so shutdown and child exits
// wake the DDS WaitSets that the main loop sleeps in.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace swashplate::runtime {

class SignalWatcher {
 public:
  // Blocks SIGINT, SIGTERM, SIGHUP and SIGCHLD in the calling thread. Call first in main(), before
  // any thread exists (DDS starts threads), so every thread inherits the mask and only the
  // watcher's sigwait sees them.
  static void blockSignals();

  SignalWatcher();
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  // Called from the watcher thread for every signal received.
  void onSignal(std::function<void(int)> callback);
  // Drops every callback: call before what they reference goes away.
  void clearCallbacks();
  // After a stop signal, end the process with 128 + signal if it has not exited within `grace`:
  // a server whose solver hangs must still go when its launcher tells it to.
  void exitAfterStop(std::chrono::milliseconds grace) { exit_grace_ms_.store(grace.count()); }

  bool stopRequested() const noexcept { return stop_signal_.load() != 0; }
  int stopSignal() const noexcept { return stop_signal_.load(); }
  // Number of SIGCHLD seen: the launcher reaps when it changes.
  unsigned childEvents() const noexcept { return child_events_.load(); }

 private:
  void loop();

  std::atomic<int> stop_signal_{0};
  std::atomic<std::chrono::milliseconds::rep> exit_grace_ms_{0};
  std::atomic<unsigned> child_events_{0};
  std::mutex mutex_;
  std::vector<std::function<void(int)>> callbacks_;
  std::thread thread_;
};

}  // namespace swashplate::runtime
