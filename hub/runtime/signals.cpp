#include "hub/runtime/signals.hpp"

#include <csignal>
#include <pthread.h>
#include <unistd.h>

namespace swashplate::runtime {

namespace {
sigset_t watchedSet() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGCHLD);
  sigaddset(&set, SIGUSR1);  // used only to wake the watcher for shutdown
  return set;
}
}  // namespace

void SignalWatcher::blockSignals() {
  const sigset_t set = watchedSet();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalWatcher::SignalWatcher() {
  blockSignals();
  thread_ = std::thread([this] { loop(); });
}

SignalWatcher::~SignalWatcher() {
  pthread_kill(thread_.native_handle(), SIGUSR1);
  thread_.join();
}

void SignalWatcher::onSignal(std::function<void(int)> callback) {
  std::lock_guard lock(mutex_);
  callbacks_.push_back(std::move(callback));
}

void SignalWatcher::clearCallbacks() {
  std::lock_guard lock(mutex_);
  callbacks_.clear();
}

void SignalWatcher::loop() {
  const sigset_t set = watchedSet();
  for (;;) {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) continue;
    if (sig == SIGUSR1) return;
    if (sig == SIGCHLD) {
      child_events_.fetch_add(1);
    } else {
      int expected = 0;
      stop_signal_.compare_exchange_strong(expected, sig);
      if (const auto ms = exit_grace_ms_.load(); ms > 0) {
        std::thread([grace = std::chrono::milliseconds(ms), sig] {
          std::this_thread::sleep_for(grace);
          _exit(128 + sig);
        }).detach();
      }
    }
    std::lock_guard lock(mutex_);
    for (auto& cb : callbacks_) cb(sig);
  }
}

}  // namespace swashplate::runtime
