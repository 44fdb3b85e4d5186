#include "hub/orchestrator/run_control.hpp"

#include "hub/runtime/node.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace swashplate::orchestrator {

namespace {

using namespace std::chrono_literals;
using protocol::RunAction;
using protocol::RunState;
using runtime::Clock;

constexpr std::size_t kReplies = 16;        // replies kept in RunStatus
constexpr auto kPublishInterval = 500ms;    // status refresh while stepping
constexpr auto kPausedPoll = 250ms;         // how often a paused run looks at signals and peers

// One CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  return fmt::format("{:%Y-%m-%dT%H:%M:%S}.{:03d}Z", fmt::gmtime(std::chrono::system_clock::to_time_t(now)), ms);
}

}  // namespace

RunControl::RunControl(const transport::DomainParticipant& participant, runtime::Waiter& waiter, RunIdentity identity)
    : waiter_(waiter),
      identity_(std::move(identity)),
      request_topic_(participant, protocol::topic::kRunControl),
      status_topic_(participant, protocol::topic::kRunStatus),
      requests_(participant, request_topic_, transport::QosProfile::Command),
      status_writer_(participant, status_topic_, transport::QosProfile::Latched) {
  waiter_.watch(requests_.condition(), [this] { take(); });
  status_.run = identity_.run;
  status_.epoch = identity_.epoch;
  status_.host = runtime::hostName();
  status_.pid = getpid();
  status_.steps = identity_.steps;
  status_.start_time = identity_.start_time;
  status_.end_time = identity_.end_time;
  status_.output_dir = identity_.output_dir.string();
}

RunControl::~RunControl() = default;

void RunControl::take() {
  requests_.take([this](const swashplate_RunControl& sample, const dds_sample_info_t&) {
    auto request = protocol::decode(sample);
    // Another run on the same domain answers its own requests.
    if (!request.run.empty() && request.run != identity_.run) return;
    if (request.epoch != 0 && request.epoch != identity_.epoch) return;
    inbox_.push_back(std::move(request));
  });
}

Boundary RunControl::atBoundary(int32_t step, const BoundaryHooks& hooks) {
  Boundary result;
  const auto now = Clock::now();
  // The first boundary ends "starting": a change of state, published at once like every other
  // (a `ctl status` right after the first steps must not still read "waiting for the participants").
  const bool started = !first_boundary_;
  if (started) {
    first_boundary_ = now;
    status_.detail.clear();
  }
  status_.step = step;
  status_.time = timeOf(step);
  if (inbox_.empty() && !paused_ && !stopped_) {
    if (started || now - last_publish_ >= kPublishInterval) publish(hooks.participants());
    return result;
  }
  applyPending(step, hooks);
  if (paused_ && !stopped_) {
    publish(hooks.participants());  // the reply to the pause, at once
    const auto paused_at = Clock::now();
    paused_since_ = paused_at;
    // Nothing is sent while paused, so no step deadline runs; the wait still watches signals,
    // lost participants and failed reports (hooks.check throws) and answers requests.
    waiter_.waitUntil(
        [&] {
          hooks.check();
          const bool answered = applyPending(step, hooks);
          if (answered || Clock::now() - last_publish_ >= 1s) publish(hooks.participants());
          return !paused_ || stopped_.has_value();
        },
        Clock::now() + std::chrono::hours(24 * 365), kPausedPoll);
    result.paused = Clock::now() - paused_at;
    paused_total_ += result.paused;
    paused_since_.reset();
  }
  result.stop = stopped_.has_value();
  for (const auto& request : inbox_)  // what came after a stop
    reply(request, false, fmt::format("{}: run '{}' is stopping at step {}", protocol::toString(request.action),
                                      identity_.run, step),
          step);
  inbox_.clear();
  publish(hooks.participants());
  return result;
}

bool RunControl::applyPending(int32_t step, const BoundaryHooks& hooks) {
  const bool any = !inbox_.empty();
  while (!inbox_.empty() && !stopped_) {
    const auto request = std::move(inbox_.front());
    inbox_.pop_front();
    apply(request, step, hooks);
  }
  return any;
}

void RunControl::apply(const protocol::RunRequest& request, int32_t step, const BoundaryHooks& hooks) {
  const std::string& run = identity_.run;
  switch (request.action) {
    case RunAction::Pause:
      if (paused_) {
        reply(request, false, fmt::format("pause: run '{}' is already paused at step {} (by {})", run, step, paused_by_), step);
        return;
      }
      hooks.flush();  // the output files are complete up to the paused step
      paused_ = true;
      paused_by_ = request.requester;
      status_.state = RunState::Paused;
      status_.detail = fmt::format("paused by {} at step {} (t = {:.6g} s)", request.requester, step, timeOf(step));
      reply(request, true, fmt::format("paused at step {} (t = {:.6g} s): no ADVANCE is sent until `ctl resume`", step, timeOf(step)), step);
      return;
    case RunAction::Resume:
      if (!paused_) {
        reply(request, false, fmt::format("resume: run '{}' is not paused ({} at step {})", run,
                                          protocol::toString(status_.state), step),
              step);
        return;
      }
      paused_ = false;
      status_.state = RunState::Running;
      status_.detail = fmt::format("resumed by {} at step {}", request.requester, step);
      reply(request, true, fmt::format("resumed at step {} (t = {:.6g} s)", step, timeOf(step)), step);
      return;
    case RunAction::Swap:
      reply(request, false, swapRefusal(request.argument), step);
      return;
    case RunAction::Stop:
      hooks.flush();
      stopped_ = fmt::format("stopped by {} (request {}) at step {} (t = {:.6g} s)", request.requester,
                             request.request_id, step, timeOf(step));
      paused_ = false;
      status_.state = RunState::Stopping;
      status_.detail = *stopped_;
      reply(request, true, fmt::format("stopping at step {} (t = {:.6g} s): the outputs hold time levels 0..{}; the "
                                       "servers get FINISH and `swashplate run` exits 3",
                                       step, timeOf(step), step),
            step);
      return;
  }
  reply(request, false, fmt::format("unknown action {}", static_cast<int>(request.action)), step);
}

