// Holds tagged samples until their consumer asks for the exact tag it needs.
// DDS does not order samples across topics, and an iteration or a restore can resend a step, so a
// consumer never takes "the latest" sample: it asks for (key, epoch, step, iteration).
#pragma once

#include "hub/protocol/messages.hpp"

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace swashplate::protocol {

template <class Value>
class TaggedInbox {
 public:
  // Keeps the sample unless its epoch is fenced off or its step was already consumed.
  // A second sample with the same key and tag replaces the first (a resend is identical).
  void put(const std::string& key, const Tag& tag, Value value) {
    const TagKey k = keyOf(tag);
    if (k.epoch < epoch_ || (k.epoch == epoch_ && k.step < floor_step_)) {
      ++dropped_;
      return;
    }
    samples_[{key, k}] = std::move(value);
  }

  bool has(const std::string& key, const TagKey& tag) const { return samples_.count({key, tag}) != 0; }

  std::optional<Value> take(const std::string& key, const TagKey& tag) {
    auto it = samples_.find({key, tag});
    if (it == samples_.end()) return std::nullopt;
    Value v = std::move(it->second);
    samples_.erase(it);
    return v;
  }

  // Raises the epoch: everything older is dropped now and on arrival. Step numbers of the new
  // epoch start over (a restore goes back in time), so the consumed-step floor resets.
  void fence(uint32_t epoch) {
    if (epoch > epoch_) floor_step_ = std::numeric_limits<int32_t>::min();
    epoch_ = epoch;
    prune();
  }
  // Steps below `step` of the current epoch will not be asked for again.
  void consumedBefore(int32_t step) {
    floor_step_ = step;
    prune();
  }

  std::size_t size() const { return samples_.size(); }
  std::size_t dropped() const { return dropped_; }

 private:
  void prune() {
    for (auto it = samples_.begin(); it != samples_.end();) {
      const TagKey& k = it->first.second;
      if (k.epoch < epoch_ || (k.epoch == epoch_ && k.step < floor_step_)) {
        it = samples_.erase(it);
        ++dropped_;
      } else {
        ++it;
      }
    }
  }

  std::map<std::pair<std::string, TagKey>, Value> samples_;
  uint32_t epoch_ = 0;
  int32_t floor_step_ = std::numeric_limits<int32_t>::min();
  std::size_t dropped_ = 0;
};

}  // namespace swashplate::protocol
