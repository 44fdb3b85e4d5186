#include "hub/orchestrator/orchestrator.hpp"

#include "case.pb.h"
#include "hub/orchestrator/pacing.hpp"
#include "hub/orchestrator/recording.hpp"
#include "hub/orchestrator/run_control.hpp"
#include "hub/orchestrator/run_outputs.hpp"
#include "hub/protocol/codec.hpp"
#include "hub/protocol/inbox.hpp"
#include "hub/runtime/node.hpp"
#include "hub/runtime/trace.hpp"
#include "hub/runtime/waiter.hpp"
#include "swashplate/schema_hash.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <utility>

namespace swashplate::orchestrator {

namespace {

using namespace std::chrono_literals;
using protocol::Action;
using protocol::Status;
using runtime::Clock;

constexpr const char* kName = "orchestrator";

Clock::duration secondsToDuration(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
      continue;
    }
    out += c;
  }
  return out;
}

// A random run epoch in [1, 2^30]: distinct between runs (a collision has odds of 1e-9) and with
// room above it for the epochs a restore raises. It tags samples only; no result depends on it.
uint32_t freshEpoch() {
  std::random_device entropy;
  return std::uniform_int_distribution<uint32_t>(1, 1u << 30)(entropy);
}

// Why a run stops before its end: who, at which step, and what happened.
struct Abort {
  Abort(std::string who, std::string what, int code = 1, std::optional<int32_t> failed_step = std::nullopt)
      : participant(std::move(who)), message(std::move(what)), exit_code(code), step(failed_step) {}
  std::string participant;  // empty when no single participant is to blame
  std::string message;
  int exit_code = 1;
  std::optional<int32_t> step;  // the step that failed, when not the one being collected
};

// Coupling pipeline settings (docs/PROTOCOL.md, "Command lookahead" and "Direct loads routing"),
// read once per process so that `scripts/bench coupling` can A/B them run by run.
//   SWASHPLATE_LOOKAHEAD=N  ADVANCE commands sent ahead of the step being collected (0: none);
//                           a paced run never looks ahead.
//   SWASHPLATE_DIRECT_LOADS=0  the orchestrator relays the active aero loads as coupled loads
//                           (the path swap blending and implicit relaxation will need) instead
//                           of the structure reading them from the aero server directly.
constexpr int kDefaultLookahead = 2;

// SWASHPLATE_WINDOW=W: ADVANCE commands cover windows of W steps, and servers batch their OK
// reports per window (docs/PROTOCOL.md, "Step windows"); 1: one command and one report per step.
// Only with command lookahead and direct loads routing (relayed loads put the orchestrator on
// every step's path, so it needs every report at once).
constexpr int kDefaultWindow = 16;

// A number of steps from the environment variable `name`, in [low, high]; `fallback` when unset.
int stepsSetting(const char* name, int fallback, long low, long high) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*end != '\0' || n < low || n > high)
    throw std::runtime_error(fmt::format("{}='{}': expected a number of steps from {} to {}", name, v, low, high));
  return static_cast<int>(n);
}

int lookaheadSetting() { return stepsSetting("SWASHPLATE_LOOKAHEAD", kDefaultLookahead, 0, 64); }
int windowSetting() { return stepsSetting("SWASHPLATE_WINDOW", kDefaultWindow, 1, 1024); }

bool directLoadsSetting() {
  const char* v = std::getenv("SWASHPLATE_DIRECT_LOADS");
  if (v == nullptr || *v == '\0') return true;
  const std::string s(v);
  if (s != "0" && s != "1") throw std::runtime_error(fmt::format("SWASHPLATE_DIRECT_LOADS='{}': expected 0 or 1", s));
  return s == "1";
}

// A step's answers: (command sequence number, step). A step window's command has one per step.
using AnswerKey = std::pair<uint64_t, int32_t>;

struct PeerState {
  protocol::Announcement announcement;
  dds_instance_handle_t writer = 0;
  std::optional<dds_guid_t> participant;  // its DDS participant: whose readers our writers wait for
  bool alive = true;
};

class Orchestrator {
 public:
  Orchestrator(const casefile::Case& c, const OrchestratorOptions& o, runtime::SignalWatcher& s, RunMonitor* m)
      : case_(c),
        options_(o),
        monitor_(m),
        outputs_(o.output_dir),
        node_(o.domain, o.profile, o.lease, s),
        signals_(node_.signals),
        participant_(node_.participant),
        topics_(node_.topics),
        waiter_(node_.waiter),
        announce_(node_.announce),
        peers_(node_.peers),
        config_writer_(participant_, topics_.run_config, transport::QosProfile::Latched),
        command_writer_(participant_, topics_.step_command, transport::QosProfile::Command),
        report_reader_(participant_, topics_.step_report, transport::QosProfile::Command),
        coupled_writer_(participant_, topics_.coupled_loads, transport::QosProfile::StepData),
        signal_reader_(participant_, topics_.signals, transport::QosProfile::StepData),
        directory_reader_(participant_, topics_.channel_directory, transport::QosProfile::Latched),
        replay_(o.replay) {
    // A replay runs only the controllers; the orchestrator stands in for the plant.
    for (const auto& p : case_.participants())
      if (!replay_ || p.role() == casefile::CONTROL) servers_.push_back(p.name());
    const auto& pacing = case_.coupling().pacing();
    if (pacing.factor() > 0) period_ = case_.time().dt() / pacing.factor();
    // A paced run releases each ADVANCE at its time: nothing is sent ahead.
    lookahead_ = paced() ? 0 : lookaheadSetting();
    for (const auto& surface : case_.surfaces()) {
      if (replay_) break;
      for (const auto& p : case_.participants()) {
        const bool lists = std::find(p.surfaces().begin(), p.surfaces().end(), surface.name()) != p.surfaces().end();
        if (!lists) continue;
        if (p.role() == casefile::STRUCTURE) structure_surfaces_.push_back(surface.name());
        if (p.role() == casefile::AERO && !active_aero_.count(surface.name())) active_aero_[surface.name()] = p.name();
      }
    }
    // The coupled loads equal the active aero server's loads unmodified (no swap blending or
    // implicit relaxation yet), so by default the structure reads them from it directly.
    if (directLoadsSetting()) {
      for (const auto& surface : structure_surfaces_)
        if (const auto it = active_aero_.find(surface); it != active_aero_.end()) loads_from_.emplace_back(surface, it->second);
    } else if (!active_aero_.empty()) {
      loads_reader_.emplace(participant_, topics_.loads, transport::QosProfile::StepData);
      for (const auto& [surface, aero] : active_aero_) {
        loads_keys_.emplace_back(surface + "|" + aero);
        answered_by_loads_.insert(aero);
      }
    }
    // Step windows need the lookahead (a window is sent ahead) and direct routing.
    window_ = (lookahead_ > 0 && !loads_reader_) ? windowSetting() : 1;
    waiter_.watch(peers_.condition(), [this] { drainPeers(); });
    const auto drain_reports = [this] {
      report_reader_.take([this](const swashplate_StepReport& r, const dds_sample_info_t&) {
        auto report = protocol::decode(r);
        if (runtime::traceEnabled()) runtime::trace(kName, ("report:" + report.participant).c_str(), report.tag.step);
        // Reports on steps whose rows are written are not needed any more.
        if (report.tag.epoch != epoch_ || keyOf(report.tag) <= settled_) return;
        // Any failed report stops the run, whichever outstanding command it answers.
        if (report.status != Status::Ok && !report_failure_)
          report_failure_ = ReportFailure{
              Abort{report.participant,
                    fmt::format("{} reported {}: {}", report.participant, protocol::toString(report.status), report.message),
                    1, report.tag.step},
              keyOf(report.tag)};
        // A batched report answers tag.step and the steps after it: one answer per step.
        for (std::size_t i = 0; i <= report.later_wall_times.size(); ++i) {
          protocol::StepReport one{report.participant, report.tag, report.action, report.status, {},
                                   i == 0 ? report.wall_time : report.later_wall_times[i - 1], report.message, {}, {}};
          one.tag.step += static_cast<int32_t>(i);
          if (i < report.done_at.size()) one.done_at.push_back(report.done_at[i]);
          const AnswerKey key = keyOf(one.tag);
          if (key <= settled_) continue;
          last_reports_[one.participant] = one;  // for `ctl status`
          answers_[key][one.participant] = std::move(one);
        }
      });
    };
    report_bit_ = waiter_.watch(report_reader_.condition(), drain_reports);
    // Reports that stop the run: collect() wakes for these at once, for OK ones only when the
    // step's data is in (an OK report alone lets nothing proceed).
    failed_report_bit_ = waiter_.watch(report_reader_.queryCondition([](const void* sample) {
      return static_cast<const swashplate_StepReport*>(sample)->status != swashplate_STATUS_OK;
    }), drain_reports);
    if (loads_reader_)
      waiter_.watch(loads_reader_->condition(), [this] {
        loads_reader_->take([this](const swashplate_SurfaceLoads& l, const dds_sample_info_t&) {
          auto sample = protocol::decode(l);
          runtime::trace(kName, "loads", sample.tag.step);
          const std::string key = sample.surface + "|" + sample.producer;  // before the sample is moved
          const protocol::Tag tag = sample.tag;
          loads_.put(key, tag, std::move(sample));
        });
      });
    waiter_.watch(signal_reader_.condition(), [this] {
      signal_reader_.take([this](const swashplate_Signals& sig, const dds_sample_info_t& info) {
        auto sample = protocol::decode(sig);
        const std::string key = signalKey(sample.producer, sample.kind);  // before the sample is moved
        const protocol::Tag tag = sample.tag;
        if (tag.epoch == epoch_) written_.try_emplace({key, tag.step}, info.source_timestamp);
        signals_in_.put(key, tag, std::move(sample));
      });
    });
    waiter_.watch(directory_reader_.condition(), [this] {
      directory_reader_.take(
          [this](const swashplate_ChannelDirectory& d, const dds_sample_info_t&) {
            auto dir = protocol::decode(d);
            const std::string key = signalKey(dir.producer, dir.kind);
            directories_[key] = std::move(dir);
          },
          // Withdrawn (a standing daemon's earlier run ended) or its producer gone: not this run's.
          [this](const swashplate_ChannelDirectory& d, const dds_sample_info_t& info) {
            if (info.instance_state == DDS_IST_ALIVE || last_accepted_ >= 0) return;
            const auto dir = protocol::decode(d);
            directories_.erase(signalKey(dir.producer, dir.kind));
          });
    });
    loads_.fence(epoch_);
    signals_in_.fence(epoch_);
    if (replay_) setUpPlayer();
    setUpRunControl();
  }

