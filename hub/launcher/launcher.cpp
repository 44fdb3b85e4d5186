#include "hub/launcher/launcher.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <csignal>

namespace swashplate::launcher {

void Launcher::start(const std::vector<ServerLaunch>& servers) {
  children_.reserve(servers.size());
  for (const auto& s : servers) {
    children_.emplace_back(s.name, s.argv);
    spdlog::debug("started {} (pid {})", s.name, children_.back().pid());
  }
}

std::optional<std::string> Launcher::check() {
  const unsigned events = signals_.childEvents();
  if (events == seen_child_events_) return std::nullopt;
  seen_child_events_ = events;
  for (auto& child : children_) {
    if (child.running() && child.reap() && !finishing_)
      return fmt::format("participant '{}' (pid {}) {}", child.name(), child.pid(), describeStatus(*child.status()));
  }
  return std::nullopt;
}

void Launcher::stopAll(std::chrono::milliseconds grace) {
  const auto wait_all = [this](std::chrono::milliseconds t) {
    const auto deadline = std::chrono::steady_clock::now() + t;
    for (auto& c : children_) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      c.waitFor(std::max(left, std::chrono::milliseconds(0)));
    }
  };
  wait_all(grace);
  for (auto& c : children_)
    if (c.running()) c.signal(SIGTERM);
  wait_all(std::chrono::seconds(3));
  for (auto& c : children_)
    if (c.running()) {
      spdlog::warn("{} (pid {}) ignored SIGTERM; killing it", c.name(), c.pid());
      c.signal(SIGKILL);
    }
  wait_all(std::chrono::seconds(3));
}

}  // namespace swashplate::launcher
