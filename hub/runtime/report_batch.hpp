// Batched step reports (docs/PROTOCOL.md, "Step windows"). A server running a window of steps
// holds the OK report of each step and writes them as one StepReport sample (tag.step, then
// later_wall_times and done_at for the steps after it) when the window ends, before any other
// report (a failure, FINISH), or at the latest `max_hold` after the first held one: a flusher
// thread writes them then even while the server computes or waits, so the orchestrator's step
// deadline and progress never depend on the window. Every report and message saved is a DDS
// write, a delivery and a wake-up less per step (docs/PERFORMANCE.md, session 5).
#pragma once

#include "hub/protocol/messages.hpp"

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace swashplate::runtime {

class ReportBatch {
 public:
  using Write = std::function<void(const protocol::StepReport&)>;
  using Clock = std::chrono::steady_clock;

  ReportBatch(Write write, Clock::duration max_hold)
      : write_(std::move(write)), max_hold_(max_hold), thread_([this] { loop(); }) {}
  ReportBatch(const ReportBatch&) = delete;
  ReportBatch& operator=(const ReportBatch&) = delete;
  ~ReportBatch() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  // Holds the OK report of one step: `report` with its wall_time, `done_ns` when the step was done
  // (DDS clock). A report that does not continue the held ones (another command, a gap) first
  // writes those.
  void hold(const protocol::StepReport& report, int64_t done_ns) {
    std::unique_lock lock(mutex_);
    if (held_ && (held_->tag.seq != report.tag.seq || held_->participant != report.participant ||
                  held_->tag.step + static_cast<int32_t>(held_->later_wall_times.size()) + 1 != report.tag.step))
      writeLocked();
    if (held_) {
      held_->later_wall_times.push_back(report.wall_time);
      held_->done_at.push_back(done_ns);
      return;
    }
    held_ = report;
    held_->later_wall_times.clear();
    held_->done_at.assign(1, done_ns);
    since_ = Clock::now();
    // The flusher sleeps without a deadline only when nothing was held; a timed sleep for an
    // earlier batch wakes it before this one is due anyway.
    if (idle_) {
      lock.unlock();
      wake_.notify_one();
    }
  }

  // Writes what is held, now (a window ended, or another report must come after these).
  void flush() {
    std::lock_guard lock(mutex_);
    writeLocked();
  }

  // Steps held and not yet written (tests).
  std::size_t held() const {
    std::lock_guard lock(mutex_);
    return held_ ? held_->later_wall_times.size() + 1 : 0;
  }

 private:
  void writeLocked() {
    if (!held_) return;
    // Cleared first: a writer that throws (a DDS error) must not leave the batch to be sent twice.
    const protocol::StepReport batch = std::move(*held_);
    held_.reset();
    write_(batch);
  }

  void loop() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
      if (!held_) {
        idle_ = true;
        wake_.wait(lock, [this] { return stop_ || held_.has_value(); });
        idle_ = false;
        continue;
      }
      const auto due = since_ + max_hold_;
      if (Clock::now() >= due) {
        try {
          writeLocked();
        } catch (...) {
          // The next report (or the run's end) surfaces a broken writer on the main thread.
        }
        continue;
      }
      wake_.wait_until(lock, due);
    }
  }

  Write write_;
  const Clock::duration max_hold_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<protocol::StepReport> held_;
  Clock::time_point since_{};
  bool idle_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: it starts in the constructor and uses every member above
};

}  // namespace swashplate::runtime