  int run() {
    outputs_.writeFile("case.resolved.txt", options_.resolved_case);
    writeManifest("starting");
    try {
      publishConfig();
      awaitParticipants();
      setUpHistories();
      writeManifest("running");
      initialize();
      const int64_t steps = replay_ ? replay_->lastLevel() : stepCount();
      run_start_ = Clock::now();
      if (paced()) {
        requestFineTimerSlack();
        // t0 a little ahead, so that ADVANCE 0 is a scheduled release like every other step.
        pace_t0_ = Clock::now() + 1ms;
      }
      for (int64_t n = 0; n < steps; ++n) {
        // Run control (`swashplate ctl`): requests apply here, at the boundary before ADVANCE n.
        const Boundary boundary = control_->atBoundary(static_cast<int32_t>(n), boundaryHooks());
        pace_t0_ += boundary.paused;  // the schedule moves with the pause: no catch-up burst
        run_start_ += boundary.paused;
        if (boundary.stop) break;
        advance(static_cast<int32_t>(n), steps);
      }
      flushRecord();
      syncOutputs();
      finish();
      if (control_->stopped()) return stoppedByCtl();
      if (replay_ && mismatches_ > 0) {
        writeManifest("replay differs");
        writeSummary("replay differs", mismatchText());
        spdlog::error("{}", mismatchText());
        return 1;
      }
      writeManifest("finished");
      const std::string identical =
          replay_ ? fmt::format("replay identical: {} time levels of {} controller channels equal recording {} bit for bit",
                                last_accepted_ + 1, compared_channels_, replay_->path.string())
                  : std::string();
      writeSummary(replay_ ? "replay identical" : "finished", identical);
      control_->publishState(protocol::RunState::Finished, static_cast<int32_t>(last_accepted_), "finished",
                             participantStatus());
      if (replay_) spdlog::info("{}", identical);
      if (options_.progress || paced())
        spdlog::info("run finished: {} steps{}; outputs in {}", steps, timingLine(), outputs_.directory().string());
      return 0;
    } catch (const Abort& abort) {
      return stop(abort);
    } catch (const std::exception& e) {
      return stop(Abort{"", e.what(), 1});
    }
  }

 private:
  // ---- discovery and configuration -------------------------------------------------------------

  void drainPeers() {
    peers_.take(
        [this](const swashplate_Participant& p, const dds_sample_info_t& info) {
          auto a = protocol::decode(p);
          spdlog::debug("announcement: {} role {} pid {} on {}", a.name, a.role, a.pid, a.host);
          if (a.name == kName) return;
          auto it = peers_by_name_.find(a.name);
          const auto guid = peers_.writerParticipant(info.publication_handle);
          if (it != peers_by_name_.end() && it->second.alive && it->second.writer != info.publication_handle &&
              !duplicate_) {
            if (it->second.participant) duplicate_participant_ = it->second.participant;  // it gets FINISH too
            duplicate_ = Abort{a.name, fmt::format("two processes announce the participant name '{}': pid {} on {} and "
                                                   "pid {} on {}; names must be unique",
                                                   a.name, it->second.announcement.pid, it->second.announcement.host,
                                                   a.pid, a.host)};
          }
          const std::string name = a.name;  // not a.name below: the right side is evaluated (and moved) first
          peers_by_name_[name] = PeerState{std::move(a), info.publication_handle, guid, true};
        },
        [this](const swashplate_Participant& p, const dds_sample_info_t& info) {
          if (info.instance_state == DDS_IST_ALIVE) return;
          spdlog::debug("participant {} is no longer alive (instance state {})", p.name, static_cast<int>(info.instance_state));
          auto it = peers_by_name_.find(p.name);
          if (it != peers_by_name_.end()) it->second.alive = false;
        });
  }

  // Everything that can end the run while we wait; throws Abort. A failed report on a step after
  // `through` is left to the caller (collect() first takes a step that is complete).
  void checkRun(AnswerKey through = {std::numeric_limits<uint64_t>::max(), std::numeric_limits<int32_t>::max()}) {
    if (signals_.stopRequested())
      throw Abort{"", fmt::format("interrupted by signal {}", signals_.stopSignal()), 128 + signals_.stopSignal()};
    if (duplicate_) throw *duplicate_;
    if (report_failure_ && report_failure_->key <= through) throw report_failure_->abort;
    if (monitor_) {
      if (auto why = monitor_->check()) throw Abort{"", *why, 1};
    }
    if (!finishing_) {
      for (const auto& name : servers_) {
        auto it = peers_by_name_.find(name);
        if (it != peers_by_name_.end() && !it->second.alive)
          throw Abort{name, fmt::format("participant '{}' was lost (process gone or liveliness lease of {} ms expired)",
                                        name, options_.lease.count())};
      }
    }
  }

