// Sleeps in one DDS WaitSet on every reader a loop consumes, draining all of them on each wake,
// until the caller's condition holds or a deadline passes.
#pragma once

#include "hub/transport/waitset.hpp"

#include <chrono>
#include <functional>
#include <vector>

namespace swashplate::runtime {

using Clock = std::chrono::steady_clock;

class Waiter {
 public:
  explicit Waiter(const transport::DomainParticipant& participant) : waitset_(participant) {}

  // `drain` takes everything `condition` signals (a reader's read condition).
  void watch(dds_entity_t condition, std::function<void()> drain) {
    waitset_.attach(condition, static_cast<dds_attach_t>(drains_.size()));
    drains_.push_back(std::move(drain));
  }
  // A guard condition that wakes the loop (signals, child exits); its handler runs on each wake.
  void watchGuard(const transport::GuardCondition& guard, std::function<void()> on_wake) {
    guard_ = &guard;
    guard_index_ = drains_.size();
    waitset_.attach(guard.handle(), static_cast<dds_attach_t>(drains_.size()));
    drains_.push_back(std::move(on_wake));
  }

  void drainAll() {
    if (guard_ && guard_->triggered()) guard_->clear();
    for (auto& d : drains_) d();
  }

  // Returns true once done() holds, false when the deadline passes first.
  // `poll` bounds each sleep, for conditions that no sample signals (matching, liveliness).
  bool waitUntil(const std::function<bool()>& done, Clock::time_point deadline,
                 Clock::duration poll = std::chrono::milliseconds(250)) {
    drainAll();
    for (;;) {
      if (done()) return true;
      const auto now = Clock::now();
      if (now >= deadline) return false;
      // Bounded sleep: conditions may also depend on time (liveliness) rather than on samples.
      const auto woke = waitset_.wait(std::min<Clock::duration>(deadline - now, poll));
      if (woke.empty()) {
        drainAll();  // timed out: look at everything once more
        continue;
      }
      // Only what triggered: a take on an idle reader still costs a lock and a cache scan.
      for (const dds_attach_t token : woke) {
        const auto i = static_cast<std::size_t>(token);
        if (guard_ && i == guard_index_ && guard_->triggered()) guard_->clear();
        drains_[i]();
      }
    }
  }

 private:
  transport::WaitSet waitset_;
  const transport::GuardCondition* guard_ = nullptr;
  std::size_t guard_index_ = 0;
  std::vector<std::function<void()>> drains_;
};

}  // namespace swashplate::runtime
