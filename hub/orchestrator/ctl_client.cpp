#include "hub/orchestrator/ctl_client.hpp"

#include "hub/protocol/run_control.hpp"
#include "hub/runtime/node.hpp"
#include "hub/runtime/waiter.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <map>
#include <optional>

namespace swashplate::orchestrator {

namespace {

using namespace std::chrono_literals;
using protocol::RunAction;
using runtime::Clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

struct SeenRun {
  protocol::RunStatus status;
  dds_guid_t orchestrator{};  // the DDS participant that writes it
  dds_time_t written = 0;     // source timestamp of the last sample, ns
};

using RunKey = std::pair<std::string, uint32_t>;  // run name, epoch

std::optional<RunAction> parseAction(const std::string& a) {
  if (a == "pause") return RunAction::Pause;
  if (a == "resume") return RunAction::Resume;
  if (a == "swap") return RunAction::Swap;
  if (a == "stop") return RunAction::Stop;
  return std::nullopt;
}

std::string describeRun(const SeenRun& r) {
  return fmt::format("'{}' (epoch {}, orchestrator pid {} on {}, {} at step {})", r.status.run, r.status.epoch,
                     r.status.pid, r.status.host, protocol::toString(r.status.state), r.status.step);
}

std::string duration(double s) {
  if (s < 0) return "-";
  if (s < 120) return fmt::format("{:.1f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

void printStatus(const SeenRun& r, uint32_t domain) {
  const auto& s = r.status;
  fmt::print("run {} (epoch {}), orchestrator pid {} on {}, domain {}\n", s.run, s.epoch, s.pid, s.host, domain);
  fmt::print("state:    {}{}\n", protocol::toString(s.state), s.detail.empty() ? "" : "  (" + s.detail + ")");
  if (s.step >= 0) {
    const double percent = s.steps > 0 ? 100.0 * s.step / s.steps : 100.0;
    fmt::print("step:     {} of {} ({:.1f} %), t = {:.6g} s of {:.6g} .. {:.6g} s\n", s.step, s.steps, percent, s.time,
               s.start_time, s.end_time);
  } else {
    fmt::print("step:     none accepted yet (of {}), t = {:.6g} .. {:.6g} s\n", s.steps, s.start_time, s.end_time);
  }
  fmt::print("rate:     {:.0f} steps/s, ETA {}\n", s.steps_per_second, duration(s.eta));
  fmt::print("outputs:  {}\n", s.output_dir);
  fmt::print("updated:  {:.1f} s ago\n", static_cast<double>(dds_time() - r.written) * 1e-9);
  fmt::print("participants:\n");
  std::size_t width = 4;
  for (const auto& p : s.participants) width = std::max(width, p.name.size());
  for (const auto& p : s.participants) {
    const std::string report = p.step < 0 ? std::string("no report yet")
                                          : fmt::format("step {} {} ({:.1f} us)", p.step, p.report, p.wall_time * 1e6);
    fmt::print("  {:<{}}  {:<9}  pid {:<7}  {:<12}  last report: {}\n", p.name, width, p.role, p.pid, p.host, report);
  }
}

class CtlClient {
 public:
  explicit CtlClient(const CtlOptions& o)
      : options_(o),
        participant_(o.domain, o.profile),
        status_topic_(participant_, protocol::topic::kRunStatus),
        status_reader_(participant_, status_topic_, transport::QosProfile::Latched),
        request_topic_(participant_, protocol::topic::kRunControl),
        waiter_(participant_) {
    waiter_.watch(status_reader_.condition(), [this] { drain(); });
    // At once, so that its matching with the orchestrators' readers overlaps finding the run.
    if (o.action != "status") writer_.emplace(participant_, request_topic_, transport::QosProfile::Command);
  }

  int run() {
    const auto action = parseAction(options_.action);
    if (!action && options_.action != "status") {
      fmt::print(stderr, "ctl: unknown action '{}': expected status, pause, resume, swap or stop\n", options_.action);
      return kCtlBadInput;
    }
    const auto target = find();
    if (!target) return last_error_;
    if (!action) {
      printStatus(runs_.at(*target), options_.domain);
      return kCtlAccepted;
    }
    return request(*target, *action);
  }

 private:
  void drain() {
    status_reader_.take(
        [this](const swashplate_RunStatus& sample, const dds_sample_info_t& info) {
          auto status = protocol::decode(sample);
          RunKey key{status.run, status.epoch};
          auto& seen = runs_[key];
          if (const auto guid = status_reader_.writerParticipant(info.publication_handle)) seen.orchestrator = *guid;
          seen.status = std::move(status);
          seen.written = info.source_timestamp;
        },
        // The orchestrator is gone (its process ended) or it disposed its status.
        [this](const swashplate_RunStatus& sample, const dds_sample_info_t& info) {
          if (info.instance_state == DDS_IST_ALIVE) return;
          runs_.erase(RunKey{sample.run ? sample.run : "", sample.epoch});
        });
  }

  // The one run the request is for, or nothing (last_error_ says why).
  std::optional<RunKey> find() {
    // Transient-local: once the orchestrator is discovered its current status arrives at once;
    // a little more time lets other runs on the domain show up too.
    const auto discovery = seconds(std::min(options_.timeout, 3.0));
    waiter_.waitUntil([&] { return !runs_.empty(); }, Clock::now() + discovery, 50ms);
    if (!runs_.empty()) waiter_.waitUntil([] { return false; }, Clock::now() + 300ms, 50ms);
    if (runs_.empty()) {
      fmt::print(stderr, "ctl: no run found on DDS domain {} (profile {}) within {:.1f} s: is `swashplate run` running "
                         "there? (pass --domain N)\n",
                 options_.domain, options_.profile, std::chrono::duration<double>(discovery).count());
      last_error_ = kCtlNoRun;
      return std::nullopt;
    }
    std::vector<RunKey> candidates;
    for (const auto& [key, seen] : runs_)
      if (options_.run.empty() || key.first == options_.run) candidates.push_back(key);
    const auto list = [&] {
      std::string text;
      for (const auto& [key, seen] : runs_) text += "\n  " + describeRun(seen);
      return text;
    };
    if (candidates.empty()) {
      fmt::print(stderr, "ctl: no run named '{}' on DDS domain {}; runs there:{}\n", options_.run, options_.domain, list());
      last_error_ = kCtlBadInput;
      return std::nullopt;
    }
    if (candidates.size() > 1) {
      fmt::print(stderr, "ctl: {} runs{} on DDS domain {}: {}{}\n", candidates.size(),
                 options_.run.empty() ? "" : fmt::format(" named '{}'", options_.run), options_.domain,
                 options_.run.empty() ? "choose one with --run NAME" : "stop one of them (the same name twice is ambiguous)",
                 list());
      last_error_ = kCtlBadInput;
      return std::nullopt;
    }
    return candidates.front();
  }

  int request(const RunKey& key, RunAction action) {
    const auto deadline = Clock::now() + seconds(options_.timeout);
    const auto& writer = *writer_;
    // Requests are volatile: only a matched reader gets them.
    const dds_guid_t orchestrator = runs_.at(key).orchestrator;
    if (!waiter_.waitUntil([&] { return transport::coversAll(writer.matchedParticipants(), {orchestrator}); }, deadline,
                           10ms)) {
      fmt::print(stderr, "ctl: the orchestrator of run {} did not match the request writer within {:.1f} s\n",
                 describeRun(runs_.at(key)), options_.timeout);
      return kCtlTimeout;
    }
    const std::string requester = fmt::format("ctl@{}:{}", runtime::hostName(), getpid());
    const protocol::RunRequest req{requester + "#1", requester, key.first, key.second, action, options_.argument};
    protocol::publish(writer, req);
    std::optional<protocol::ControlReply> answer;
    bool gone = false;
    waiter_.waitUntil(
        [&] {
          const auto it = runs_.find(key);
          if (it == runs_.end()) {
            gone = true;
            return true;
          }
          for (const auto& r : it->second.status.replies)
            if (r.request_id == req.request_id) answer = r;
          return answer.has_value();
        },
        deadline, 100ms);
    const char* name = protocol::toString(action);
    if (answer) {
      if (answer->accepted) {
        fmt::print("{} run '{}': accepted at step {}: {}\n", name, key.first, answer->step, answer->reason);
        return kCtlAccepted;
      }
      fmt::print(stderr, "{} run '{}': refused at step {}: {}\n", name, key.first, answer->step, answer->reason);
      return kCtlRefused;
    }
    if (gone) {
      fmt::print(stderr, "{} run '{}': the run ended (its orchestrator is gone) before it answered\n", name, key.first);
      return kCtlNoRun;
    }
    const auto& seen = runs_.at(key);
    fmt::print(stderr, "{} run '{}': no reply within {:.1f} s (the run is {} at step {}; a request is applied at the "
                       "next step boundary, so a long step delays it: raise --timeout)\n",
               name, key.first, options_.timeout, protocol::toString(seen.status.state), seen.status.step);
    return kCtlTimeout;
  }

  const CtlOptions& options_;
  transport::DomainParticipant participant_;
  transport::Topic<swashplate_RunStatus> status_topic_;
  transport::Reader<swashplate_RunStatus> status_reader_;
  transport::Topic<swashplate_RunControl> request_topic_;
  std::optional<transport::Writer<swashplate_RunControl>> writer_;
  runtime::Waiter waiter_;
  std::map<RunKey, SeenRun> runs_;
  int last_error_ = kCtlNoRun;
};

}  // namespace

int runCtl(const CtlOptions& options) {
  // `swashplate` blocks these for its signal thread (hub/runtime/signals.hpp); ctl has none, so
  // Ctrl-C ends it the ordinary way. Before the DDS threads start, so they inherit the mask.
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  try {
    CtlClient client(options);
    return client.run();
  } catch (const std::exception& e) {
    fmt::print(stderr, "ctl: {}\n", e.what());
    return kCtlNoRun;
  }
}

}  // namespace swashplate::orchestrator