  void publishConfig() {
    std::string pb;
    {
      google::protobuf::io::StringOutputStream stream(&pb);
      google::protobuf::io::CodedOutputStream coded(&stream);
      coded.SetSerializationDeterministic(true);
      case_.SerializeToCodedStream(&coded);
    }
    protocol::publish(config_writer_, protocol::RunConfig{case_.name(), epoch_, options_.case_hash, kSchemaHash, pb});
    protocol::publish(announce_, protocol::Announcement{kName, "orchestrator", "", runtime::hostName(), getpid(), kVersion, kSchemaHash});
  }

  Clock::time_point startupDeadline() const {
    return Clock::now() + secondsToDuration(case_.coupling().startup_timeout());
  }

  void awaitParticipants() {
    std::vector<std::string> missing;
    const auto deadline = startupDeadline();
    const bool ok = waiter_.waitUntil(
        [&] {
          checkRun();
          missing.clear();
          for (const auto& p : case_.participants()) {
            if (!runs(p.name())) continue;
            auto it = peers_by_name_.find(p.name());
            if (it == peers_by_name_.end()) {
              missing.push_back(p.name());
              continue;
            }
            const auto& a = it->second.announcement;
            if (a.schema_hash != kSchemaHash)
              throw Abort{p.name(), fmt::format("participant '{}' (pid {} on {}) has schema hash {}, this run has {}: "
                                                "refused; run the same swashplate build on every host",
                                                p.name(), a.pid, a.host, a.schema_hash, kSchemaHash)};
            if (a.role != runtime::roleName(p.role()))
              throw Abort{p.name(), fmt::format("participant '{}' serves role {}, the case gives it role {}", p.name(),
                                                a.role, runtime::roleName(p.role()))};
          }
          return missing.empty();
        },
        deadline);
    if (!ok) {
      std::string hint;
      for (const auto& m : missing)
        for (const auto& p : case_.participants())
          if (p.name() == m && p.launch() == casefile::EXTERNAL)
            hint += fmt::format("; start it with `swashplate serve {} --name {} --domain {}`", runtime::roleName(p.role()), m,
                                options_.domain);
      throw Abort{"", fmt::format("participants did not announce themselves within {} s: {}{}",
                                  case_.coupling().startup_timeout(), fmt::join(missing, ", "), hint)};
    }
    // Commands and coupled loads are volatile: each writer waits for a reader of every server
    // that needs its samples, by DDS participant (a count would include another run's readers on
    // the same domain: hub/transport/matching.hpp). Replay: the player's sensors go to this
    // process's own Signals reader and to every controller.
    std::vector<std::string> structures, controllers;
    for (const auto& p : case_.participants()) {
      if (!runs(p.name())) continue;
      if (p.role() == casefile::STRUCTURE) structures.push_back(p.name());
      if (p.role() == casefile::CONTROL) controllers.push_back(p.name());
    }
    std::vector<std::pair<const char*, std::string>> unmatched_readers;
    const auto unmatched = [&](const char* what, const auto& writer, const std::vector<std::string>& names, bool self) {
      const auto matched = writer.matchedParticipants();
      if (self && !transport::coversAll(matched, {transport::participantGuid(participant_.handle())}))
        unmatched_readers.emplace_back(what, kName);
      for (const auto& n : names) {
        const auto& peer = peers_by_name_.at(n);  // every server has announced itself by now
        if (!peer.participant || !transport::coversAll(matched, {*peer.participant})) unmatched_readers.emplace_back(what, n);
      }
    };
    const bool matched = waiter_.waitUntil(
        [&] {
          checkRun();
          unmatched_readers.clear();
          unmatched("commands", command_writer_, servers_, false);
          unmatched("coupled loads", coupled_writer_, structures, false);
          if (player_signals_) unmatched("played sensors", *player_signals_, controllers, true);
          return unmatched_readers.empty();
        },
        startupDeadline(), 5ms);
    if (!matched) {
      std::vector<std::string> text;
      for (const auto& [what, who] : unmatched_readers) text.push_back(fmt::format("{} to {}", what, who));
      throw Abort{"", fmt::format("DDS endpoints did not match within {} s: no matched reader for {}",
                                  case_.coupling().startup_timeout(), fmt::join(text, ", "))};
    }
  }

  bool runs(const std::string& name) const { return std::find(servers_.begin(), servers_.end(), name) != servers_.end(); }

  std::size_t count(casefile::Role role) const {
    return static_cast<std::size_t>(std::count_if(case_.participants().begin(), case_.participants().end(),
                                                  [&](const auto& p) { return p.role() == role; }));
  }

  void writeManifest(const std::string& status) const {
    std::string participants;
    for (const auto& p : case_.participants()) {
      if (!runs(p.name())) continue;  // a replay's plant is the recording, named in the summary
      auto it = peers_by_name_.find(p.name());
      const protocol::Announcement a = it == peers_by_name_.end() ? protocol::Announcement{} : it->second.announcement;
      participants += fmt::format(
          "{}    {{\"name\": \"{}\", \"role\": \"{}\", \"model\": \"{}\", \"host\": \"{}\", \"pid\": {}, "
          "\"version\": \"{}\", \"schema_hash\": \"{}\"}}",
          participants.empty() ? "" : ",\n", jsonEscape(p.name()), runtime::roleName(p.role()), jsonEscape(p.model()),
          jsonEscape(a.host), a.pid, jsonEscape(a.version), jsonEscape(a.schema_hash));
    }
    const std::string host = runtime::hostName();
    outputs_.writeFile("manifest.json",
                       fmt::format("{{\n  \"case\": \"{}\",\n  \"case_hash\": \"{}\",\n  \"schema_hash\": \"{}\",\n"
                                   "  \"version\": \"{}\",\n  \"orchestrator\": {{\"host\": \"{}\", \"pid\": {}}},\n"
                                   "  \"domain\": {},\n  \"epoch\": {},\n  \"status\": \"{}\",\n  \"participants\": [\n{}\n  ]\n}}\n",
                                   jsonEscape(case_.name()), options_.case_hash, kSchemaHash, kVersion,
                                   jsonEscape(host), getpid(), options_.domain, epoch_, status, participants));
  }

  static std::string signalKey(const std::string& producer, protocol::ChannelKind kind) {
    return producer + (kind == protocol::ChannelKind::Actuator ? "|actuators" : "|sensors");
  }