// Swapping aero fidelity needs a standby that follows the accepted kinematics, a catch-up check
// and load blending (DESIGN.md section 5); none of it is built, so every swap is refused and the
// reason says which part is missing for this run.
std::string RunControl::swapRefusal(const std::string& target) const {
  std::vector<std::string> active;
  for (const auto& [surface, aero] : identity_.active_aero) active.push_back(fmt::format("{} on '{}'", aero, surface));
  std::vector<std::string> standby;
  for (const auto& aero : identity_.aero_servers)
    if (std::none_of(identity_.active_aero.begin(), identity_.active_aero.end(),
                     [&](const auto& entry) { return entry.second == aero; }))
      standby.push_back(aero);
  const std::string active_text = active.empty() ? std::string("none") : fmt::format("{}", fmt::join(active, ", "));
  if (!target.empty() && std::find(identity_.aero_servers.begin(), identity_.aero_servers.end(), target) ==
                             identity_.aero_servers.end())
    return fmt::format("swap: run '{}' has no aero server '{}' (aero servers: {})", identity_.run, target,
                       identity_.aero_servers.empty() ? std::string("none")
                                                      : fmt::format("{}", fmt::join(identity_.aero_servers, ", ")));
  if (standby.empty())
    return fmt::format("swap: run '{}' has no standby aero server (active: {}); swapping aero fidelity is not "
                       "supported in this build",
                       identity_.run, active_text);
  return fmt::format("swap: not supported in this build: no standby catch-up or load blending (DESIGN.md section 5); "
                     "run '{}' keeps {} (standby: {})",
                     identity_.run, active_text, fmt::join(standby, ", "));
}

void RunControl::reply(const protocol::RunRequest& request, bool accepted, std::string reason, int32_t step) {
  const char* action = protocol::toString(request.action);
  if (accepted)
    spdlog::info("ctl {} from {} accepted at step {}: {}", action, request.requester, step, reason);
  else
    spdlog::warn("ctl {} from {} refused at step {}: {}", action, request.requester, step, reason);
  if (!events_) {
    std::error_code ec;
    std::filesystem::create_directories(identity_.output_dir, ec);
    const auto path = identity_.output_dir / "events.csv";
    events_.reset(std::fopen(path.c_str(), "w"));
    if (!events_) throw std::runtime_error(fmt::format("cannot write {}", path.string()));
    std::fputs("step,time,wall_clock_utc,action,result,request_id,requester,argument,reason\n", events_.get());
  }
  std::fputs(fmt::format("{},{:.17g},{},{},{},{},{},{},{}\n", step, timeOf(step), utcNow(), action,
                         accepted ? "accepted" : "refused", csvField(request.request_id), csvField(request.requester),
                         csvField(request.argument), csvField(reason))
                 .c_str(),
             events_.get());
  std::fflush(events_.get());
  status_.replies.push_back(protocol::ControlReply{request.request_id, request.action, accepted, std::move(reason), step});
  if (status_.replies.size() > kReplies)
    status_.replies.erase(status_.replies.begin(), status_.replies.end() - static_cast<std::ptrdiff_t>(kReplies));
}

void RunControl::publish(const std::vector<protocol::ParticipantStatus>& participants) {
  status_.participants = participants;  // the orchestrator keeps each one's latest report
  const auto now = Clock::now();
  const bool over = status_.state == RunState::Finished || status_.state == RunState::Failed;
  if (first_boundary_ && status_.step > 0 && !over) {
    const auto pausing = paused_since_ ? now - *paused_since_ : Clock::duration{};
    const double running = std::chrono::duration<double>(now - *first_boundary_ - paused_total_ - pausing).count();
    status_.steps_per_second = running > 0 ? static_cast<double>(status_.step) / running : 0.0;
    status_.eta = status_.steps_per_second > 0 ? static_cast<double>(identity_.steps - status_.step) / status_.steps_per_second
                                               : -1.0;
  }
  protocol::publish(status_writer_, status_);
  last_publish_ = now;
}

void RunControl::publishState(RunState state, int32_t step, const std::string& detail,
                              const std::vector<protocol::ParticipantStatus>& participants) {
  status_.state = state;
  status_.detail = detail;
  if (state == RunState::Finished || state == RunState::Failed) {
    // Requests that came during the last step, or while stopping, get an answer too.
    take();
    for (const auto& request : inbox_)
      reply(request, false, fmt::format("{}: run '{}' ended ({}) before the request could be applied",
                                        protocol::toString(request.action), identity_.run, detail),
            step);
    inbox_.clear();
  }
  if (step >= 0) {
    status_.step = step;
    status_.time = timeOf(step);
  }
  if (state == RunState::Finished || state == RunState::Failed) status_.eta = -1.0;
  publish(participants);
}

}  // namespace swashplate::orchestrator