  void setUpHistories() {
    std::vector<std::string> expected_directories;
    for (const auto& p : case_.participants()) expected_directories.push_back(signalKey(p.name(), protocol::ChannelKind::Sensor));
    for (const auto& p : case_.participants())
      if (p.role() == casefile::CONTROL) expected_directories.push_back(signalKey(p.name(), protocol::ChannelKind::Actuator));
    const bool ok = waiter_.waitUntil(
        [&] {
          checkRun();
          return std::all_of(expected_directories.begin(), expected_directories.end(),
                             [&](const auto& key) { return directories_.count(key) != 0; });
        },
        startupDeadline());
    if (!ok) throw Abort{"", "not every participant published its channel directory in time"};
    const auto& wanted = case_.output().channels();
    std::vector<ColumnSpec> columns{{"time", "s"}, {"step", "-"}};
    // Sensors of every participant, then actuators of every controller: "participant.channel".
    for (const auto& key : expected_directories) {
      const auto& dir = directories_.at(key);
      if (!dir.channels.empty()) signal_producers_.push_back(key);
      for (std::size_t i = 0; i < dir.channels.size(); ++i) {
        const std::string full = dir.producer + "." + dir.channels[i].name;
        if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), full) == wanted.end() &&
            dir.kind == protocol::ChannelKind::Sensor)
          continue;
        columns.push_back({full, dir.channels[i].unit});
        recorded_.push_back({key, i});
      }
    }
    outputs_.histories = CsvWriter(outputs_.directory() / "histories.csv", columns);
    // A closed loop records every stream at every level: the input of `swashplate replay`.
    if (count(casefile::CONTROL) > 0) {
      RecordingHeader header{case_.name(), options_.case_hash, options_.plant_hash, {}};
      for (const auto& key : expected_directories) header.directories.push_back(directories_.at(key));
      if (replay_) checkReplayDirectories(header);
      recording_keys_ = expected_directories;
      recording_ = openRecording(outputs_.directory() / "recording.csv", header);
    }
    // Controller latency: from the last plant sensor sample a controller reads to its actuators.
    for (const auto& p : case_.participants()) {
      const auto& key = signalKey(p.name(), protocol::ChannelKind::Sensor);
      if (p.role() != casefile::CONTROL && !directories_.at(key).channels.empty()) plant_sensors_.push_back(key);
    }
    for (const auto& p : case_.participants())
      if (p.role() == casefile::CONTROL && !plant_sensors_.empty() &&
          !directories_.at(signalKey(p.name(), protocol::ChannelKind::Actuator)).channels.empty())
        latency_controllers_.push_back(p.name());
    latencies_.resize(latency_controllers_.size());
    // wall: from ADVANCE n (or, when it went ahead, from the end of the step before) to level n+1
    // complete; completed: when level n+1 was complete, from the start of stepping (INITIALIZE: 0).
    std::vector<ColumnSpec> log{{"step", "-"}, {"time", "s"}, {"wall", "s"}, {"completed", "s"}};
    for (const auto& s : servers_) log.push_back({s + ".wall", "s"});
    if (paced()) {
      log.push_back({"release_jitter", "s"});  // actual minus scheduled release of the step that ends here
      log.push_back({"margin", "s"});          // next release minus the time the step's reports were all in
      log.push_back({"overrun", "-"});         // 1 when margin < 0
    }
    for (const auto& c : latency_controllers_) log.push_back({c + ".latency", "s"});
    outputs_.couplingLog = CsvWriter(outputs_.directory() / "coupling_log.csv", log);
    // With step windows levels are accepted in bursts (one batched report per window): their rows
    // go to disk once per burst, before the orchestrator waits again (syncOutputs).
    const bool defer = window_ > 1;
    outputs_.histories.deferFlush(defer);
    outputs_.couplingLog.deferFlush(defer);
    recording_.deferFlush(defer);
  }

  // Everything written so far to disk: before any wait, on a stop and at the end of the run.
  void syncOutputs() {
    outputs_.histories.flush();
    outputs_.couplingLog.flush();
    recording_.flush();
  }

  // ---- replay -----------------------------------------------------------------------------------

  // The orchestrator plays the plant: the recorded directories and sensor samples go out under
  // the original producer names. The controllers' actuators come to its own Signals reader (a
  // controller waits only for the readers of participants the commands name: no structure).
  void setUpPlayer() {
    player_signals_.emplace(participant_, topics_.signals, transport::QosProfile::StepData);
    player_directories_.emplace(participant_, topics_.channel_directory, transport::QosProfile::Latched);
    for (const auto& p : case_.participants()) {
      if (p.role() == casefile::CONTROL) continue;
      const int index = replay_->find(p.name(), protocol::ChannelKind::Sensor);
      if (index < 0)
        throw std::runtime_error(fmt::format("{}: no sensor directory of participant '{}' of the case",
                                             replay_->path.string(), p.name()));
      played_.push_back(static_cast<std::size_t>(index));
      protocol::publish(*player_directories_, replay_->header.directories[static_cast<std::size_t>(index)]);
    }
  }

  // Publishes the recorded sensors of `level`, when the plant would have: at INITIALIZE (level 0)
  // and during ADVANCE level - 1, in both schemes.
  void play(int32_t level) {
    if (!replay_) return;
    const auto& row = replay_->values.at(static_cast<std::size_t>(level));
    for (const std::size_t index : played_) {
      const auto& dir = replay_->header.directories[index];
      if (dir.channels.empty()) continue;  // a participant without sensors publishes no signals
      const auto first = row.begin() + static_cast<std::ptrdiff_t>(replay_->offset(index));
      protocol::publish(*player_signals_,
                        protocol::SignalSample{dir.producer, protocol::ChannelKind::Sensor, protocol::Tag{epoch_, level, 0, seq_},
                                               replay_->times.at(static_cast<std::size_t>(level)),
                                               std::vector<double>(first, first + static_cast<std::ptrdiff_t>(dir.channels.size()))});
    }
  }

  // The controllers must publish the channels they published when the recording was made; a
  // recording of another case (other producers) is refused the same way. Exit code 2.
  void checkReplayDirectories(const RecordingHeader& now) const {
    const auto& recorded = replay_->header.directories;
    const std::string& file = replay_->path.string();
    for (const auto& dir : now.directories) {
      const char* kind = dir.kind == protocol::ChannelKind::Actuator ? "actuator" : "sensor";
      const int index = replay_->find(dir.producer, dir.kind);
      if (index < 0)
        throw Abort{dir.producer, fmt::format("recording {} has no {} directory of '{}': it was made from another case",
                                              file, kind, dir.producer),
                    2};
      const auto& then = recorded[static_cast<std::size_t>(index)].channels;
      const bool same = then.size() == dir.channels.size() &&
                        std::equal(then.begin(), then.end(), dir.channels.begin(),
                                   [](const auto& a, const auto& b) { return a.name == b.name && a.unit == b.unit; });
      if (!same)
        throw Abort{dir.producer, fmt::format("'{}' publishes {} channels {}, recording {} has {}", dir.producer, kind,
                                              describe(dir.channels), file, describe(then)),
                    2};
    }
    if (recorded.size() != now.directories.size())
      throw Abort{"", fmt::format("recording {} has {} channel directories, the case's participants publish {}: it was "
                                  "made from another case",
                                  file, recorded.size(), now.directories.size()),
                  2};
  }

  // Bit for bit: the same double, not merely equal (0.0 and -0.0 differ, as a NaN would).
  void compare(int32_t level) {
    const auto& row = replay_->values.at(static_cast<std::size_t>(level));
    compared_channels_ = 0;
    for (const auto& name : servers_) {
      for (const auto kind : {protocol::ChannelKind::Sensor, protocol::ChannelKind::Actuator}) {
        const auto it = by_producer_.find(signalKey(name, kind));
        if (it == by_producer_.end()) continue;
        const int index = replay_->find(name, kind);
        const auto& dir = replay_->header.directories[static_cast<std::size_t>(index)];
        const std::size_t offset = replay_->offset(static_cast<std::size_t>(index));
        for (std::size_t i = 0; i < dir.channels.size(); ++i) {
          ++compared_channels_;
          const double recorded = row[offset + i], replayed = it->second.values.at(i);
          if (std::bit_cast<uint64_t>(recorded) == std::bit_cast<uint64_t>(replayed)) continue;
          if (mismatches_++ == 0)
            first_mismatch_ = fmt::format("time level {} (t = {:.17g} s), channel '{}.{}': recorded {:.17g} ({:a}), "
                                          "replayed {:.17g} ({:a})",
                                          level, timeOf(level), name, dir.channels[i].name, recorded, recorded, replayed,
                                          replayed);
        }
      }
    }
  }

  std::string mismatchText() const {
    return fmt::format("replay differs from recording {}: first at {}; {} mismatching values in {} time levels of {} "
                       "channels",
                       replay_->path.string(), first_mismatch_, mismatches_, last_accepted_ + 1, compared_channels_);
  }

  // ---- stepping ---------------------------------------------------------------------------------

  int64_t stepCount() const {
    const auto& t = case_.time();
    return static_cast<int64_t>(std::llround(std::ceil((t.end() - t.start()) / t.dt() - 1e-9)));
  }

  // t_n from the step index, never accumulated, so every participant computes the same times.
  double timeOf(int64_t n) const { return case_.time().start() + static_cast<double>(n) * case_.time().dt(); }

  protocol::Scheme scheme() const {
    return case_.coupling().scheme() == casefile::PARALLEL ? protocol::Scheme::Parallel : protocol::Scheme::Serial;
  }

  // Publishes a command covering `steps` steps from `step` (a window: ADVANCE only); returns its
  // sequence number. Every command carries the run's loads routing (empty: the structure reads
  // coupled loads).
  uint64_t send(Action action, int32_t step, int32_t steps = 1) {
    ++seq_;
    protocol::publish(command_writer_,
                      protocol::StepCommand{protocol::Tag{epoch_, step, 0, seq_}, timeOf(step), case_.time().dt(), action,
                                            scheme(), servers_, loads_from_, steps});
    return seq_;
  }

  // Steps that must be out while step n is collected: the lookahead, and with step windows the
  // window after the one holding n, so that servers finishing a window hold the next already.
  int64_t ahead() const { return window_ > 1 ? std::max(lookahead_, window_) : lookahead_; }

  // Sends every ADVANCE up to step `last` not sent yet, in windows of window_ steps (never past
  // the run's last step). Each server waits for the exact inputs of each step it holds, so an
  // early command only waits in its reader.
  void issueThrough(int64_t last, int64_t steps) {
    while (issued_ < last) {
      const auto first = static_cast<int32_t>(issued_ + 1);
      const auto count = static_cast<int32_t>(std::min<int64_t>(window_, steps - first));
      const uint64_t seq = send(Action::Advance, first, count);
      const auto at = Clock::now();
      for (int32_t m = first; m < first + count; ++m) {
        issued_at_[m] = Issued{seq, at};
        runtime::trace(kName, "sent", m);
        play(m + 1);
      }
      issued_ = first + count - 1;
    }
  }

  static AnswerKey keyOf(const protocol::Tag& tag) { return {tag.seq, tag.step}; }

  // When the answers `key` were all done: the latest of the servers' own completion times
  // (StepReport.done_at, the DDS clock, mapped onto ours), so that a level's time does not depend
  // on when a batched report arrived; the time of receipt (now) when a server gave none (an
  // external program) or answered by its loads (relayed routing). Never later than now.
  Clock::time_point completion(const AnswerKey& key) const {
    const auto now = Clock::now();
    const auto it = answers_.find(key);
    if (it == answers_.end()) return now;
    int64_t latest = std::numeric_limits<int64_t>::min();
    for (const auto& s : servers_) {
      const auto r = it->second.find(s);
      if (r == it->second.end() || r->second.done_at.empty()) return now;
      latest = std::max(latest, r->second.done_at.front());
    }
    return std::min(now, clock_anchor_ + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::nanoseconds(latest - dds_anchor_)));
  }

  // Waits for every report on step `key` and every output of time level `level`.
  void collect(int32_t level, AnswerKey key, const char* what) {
    const protocol::TagKey want{epoch_, level, 0};
    const auto deadline = Clock::now() + secondsToDuration(case_.coupling().step_deadline());
    const auto data_in = [&] {
      return std::all_of(loads_keys_.begin(), loads_keys_.end(), [&](const auto& k) { return loads_.has(k, want); }) &&
             std::all_of(signal_producers_.begin(), signal_producers_.end(),
                         [&](const auto& p) { return signals_in_.has(p, want); });
    };
    const auto& reports = answers_[key];
    std::optional<Clock::time_point> grace;  // for this step, once a later command has failed
    bool synced = false;
    const bool ok = waiter_.waitUntil(
        [&] {
          checkRun(key);
          // OK reports were not woken for while data was missing: take them now.
          const bool data = data_in();
          if (data && reports.size() < servers_.size()) waiter_.drain(report_bit_);
          checkRun(key);
          // An active aero server whose loads are relayed has answered once its loads of this
          // level are in: it publishes them only after a successful step, and its report (wall
          // time) follows them; the coupling-log row waits for it off the critical path
          // (flushRecord).
          const bool complete = data && std::all_of(servers_.begin(), servers_.end(), [&](const std::string& s) {
                                  return reports.count(s) != 0 || answered_by_loads_.count(s) != 0;
                                });
          // A later command failed (lookahead). Its server had finished this step, so the others
          // can still finish it (in the parallel scheme the failure may overtake the last report
          // of this step): the level is taken if it completes within a grace of 1 s, and the run
          // stops naming the failed step either way.
          if (!complete && !synced) {
            syncOutputs();  // the rows accepted so far are on disk before this wait
            synced = true;
          }
          if (!complete && report_failure_) {
            if (!grace) grace = std::min(deadline, Clock::now() + 1s);
            if (Clock::now() >= *grace) throw report_failure_->abort;
          }
          return complete;
        },
        deadline, 250ms,
        [&] { return data_in() ? runtime::Waiter::kAll & ~failed_report_bit_ : runtime::Waiter::kAll & ~report_bit_; });
    if (!ok) {
      if (report_failure_) throw report_failure_->abort;
      std::vector<std::string> late;
      for (const auto& s : servers_)
        if (!reports.count(s)) late.push_back(fmt::format("{} (report)", s));
      for (const auto& [surface, aero] : active_aero_)
        if (loads_reader_ && !loads_.has(surface + "|" + aero, want)) late.push_back(fmt::format("{} (loads on '{}')", aero, surface));
      for (const auto& producer : signal_producers_)
        if (!signals_in_.has(producer, want))
          late.push_back(fmt::format("{} ({})", producer.substr(0, producer.find('|')), producer.substr(producer.find('|') + 1)));
      throw Abort{"", fmt::format("{} step {}: nothing from {} within the step deadline of {} s (a hung solver?)", what,
                                  current_step_, fmt::join(late, ", "), case_.coupling().step_deadline())};
    }
  }

  // Relays the active aero loads of level `level` to the structure (unless it reads them
  // directly), and prepares the rows that record the level. The rows are written by
  // flushRecord() right after the next command is sent, so file I/O overlaps the servers' work
  // instead of delaying the step. `answers`: the step whose answers these are; `done`: when the level was complete.
  void accept(int32_t level, Clock::time_point t0, AnswerKey answers, Clock::time_point done) {
    const uint64_t seq = answers.first;
    const protocol::TagKey want{epoch_, level, 0};
    for (const auto& surface : structure_surfaces_) {
      if (!loads_reader_) break;  // direct routing: nothing to relay
      auto it = active_aero_.find(surface);
      if (it == active_aero_.end()) continue;
      auto sample = *loads_.take(surface + "|" + it->second, want);
      sample.producer = kName;
      sample.tag = protocol::Tag{epoch_, level, 0, seq};
      protocol::publishLoads(coupled_writer_, protocol::view(sample));
    }
    PendingRecord record;
    // Every level is taken (the recording and the replay comparison need them all); histories
    // keep every history_interval-th.
    for (const auto& producer : signal_producers_) by_producer_[producer] = *signals_in_.take(producer, want);
    const auto interval = static_cast<int32_t>(std::max<uint32_t>(1, case_.output().history_interval()));
    if (level % interval == 0) {
      record.history = {timeOf(level), static_cast<double>(level)};
      for (const auto& [producer, index] : recorded_) record.history.push_back(by_producer_.at(producer).values.at(index));
    }
    if (recording_.isOpen()) {
      record.recording = {static_cast<double>(level), timeOf(level)};
      for (const auto& key : recording_keys_) {
        const auto it = by_producer_.find(key);
        if (it != by_producer_.end()) record.recording.insert(record.recording.end(), it->second.values.begin(), it->second.values.end());
      }
    }
    if (replay_) compare(level);
    done = std::max(done, t0);  // server clocks on other hosts may be behind ours
    record.log = {static_cast<double>(level), timeOf(level), std::chrono::duration<double>(done - t0).count(),
                  level == 0 ? 0.0 : std::chrono::duration<double>(done - run_start_).count()};
    level_done_ = done;
    record.key = answers;
    const auto& reports = answers_[answers];
    for (const auto& s : servers_) {
      const auto it = reports.find(s);
      if (it == reports.end()) record.awaited.push_back({s, record.log.size()});
      record.log.push_back(it != reports.end() ? it->second.wall_time : 0.0);
    }
    if (paced()) record.log.insert(record.log.end(), {timing_.jitter, timing_.margin, timing_.overrun ? 1.0 : 0.0});
    recordLatencies(level, record.log);
    pending_ = std::move(record);
    loads_.consumedBefore(level + 1);
    signals_in_.consumedBefore(level + 1);
    last_accepted_ = level;
  }

  // Per controller: when it wrote its actuators(level) minus when the last plant sensor sample it
  // computed them from was written (level in the serial scheme and at INITIALIZE, level - 1 in
  // the parallel scheme, where the age of the data is part of the latency). DDS source
  // timestamps rather than the hub's receipt times: delivery order across processes is not
  // guaranteed (a sensor sample can reach the hub after the actuators it caused), the writers'
  // clocks are. On one host they are the same clock; across hosts the difference includes the
  // offset between the hosts' clocks (docs/PROTOCOL.md).
  void recordLatencies(int32_t level, std::vector<double>& log) {
    const int32_t sensed = (scheme() == protocol::Scheme::Parallel && level > 0) ? level - 1 : level;
    dds_time_t last_sensor = 0;
    for (const auto& key : plant_sensors_) last_sensor = std::max(last_sensor, written_.at({key, sensed}));
    for (std::size_t i = 0; i < latency_controllers_.size(); ++i) {
      const dds_time_t actuated = written_.at({signalKey(latency_controllers_[i], protocol::ChannelKind::Actuator), level});
      const double latency = static_cast<double>(actuated - last_sensor) * 1e-9;
      log.push_back(latency);
      if (level > 0) latencies_[i].push_back(latency);  // INITIALIZE includes the controllers' set-up
    }
    // Only the previous level can still be asked for (parallel scheme).
    std::erase_if(written_, [&](const auto& a) { return a.first.second < level - 1; });
  }

  // `wait`: wait (up to the step deadline) for the reports that followed their loads; a run
  // that is stopping does not, and logs a wall time of 0 for a report that never came.
  void flushRecord(bool wait = true) {
    if (!pending_) return;
    const auto& from = answers_[pending_->key];
    const auto reportOf = [&](const std::string& s) -> const protocol::StepReport* {
      const auto it = from.find(s);
      return it == from.end() ? nullptr : &it->second;
    };
    if (wait && !pending_->awaited.empty()) {
      const bool ok = waiter_.waitUntil(
          [&] {
            checkRun();
            return std::all_of(pending_->awaited.begin(), pending_->awaited.end(),
                               [&](const auto& a) { return reportOf(a.first) != nullptr; });
          },
          Clock::now() + secondsToDuration(case_.coupling().step_deadline()));
      if (!ok)
        throw Abort{pending_->awaited.front().first,
                    fmt::format("no report from {} on time level {} within the step deadline of {} s, though its "
                                "loads came",
                                pending_->awaited.front().first, last_accepted_, case_.coupling().step_deadline())};
    }
    for (const auto& [server, column] : pending_->awaited)
      if (const auto* r = reportOf(server)) pending_->log[column] = r->wall_time;
    // The reports of this step and every earlier one are done with.
    settled_ = pending_->key;
    answers_.erase(answers_.begin(), answers_.upper_bound(settled_));
    if (!pending_->history.empty()) outputs_.histories.row(pending_->history);
    if (!pending_->recording.empty()) recording_.row(pending_->recording);
    outputs_.couplingLog.row(pending_->log);
    pending_.reset();
  }

  void initialize() {
    const auto t0 = Clock::now();
    current_step_ = 0;
    const uint64_t seq = send(Action::Initialize, 0);
    play(0);
    collect(0, {seq, 0}, "INITIALIZE");
    timing_ = StepTiming{};  // INITIALIZE has no release time
    accept(0, t0, {seq, 0}, completion({seq, 0}));
  }

  bool paced() const noexcept { return period_ > 0; }

  // Release time of ADVANCE n: from the step index, never accumulated.
  Clock::time_point releaseTime(int64_t n) const { return pace_t0_ + secondsToDuration(static_cast<double>(n) * period_); }

  // Sleeps to an absolute release time in slices, so that a signal or a lost child is noticed
  // within 100 ms even at a slow pacing factor.
  void sleepToRelease(Clock::time_point release) {
    for (auto now = Clock::now(); now < release; now = Clock::now()) {
      sleepUntil(std::min(release, now + 100ms));
      checkRun();
    }
  }

  // Step n: ADVANCE n and, with lookahead, the commands after it up to n + lookahead_ (never
  // past the last step) are out; collects level n+1 and accepts it.
  void advance(int32_t n, int64_t steps) {
    Clock::time_point release{};
    if (paced()) {
      release = releaseTime(n);
      sleepToRelease(release);
    }
    issueThrough(std::min<int64_t>(n + ahead(), steps - 1), steps);
    current_step_ = n;
    const Issued issued = issued_at_.at(n);
    issued_at_.erase(n);
    // The step's wall time runs from its command, or from the end of the step before when the
    // command went ahead: with lookahead it is the interval between consecutive levels.
    const auto t0 = std::max(issued.at, level_done_);
    flushRecord();
    const AnswerKey key{issued.seq, n};
    collect(n + 1, key, "ADVANCE");
    runtime::trace(kName, "collected", n);
    if (paced()) {
      const auto done = Clock::now();
      const auto next = releaseTime(n + 1);
      timing_ = StepTiming{std::chrono::duration<double>(t0 - release).count(),
                           std::chrono::duration<double>(next - done).count(), done > next};
      jitters_.push_back(timing_.jitter);
      if (timing_.overrun) ++overruns_;
    }
    accept(n + 1, t0, key, completion(key));
    runtime::trace(kName, "accepted", n);
    showProgress(n + 1, steps);
    const uint32_t fatal = case_.coupling().pacing().fatal_overruns();
    if (timing_.overrun && fatal > 0 && overruns_ >= fatal)
      throw Abort{"", fmt::format("step {} overran its real-time deadline: its reports were all in {:.1f} us after the "
                                  "release time of step {} (overrun {}, fatal_overruns {}; pacing factor {:g}, period "
                                  "{:.1f} us)",
                                  n, -timing_.margin * 1e6, n + 1, overruns_, fatal, case_.coupling().pacing().factor(),
                                  period_ * 1e6)};
  }

  static std::string micros(const Statistics& s) {
    return fmt::format("median {:.1f} us, p99 {:.1f} us, max {:.1f} us", s.median * 1e6, s.p99 * 1e6, s.max * 1e6);
  }

  // The pacing and latency figures for the summary, one per line.
  std::string timingText() const {
    std::string text;
    if (paced()) {
      const uint32_t fatal = case_.coupling().pacing().fatal_overruns();
      text += fmt::format("pacing factor: {:g} (period {:.1f} us)\n", case_.coupling().pacing().factor(), period_ * 1e6);
      text += fmt::format("release jitter: {} ({} steps)\n", micros(statistics(jitters_)), jitters_.size());
      text += fmt::format("overruns: {} of {} steps (fatal_overruns {})\n", overruns_, jitters_.size(),
                          fatal > 0 ? std::to_string(fatal) : std::string("0: never fatal"));
    }
    for (std::size_t i = 0; i < latency_controllers_.size(); ++i)
      text += fmt::format("controller latency {}: {} ({} steps)\n", latency_controllers_[i], micros(statistics(latencies_[i])),
                          latencies_[i].size());
    return text;
  }

  // The same figures for the final status line.
  std::string timingLine() const {
    std::string line;
    if (paced())
      line += fmt::format("; release jitter {}; overruns {} of {}", micros(statistics(jitters_)), overruns_, jitters_.size());
    for (std::size_t i = 0; i < latency_controllers_.size(); ++i)
      line += fmt::format("; latency {} {}", latency_controllers_[i], micros(statistics(latencies_[i])));
    return line;
  }

  void showProgress(int64_t done, int64_t steps) {
    if (!options_.progress) return;
    const auto now = Clock::now();
    if (done != steps && now - last_progress_ < 1s) return;
    last_progress_ = now;
    const double elapsed = std::chrono::duration<double>(now - run_start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(steps - done) / rate : 0.0;
    const std::string overruns = paced() ? fmt::format("  overruns {}", overruns_) : std::string();
    fmt::print(stderr, "step {}/{}  t = {:.6g} s  {:.0f} steps/s  ETA {:.1f} s{}\n", done, steps, timeOf(done), rate, eta,
               overruns);
    std::fflush(stderr);
  }

  void finish() {
    finishing_ = true;
    if (monitor_) monitor_->finishing();
    const auto step = static_cast<int32_t>(last_accepted_);
    const uint64_t seq = send(Action::Finish, step);
    // Servers exit after FINISH; a missing goodbye is worth a warning, not a failed run.
    const auto& goodbyes = answers_[{seq, step}];
    const bool ok = waiter_.waitUntil([&] { return goodbyes.size() >= servers_.size(); }, Clock::now() + 10s);
    if (!ok) spdlog::warn("not every server acknowledged FINISH");
    (void)dds_wait_for_acks(command_writer_.handle(), DDS_SECS(2));
  }

  int stop(const Abort& abort) {
    const int32_t step = abort.step.value_or(current_step_);
    const std::string where = last_accepted_ < 0
                                  ? std::string("before step 0")
                                  : fmt::format("at step {} (t = {:.6g} s; steps 0..{} are in the outputs)", step,
                                                timeOf(step), last_accepted_);
    const std::string who = abort.participant.empty() ? "" : fmt::format(" [{}]", abort.participant);
    spdlog::error("run stopped {}{}: {}", where, who, abort.message);
    spdlog::error("outputs so far are in {}", outputs_.directory().string());
    try {
      flushRecord(false);  // the last accepted step is kept
      syncOutputs();
      finishing_ = true;
      if (monitor_) monitor_->finishing();
      // A run refused early (duplicate name, schema) may not have matched every announced server
      // yet. A server ends a run on FINISH only once it serves it, from the RunConfig, and FINISH
      // is volatile: so give discovery a moment for both writers, and let the configuration
      // reach them (acknowledged) before FINISH, or those servers never hear of the run's end.
      std::vector<dds_guid_t> announced;
      for (const auto& [name, peer] : peers_by_name_)
        if (peer.alive && peer.participant && runs(name)) announced.push_back(*peer.participant);
      if (duplicate_participant_) announced.push_back(*duplicate_participant_);
      waiter_.waitUntil(
          [&] {
            return transport::coversAll(command_writer_.matchedParticipants(), announced) &&
                   transport::coversAll(config_writer_.matchedParticipants(), announced);
          },
          Clock::now() + 5s, 5ms);
      (void)dds_wait_for_acks(config_writer_.handle(), DDS_SECS(1));
      send(Action::Finish, std::max(current_step_, 0));
      (void)dds_wait_for_acks(command_writer_.handle(), DDS_SECS(1));
      writeManifest("failed");
      writeSummary("failed", fmt::format("stopped {}{}: {}", where, who, abort.message));
      control_->publishState(protocol::RunState::Failed, static_cast<int32_t>(last_accepted_),
                             fmt::format("stopped {}{}: {}", where, who, abort.message), participantStatus());
    } catch (const std::exception& e) {
      spdlog::error("while stopping: {}", e.what());
    }
    return abort.exit_code;
  }

  // ---- run control (hub/orchestrator/run_control.hpp) -------------------------------------------

  void setUpRunControl() {
    RunIdentity identity{case_.name(), epoch_, static_cast<int32_t>(replay_ ? replay_->lastLevel() : stepCount()),
                         case_.time().start(), case_.time().dt(), case_.time().end(), outputs_.directory(), {}, active_aero_};
    for (const auto& p : case_.participants())
      if (p.role() == casefile::AERO && runs(p.name())) identity.aero_servers.push_back(p.name());
    control_.emplace(participant_, waiter_, std::move(identity));
    control_->publishState(protocol::RunState::Running, -1, "starting: waiting for the participants", participantStatus());
  }

  BoundaryHooks boundaryHooks() {
    return BoundaryHooks{[this] { checkRun(); },
                         [this] {
                           flushRecord();
                           syncOutputs();
                         },
                         [this] { return participantStatus(); }};
  }

  // Every server of the run with its announcement and the last report the orchestrator holds.
  std::vector<protocol::ParticipantStatus> participantStatus() const {
    std::vector<protocol::ParticipantStatus> out;
    for (const auto& p : case_.participants()) {
      if (!runs(p.name())) continue;
      protocol::ParticipantStatus s{p.name(), runtime::roleName(p.role()), "", 0, -1, "-", 0.0};
      if (const auto it = peers_by_name_.find(p.name()); it != peers_by_name_.end()) {
        s.host = it->second.announcement.host;
        s.pid = it->second.announcement.pid;
      }
      if (const auto it = last_reports_.find(p.name()); it != last_reports_.end()) {
        s.step = it->second.tag.step;
        s.report = protocol::toString(it->second.status);
        s.wall_time = it->second.wall_time;
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  // After FINISH: the run ended at a boundary on a `ctl stop`; everything accepted is written.
  int stoppedByCtl() {
    writeManifest("stopped");
    // A stopped replay still says whether the levels it compared were identical.
    const std::string compared = !replay_ ? std::string()
                                 : mismatches_ > 0 ? "\n" + mismatchText()
                                                   : fmt::format("\nreplay identical so far: {} time levels", last_accepted_ + 1);
    writeSummary("stopped", *control_->stopped() + compared);
    control_->publishState(protocol::RunState::Finished, static_cast<int32_t>(last_accepted_), *control_->stopped(),
                           participantStatus());
    spdlog::info("run {}; outputs in {}", *control_->stopped(), outputs_.directory().string());
    return kExitStoppedByCtl;
  }

  void writeSummary(const std::string& status, const std::string& detail) const {
    const std::string replay = replay_ ? fmt::format("replay of: {}\n", replay_->path.string()) : std::string();
    outputs_.writeFile("summary.txt",
                       fmt::format("case: {}\n{}status: {}\nlast accepted step: {}\nsimulated time: {:.9g} s\n{}{}",
                                   case_.name(), replay, status, last_accepted_,
                                   last_accepted_ >= 0 ? timeOf(last_accepted_) : case_.time().start(),
                                   detail.empty() ? "" : detail + "\n", timingText()));
  }

  const casefile::Case& case_;
  const OrchestratorOptions& options_;
  RunMonitor* monitor_;
  RunOutputs outputs_;
  runtime::Node node_;
  runtime::SignalWatcher& signals_;
  const transport::DomainParticipant& participant_;
  const protocol::Topics& topics_;
  runtime::Waiter& waiter_;
  const transport::Writer<swashplate_Participant>& announce_;
  transport::Reader<swashplate_Participant>& peers_;
  transport::Writer<swashplate_RunConfig> config_writer_;
  transport::Writer<swashplate_StepCommand> command_writer_;
  transport::Reader<swashplate_StepReport> report_reader_;
  std::optional<transport::Reader<swashplate_SurfaceLoads>> loads_reader_;  // relayed loads only
  transport::Writer<swashplate_SurfaceLoads> coupled_writer_;
  transport::Reader<swashplate_Signals> signal_reader_;
  transport::Reader<swashplate_ChannelDirectory> directory_reader_;

  std::vector<std::string> servers_;
  std::vector<std::string> structure_surfaces_;
  std::map<std::string, std::string> active_aero_;  // surface -> aero server whose loads reach the structure
  std::vector<std::string> loads_keys_;             // "surface|aero" of every active_aero_ entry
  runtime::Waiter::Mask report_bit_ = 0, failed_report_bit_ = 0;
  std::map<std::string, PeerState> peers_by_name_;
  std::optional<Abort> duplicate_;
  std::optional<dds_guid_t> duplicate_participant_;  // the other process announcing duplicate_'s name
  // Reports by (command seq, step), then participant: with lookahead several commands are open
  // at once, and a step window's command is answered step by step.
  std::map<AnswerKey, std::map<std::string, protocol::StepReport>> answers_;
  std::map<std::string, protocol::StepReport> last_reports_;  // the latest report of each participant (status)
  AnswerKey settled_{0, 0};                  // reports on this step and earlier ones are done with
  std::set<std::string> answered_by_loads_;  // active aero servers whose loads are relayed
  struct ReportFailure {
    Abort abort;
    AnswerKey key;  // the step it answered
  };
  std::optional<ReportFailure> report_failure_;
  // Direct loads routing: (surface, active aero server) for every structure surface; empty when
  // the orchestrator relays them (SWASHPLATE_DIRECT_LOADS=0).
  std::vector<std::pair<std::string, std::string>> loads_from_;
  int lookahead_ = 0;     // ADVANCE commands sent ahead of the step being collected
  int window_ = 1;        // steps per ADVANCE command (step windows; 1: one command per step)
  // The DDS clock (servers' StepReport.done_at) against ours, read together once.
  Clock::time_point clock_anchor_ = Clock::now();
  int64_t dds_anchor_ = dds_time();
  int64_t issued_ = -1;   // the last ADVANCE sent
  struct Issued {
    uint64_t seq;
    Clock::time_point at;
  };
  std::map<int32_t, Issued> issued_at_;  // ADVANCE commands sent and not yet collected
  Clock::time_point level_done_{};       // when the last accepted level was complete
  protocol::TaggedInbox<protocol::SurfaceSample> loads_;
  protocol::TaggedInbox<protocol::SignalSample> signals_in_;
  std::map<std::string, protocol::ChannelDirectory> directories_;
  std::vector<std::string> signal_producers_;
  std::vector<std::pair<std::string, std::size_t>> recorded_;
  struct PendingRecord {
    AnswerKey key{0, 0};          // the answers it records
    std::vector<std::pair<std::string, std::size_t>> awaited;  // reports still to come: server, log column
    std::vector<double> history;  // empty when this level is not recorded (history_interval)
    std::vector<double> log;
    std::vector<double> recording;  // level, time, every channel in recording order; empty: no recording
  };
  std::optional<PendingRecord> pending_;
  const Recording* replay_ = nullptr;
  std::optional<transport::Writer<swashplate_Signals>> player_signals_;
  std::optional<transport::Writer<swashplate_ChannelDirectory>> player_directories_;
  std::vector<std::size_t> played_;  // recording directories of the plant participants
  uint64_t mismatches_ = 0;
  std::size_t compared_channels_ = 0;
  std::string first_mismatch_;
  CsvWriter recording_;
  std::vector<std::string> recording_keys_;
  // Pacing: period = dt / factor (0: unpaced); release of ADVANCE n at pace_t0_ + n period.
  double period_ = 0.0;
  Clock::time_point pace_t0_{};
  struct StepTiming {
    double jitter = 0.0;  // s, actual minus scheduled release
    double margin = 0.0;  // s, next release minus completion
    bool overrun = false;
  };
  StepTiming timing_;
  std::vector<double> jitters_;
  uint64_t overruns_ = 0;
  std::map<std::pair<std::string, int32_t>, dds_time_t> written_;  // (signal key, level) -> source timestamp, ns
  std::vector<std::string> plant_sensors_;        // keys of the non-controller sensor streams
  std::vector<std::string> latency_controllers_;  // controllers with actuators
  std::vector<std::vector<double>> latencies_;    // per controller, s, per ADVANCE
  std::map<std::string, protocol::SignalSample> by_producer_;
  // Unique per run, so that a standing daemon can never take a sample of an earlier run for one
  // of this run (docs/PROTOCOL.md, "Server daemons"); raised within the run by a restore.
  uint32_t epoch_ = freshEpoch();
  uint64_t seq_ = 0;
  int32_t current_step_ = -1;
  int64_t last_accepted_ = -1;
  bool finishing_ = false;
  Clock::time_point run_start_ = Clock::now();
  Clock::time_point last_progress_{};
  std::optional<RunControl> control_;  // last: it watches readers of this object's waiter
};

}  // namespace

int runOrchestrator(const casefile::Case& resolved, const OrchestratorOptions& options, runtime::SignalWatcher& signals,
                    RunMonitor* monitor) {
  Orchestrator orchestrator(resolved, options, signals, monitor);
  const int code = orchestrator.run();
  runtime::printThreadStats(kName);
  return code;
}

}  // namespace swashplate::orchestrator
