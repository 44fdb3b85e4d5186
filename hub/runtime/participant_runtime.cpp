#include "hub/runtime/participant_runtime.hpp"

#include "case.pb.h"
#include "hub/protocol/codec.hpp"
#include "hub/protocol/inbox.hpp"
#include "hub/protocol/layout.hpp"
#include "hub/runtime/node.hpp"
#include "hub/runtime/report_batch.hpp"
#include "hub/runtime/trace.hpp"
#include "hub/runtime/waiter.hpp"
#include "swashplate/schema_hash.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <set>

namespace swashplate::runtime {

namespace {

using namespace std::chrono_literals;
using protocol::Action;
using protocol::Status;

constexpr auto kForever = Clock::time_point::max();

// A step cannot proceed: the message says why; the runtime reports it and carries on.
struct StepFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The process must stop: a signal, or no run configuration within --config-timeout.
struct Stop {
  int exit_code;
  std::string reason;
};
// The current run is over for this server: FINISH while waiting, or its orchestrator was lost.
// A daemon then waits for the next run; with --once the process exits with `exit_code`.
struct RunEnd {
  int exit_code;
  std::string reason;
};

using transport::sameGuid;

class Runtime {
  struct PendingConfig {
    protocol::RunConfig config;
    dds_instance_handle_t writer = 0;  // the orchestrator's RunConfig writer
  };
  struct Command {
    protocol::StepCommand command;
    dds_instance_handle_t writer = 0;
  };
  // Everything of one run, built fresh when it starts and dropped when it ends, so that nothing
  // of one run leaks into the next.
  struct RunState {
    protocol::RunConfig config;
    dds_instance_handle_t config_writer = 0;
    dds_guid_t orchestrator{};  // DDS participant of the run's orchestrator
    uint32_t epoch = 1;
    casefile::Case case_;
    const casefile::Participant* entry = nullptr;
    std::unique_ptr<Server> server;
    std::vector<protocol::Channel> channels;
    std::vector<protocol::Channel> actuator_channels;
    std::map<std::string, std::size_t> station_counts;
    std::string config_error;
    std::vector<std::string> signal_producers;
    std::optional<StepInputs> level0_inputs;
    protocol::TaggedInbox<std::vector<double>> inputs;  // a structure's by "surface|producer", an aero's by surface
    std::set<std::string> direct_loads;  // structure: "surface|producer" routed directly this run (INITIALIZE)
    protocol::TaggedInbox<std::vector<double>> signal_inputs;
    int32_t next_level = -1;  // time level of the inputs the next ADVANCE needs (-1: before INITIALIZE)
    bool orchestrator_lost = false;
    bool finishing = false;
    bool report_matched = false;
  };

 public:
  Runtime(const ServeOptions& o, const ServerFactory& f, SignalWatcher& s)
      : options_(o),
        factory_(f),
        node_(o.domain, o.profile, o.lease, s),
        signals_(node_.signals),
        participant_(node_.participant),
        topics_(node_.topics),
        waiter_(node_.waiter),
        announce_(node_.announce),
        peers_(node_.peers),
        config_reader_(participant_, topics_.run_config, transport::QosProfile::Latched),
        command_reader_(participant_, topics_.step_command, transport::QosProfile::Command),
        report_writer_(participant_, topics_.step_report, transport::QosProfile::Command),
        directory_writer_(participant_, topics_.channel_directory, transport::QosProfile::Latched),
        signal_writer_(participant_, topics_.signals, transport::QosProfile::StepData) {
    if (o.role == "structure") {
      role_ = casefile::STRUCTURE;
      kinematics_writer_.emplace(participant_, topics_.kinematics, transport::QosProfile::StepData);
      coupled_reader_.emplace(participant_, topics_.coupled_loads, transport::QosProfile::StepData);
      // The direct-loads reader exists from the start, like the orchestrator's loads reader: an
      // aero server waits for "N matched readers" before loads(0), and that count is per domain,
      // so with a second run on the domain a reader made only at INITIALIZE could be counted by
      // the other run's readers and miss loads(0) (Ctl.SeveralRunsOnOneDomainNeedRun).
      watchDirectLoads();
    } else if (o.role == "aero") {
      role_ = casefile::AERO;
      kinematics_reader_.emplace(participant_, topics_.kinematics, transport::QosProfile::StepData);
      loads_writer_.emplace(participant_, topics_.loads, transport::QosProfile::StepData);
    } else if (o.role == "control") {
      role_ = casefile::CONTROL;
    } else {
      throw std::runtime_error(fmt::format("serve: unknown role '{}'; expected structure, aero or control", o.role));
    }
    // Signals in: a structure applies the controllers' actuators, a controller reads sensors.
    if (role_ != casefile::AERO) {
      const auto wanted = role_ == casefile::CONTROL ? protocol::ChannelKind::Sensor : protocol::ChannelKind::Actuator;
      signal_reader_.emplace(participant_, topics_.signals, transport::QosProfile::StepData);
      directory_reader_.emplace(participant_, topics_.channel_directory, transport::QosProfile::Latched);
      input_bits_ |= waiter_.watch(signal_reader_->condition(), [this, wanted] {
        signal_reader_->take([&](const swashplate_Signals& sig, const dds_sample_info_t&) {
          if (!run_) return;  // between runs: nothing is this server's input
          auto sample = protocol::decode(sig);
          if (sample.kind == wanted && sample.producer != name())
            run_->signal_inputs.put(sample.producer, sample.tag, std::move(sample.values));
        });
      });
      // Directories outlive a run on the reader side (latched), so a withdrawn one (its producer
      // ended or a daemon's run ended) is forgotten: a later run never sees a stale directory.
      waiter_.watch(directory_reader_->condition(), [this, wanted] {
        directory_reader_->take(
            [&](const swashplate_ChannelDirectory& d, const dds_sample_info_t&) {
              auto dir = protocol::decode(d);
              if (dir.kind == wanted && dir.producer != name()) peer_directories_[dir.producer] = std::move(dir.channels);
            },
            [&](const swashplate_ChannelDirectory& d, const dds_sample_info_t& info) {
              if (info.instance_state != DDS_IST_ALIVE && protocol::decode(d).kind == wanted)
                peer_directories_.erase(d.producer ? d.producer : "");
            });
      });
    }
    waiter_.watch(peers_.condition(), [this] { drainPeers(); });
    waiter_.watch(config_reader_.condition(), [this] {
      config_reader_.take([this](const swashplate_RunConfig& c, const dds_sample_info_t& info) {
        // The one being served is not served again. Any other may be the next run: kept per
        // orchestrator (its writer; the latest of each), since with several runs on the domain
        // the configurations of runs without this server's name arrive too, in any order.
        if (run_ && info.publication_handle == run_->config_writer) return;
        pending_configs_.insert_or_assign(info.publication_handle, PendingConfig{protocol::decode(c), info.publication_handle});
      });
    });
    const auto drain_commands = [this] {
      command_reader_.take([this](const swashplate_StepCommand& c, const dds_sample_info_t& info) {
        commands_.push_back(Command{protocol::decode(c), info.publication_handle});
      });
    };
    command_bit_ = waiter_.watch(command_reader_.condition(), drain_commands);
    // Every command but ADVANCE: what a server waiting for its step's inputs must still hear.
    not_advance_bit_ = waiter_.watch(command_reader_.queryCondition([](const void* sample) {
      return static_cast<const swashplate_StepCommand*>(sample)->action != swashplate_ADVANCE;
    }), drain_commands);
    if (coupled_reader_) {
      input_bits_ |= waiter_.watch(coupled_reader_->condition(), [this] {
        coupled_reader_->take([this](const swashplate_SurfaceLoads& l, const dds_sample_info_t&) {
          if (!run_) return;
          auto sample = protocol::decode(l);
          if (sample.producer == "orchestrator")
            run_->inputs.put(sample.surface + "|orchestrator", sample.tag, std::move(sample.data));
        });
      });
    }
    if (kinematics_reader_) {
      input_bits_ |= waiter_.watch(kinematics_reader_->condition(), [this] {
        kinematics_reader_->take([this](const swashplate_SurfaceKinematics& k, const dds_sample_info_t&) {
          if (!run_) return;
          auto sample = protocol::decode(k);
          run_->inputs.put(sample.surface, sample.tag, std::move(sample.data));
        });
      });
    }
  }

  // Serves run after run (one at a time) until a signal, or one run with --once.
  int run() {
    announce("");
    spdlog::info("{}: serving role {} on DDS domain {}, waiting for a run configuration", name(), options_.role,
                 options_.domain);
    int served = 0;
    for (;;) {
      try {
        awaitConfig(served);
        if (!startRun()) continue;  // a run without this server's name is not ours
        ++served;
        const int code = serveRun();
        endRun();
        if (options_.once) return code;
        spdlog::info("{}: waiting for the next run configuration", name());
      } catch (const Stop& stop) {
        endRun();
        if (stop.exit_code != 0) spdlog::error("{}: {}", name(), stop.reason);
        else spdlog::info("{}: {}", name(), stop.reason);
        return stop.exit_code;
      }
    }
  }

 private:
  const std::string& name() const { return options_.name; }

  void announce(const std::string& model) {
    protocol::publish(announce_, protocol::Announcement{name(), options_.role, model, hostName(), getpid(), kVersion,
                                                        announcedSchemaHash()});
  }

  // Announcements tell which DDS participant serves each name: the readers this server's writers
  // wait for before step 0 are those of the run's named participants (awaitMatched).
  void drainPeers() {
    peers_.take([this](const swashplate_Participant& p, const dds_sample_info_t& info) {
                  if (const auto guid = peers_.writerParticipant(info.publication_handle)) peer_guids_[p.name] = *guid;
                },
                [this](const swashplate_Participant& p, const dds_sample_info_t& info) {
                  if (info.instance_state != DDS_IST_ALIVE) peer_guids_.erase(p.name);
                  // An orchestrator went away: maybe an earlier run's, so check it is this run's.
                  if (info.instance_state != DDS_IST_ALIVE && run_ && std::string_view(p.name) == "orchestrator" &&
                      !config_reader_.writerParticipant(run_->config_writer))
                    run_->orchestrator_lost = true;
                });
  }

  // Throws Stop when the process has to end, RunEnd when the run has, while it waits.
  void checkStop() {
    if (signals_.stopRequested())
      throw Stop{128 + signals_.stopSignal(), fmt::format("stopped by signal {}", signals_.stopSignal())};
    if (run_ && run_->orchestrator_lost && !run_->finishing)
      throw RunEnd{3, "the run's orchestrator was lost (its liveliness lease expired); ending the run"};
  }

  // A run configuration whose orchestrator is still there. `served`: runs served so far.
  void awaitConfig(int served) {
    const auto deadline = options_.config_timeout.count() > 0 ? Clock::now() + options_.config_timeout : kForever;
    const bool got = waiter_.waitUntil(
        [this] {
          checkStop();
          // One that arrived while the last run went on may be from an orchestrator gone since.
          std::erase_if(pending_configs_, [this](const auto& entry) { return !config_reader_.writerParticipant(entry.first); });
          return !pending_configs_.empty();
        },
        deadline);
    if (!got)
      throw Stop{served > 0 ? 0 : 2,
                 fmt::format("no {}run configuration within {} s (is an orchestrator running on domain {}?)",
                             served > 0 ? "further " : "", options_.config_timeout.count(), options_.domain)};
  }

  // Fresh per-run state for a pending configuration that names this server. The others are not
  // this server's runs: each is dropped with a note, and the server keeps waiting when none is
  // left. A configuration that does not parse is served, so that INITIALIZE reports the error.
  bool startRun() {
    std::optional<PendingConfig> chosen;
    for (auto it = pending_configs_.begin(); it != pending_configs_.end() && !chosen;) {
      PendingConfig pending = std::move(it->second);
      it = pending_configs_.erase(it);
      casefile::Case parsed;
      if (parsed.ParseFromString(pending.config.case_pb) &&
          std::none_of(parsed.participants().begin(), parsed.participants().end(),
                       [&](const auto& p) { return p.name() == name(); })) {
        spdlog::info("{}: run '{}' has no participant named '{}'; not serving it", name(), parsed.name(), name());
        continue;
      }
      chosen = std::move(pending);
    }
    if (!chosen) return false;
    PendingConfig pending = std::move(*chosen);
    const auto orchestrator = config_reader_.writerParticipant(pending.writer);
    if (!orchestrator) return false;  // its orchestrator has gone already
    run_ = std::make_unique<RunState>();
    run_->config = std::move(pending.config);
    run_->config_writer = pending.writer;
    run_->orchestrator = *orchestrator;
    run_->epoch = run_->config.epoch;
    run_->inputs.fence(run_->epoch);
    run_->signal_inputs.fence(run_->epoch);
    // Commands left from an earlier run are not this one's.
    std::erase_if(commands_, [&](const Command& c) { return !fromThisRun(c); });
    spdlog::info("{}: serving run '{}' (epoch {})", name(), run_->config.run, run_->epoch);
    configure();
    return true;
  }

  // Until FINISH, or until the run's orchestrator is lost. Returns the exit code for --once.
  int serveRun() {
    try {
      return commandLoop();
    } catch (const RunEnd& end) {
      if (end.exit_code != 0) spdlog::error("{}: {}", name(), end.reason);
      else spdlog::info("{}: {}", name(), end.reason);
      // A FINISH that cut a wait short still gets its report: the orchestrator counts them.
      for (const Command& c : commands_)
        if (c.command.action == Action::Finish && fromThisRun(c)) {
          run_->finishing = true;
          report(c.command, Status::Ok, "", 0.0);
          flushReports();
          break;
        }
      return end.exit_code;
    }
  }

  // Withdraws this run's channel directories (a later run must not see them) and drops the state.
  void endRun() {
    if (!run_) return;
    try {
      protocol::withdraw(directory_writer_, name(), protocol::ChannelKind::Sensor);
      if (role_ == casefile::CONTROL) protocol::withdraw(directory_writer_, name(), protocol::ChannelKind::Actuator);
      announce("");
    } catch (const std::exception& e) {
      spdlog::warn("{}: ending the run: {}", name(), e.what());
    }
    std::erase_if(commands_, [&](const Command& c) { return fromThisRun(c); });
    run_.reset();
  }

  // A command belongs to the run being served when its writer is in the run's orchestrator, the
  // DDS participant that published the run's configuration (epochs alone could repeat).
  bool fromThisRun(const Command& c) {
    if (!run_) return false;
    auto it = writer_participants_.find(c.writer);
    if (it == writer_participants_.end()) {
      const auto guid = command_reader_.writerParticipant(c.writer);
      if (!guid) return false;  // gone: not this run's, which is still going
      it = writer_participants_.emplace(c.writer, *guid).first;
    }
    return sameGuid(it->second, run_->orchestrator);
  }

  // Any problem here is reported as FAILED on INITIALIZE, so the orchestrator names this server.
  void configure() {
    try {
      if (run_->config.schema_hash != announcedSchemaHash())
        throw std::runtime_error(fmt::format("schema hash mismatch: this server has {}, the run has {}; run the same "
                                             "swashplate build on every host",
                                             announcedSchemaHash(), run_->config.schema_hash));
      if (!run_->case_.ParseFromString(run_->config.case_pb)) throw std::runtime_error("run configuration: case does not parse");
      const auto& ps = run_->case_.participants();
      const auto it = std::find_if(ps.begin(), ps.end(), [&](const auto& p) { return p.name() == name(); });
      if (it == ps.end()) throw std::runtime_error(fmt::format("the case '{}' has no participant named '{}'", run_->case_.name(), name()));
      run_->entry = &*it;
      if (roleName(run_->entry->role()) != options_.role)
        throw std::runtime_error(fmt::format("participant '{}' has role {} in the case, but this server serves {}",
                                             name(), roleName(run_->entry->role()), options_.role));
      // Announce again with the model now known (the manifest and observers read it).
      announce(run_->entry->model());
      run_->server = factory_(run_->case_, *run_->entry);
      run_->channels = run_->server->sensorChannels();
      run_->actuator_channels = run_->server->actuatorChannels();
      protocol::publish(directory_writer_, protocol::ChannelDirectory{name(), protocol::ChannelKind::Sensor, run_->channels});
      if (role_ == casefile::CONTROL)
        protocol::publish(directory_writer_,
                          protocol::ChannelDirectory{name(), protocol::ChannelKind::Actuator, run_->actuator_channels});
      for (const auto& s : run_->case_.surfaces()) run_->station_counts[s.name()] = static_cast<std::size_t>(s.stations_size());
    } catch (const std::exception& e) {
      run_->config_error = e.what();
      spdlog::error("{}: {}", name(), run_->config_error);
      // The orchestrator waits for every directory before INITIALIZE; an empty one lets it get
      // there, where this server reports FAILED with the reason instead of timing out unnamed.
      run_->channels.clear();
      run_->actuator_channels.clear();
      protocol::publish(directory_writer_, protocol::ChannelDirectory{name(), protocol::ChannelKind::Sensor, {}});
      if (role_ == casefile::CONTROL)
        protocol::publish(directory_writer_, protocol::ChannelDirectory{name(), protocol::ChannelKind::Actuator, {}});
    }
  }

  const std::string& announcedSchemaHash() const {
    static const std::string built = kSchemaHash;
    return options_.schema_hash_override.empty() ? built : options_.schema_hash_override;
  }

  // The participants of this run with `role` that the command expects to answer (a replay runs
  // only the controllers: its plant is the orchestrator).
  std::vector<std::string> expectedWithRole(const protocol::StepCommand& cmd, casefile::Role role) const {
    std::vector<std::string> names;
    for (const auto& p : run_->case_.participants())
      if (p.role() == role && std::find(cmd.expected.begin(), cmd.expected.end(), p.name()) != cmd.expected.end())
        names.push_back(p.name());
    return names;
  }

  // Reliable delivery to a reader starts once the writer has matched it, so before step 0 every
  // writer waits until it is matched with a reader of each participant that needs its samples:
  // `names` (by their announcements) and, with `orchestrator`, the run's orchestrator. Counting
  // matched readers instead is wrong with a second run on the domain (hub/transport/matching.hpp).
  template <class W>
  void awaitMatched(const W& writer, const std::vector<std::string>& names, bool orchestrator) {
    const double timeout = run_->case_.coupling().startup_timeout() > 0 ? run_->case_.coupling().startup_timeout() : 30.0;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    std::vector<std::string> missing;
    const auto unmatched = [&] {
      missing.clear();
      const auto matched = writer.matchedParticipants();
      if (orchestrator && !transport::coversAll(matched, {run_->orchestrator})) missing.push_back("orchestrator");
      for (const auto& n : names) {
        const auto it = peer_guids_.find(n);
        if (it == peer_guids_.end())
          missing.push_back(n + " (not announced)");
        else if (!transport::coversAll(matched, {it->second}))
          missing.push_back(n);
      }
      return !missing.empty();
    };
    const bool ok = waiter_.waitUntil(
        [&] {
          checkStop();
          return !unmatched();
        },
        deadline, 5ms);
    if (!ok)
      throw StepFailure(fmt::format("writer on {} has no matched reader of {} within {} s", writer.topicName(),
                                    fmt::join(missing, ", "), timeout));
  }

  // Direct loads routing (docs/PROTOCOL.md): a structure reads the aero servers' SurfaceLoads
  // itself. The reader is made when the server starts (constructor) and kept for every run of a
  // daemon; each run takes only what its own INITIALIZE routes (a relayed run's structure drops
  // the aero's loads this reader still receives).
  void watchDirectLoads() {
    direct_loads_reader_.emplace(participant_, topics_.loads, transport::QosProfile::StepData);
    input_bits_ |= waiter_.watch(direct_loads_reader_->condition(), [this] {
      direct_loads_reader_->take([this](const swashplate_SurfaceLoads& l, const dds_sample_info_t&) {
        if (!run_) return;
        auto sample = protocol::decode(l);
        std::string key = sample.surface + "|" + sample.producer;
        if (run_->direct_loads.count(key)) run_->inputs.put(key, sample.tag, std::move(sample.data));
      });
    });
  }

  // The SurfaceLoads readers an aero server waits for before it publishes loads(0): the
  // orchestrator's when one of its surfaces is relayed, every structure's direct reader when the
  // run reads one of its surfaces from it directly.
  // An aero server's loads go to the orchestrator (relayed) and/or straight to the structures.
  void awaitLoadsReaders(const protocol::StepCommand& cmd) {
    bool relayed = false, direct = false;
    for (const auto& s : run_->entry->surfaces()) {
      const std::string& producer = cmd.loadsProducer(s);
      if (producer == "orchestrator") relayed = true;
      if (producer == name()) direct = true;
    }
    awaitMatched(*loads_writer_, direct ? expectedWithRole(cmd, casefile::STRUCTURE) : std::vector<std::string>{}, relayed);
  }

  int commandLoop() {
    for (;;) {
      waiter_.waitUntil(
          [this] {
            checkStop();
            // An ADVANCE left undrained while this server slept on its inputs (below).
            if (commands_.empty() && nextInputsReady()) waiter_.drain(command_bit_);
            return !commands_.empty();
          },
          kForever, 250ms, [this] { return commandWakeMask(); });
      const Command next = std::move(commands_.front());
      commands_.pop_front();
      const protocol::StepCommand& cmd = next.command;
      trace(name().c_str(), "command", cmd.tag.step);
      if (std::find(cmd.expected.begin(), cmd.expected.end(), name()) == cmd.expected.end()) continue;
      if (!fromThisRun(next)) {
        refuseForeign(next);
        continue;
      }
      if (cmd.tag.epoch < run_->epoch) continue;  // fenced off
      if (cmd.action == Action::Finish) {
        run_->finishing = true;
        if (run_->server) run_->server->finish();
        report(cmd, Status::Ok, "", 0.0);
        flushReports();
        spdlog::info("{}: run '{}' finished", name(), run_->config.run);
        return 0;
      }
      execute(cmd);
    }
  }

  // What may wake a server waiting for its next command. Inputs never: it cannot use them yet,
  // and they stay in their readers. A serial aero or control server, whose inputs are produced in
  // response to the same ADVANCE (kinematics(n+1), sensors(n+1)), sleeps instead on those inputs
  // and on every command but ADVANCE (FINISH, ...), since the ADVANCE arrives long before the
  // inputs it needs and waking for it alone would be a second wake-up per step; once the inputs
  // are in, any command wakes it (DDS does not order topics: the ADVANCE may still come last).
  Waiter::Mask commandWakeMask() const {
    const Waiter::Mask base = Waiter::kAll & ~input_bits_ & ~not_advance_bit_;
    if (!respondsToAdvance() || nextInputsReady()) return base;
    return (base & ~command_bit_) | not_advance_bit_ | input_bits_;
  }

  // Serial aero and control: this step's inputs come from other servers' answers to the ADVANCE.
  bool respondsToAdvance() const {
    return run_ && run_->next_level >= 0 && !isStructure() && run_->case_.coupling().scheme() != casefile::PARALLEL;
  }

  bool nextInputsReady() const {
    if (!respondsToAdvance()) return false;
    const protocol::TagKey want{run_->epoch, run_->next_level, 0};
    const auto& surfaces = run_->entry->surfaces();
    return std::all_of(surfaces.begin(), surfaces.end(), [&](const std::string& s) { return run_->inputs.has(s, want); }) &&
           std::all_of(run_->signal_producers.begin(), run_->signal_producers.end(),
                       [&](const std::string& p) { return run_->signal_inputs.has(p, want); });
  }

  // A step window (ADVANCE covering several steps): each step in order, as soon as its inputs
  // are in, its OK report held and the held ones written as one when the window ends (or by the
  // batch's flusher, or before any other report). A failed step ends the window: the steps
  // after it wait for inputs that never come, and FINISH ends that.
  void execute(const protocol::StepCommand& cmd) {
    if (cmd.action != Action::Advance || cmd.steps <= 1) {
      executeStep(cmd, false);
      return;
    }
    protocol::StepCommand step = cmd;
    step.steps = 1;
    for (int32_t i = 0; i < cmd.steps; ++i) {
      step.tag.step = cmd.tag.step + i;
      // t_m = t_0 + m dt from the step index, as the orchestrator computes it (bit for bit).
      step.time = i == 0 ? cmd.time
                         : run_->case_.time().start() + static_cast<double>(step.tag.step) * run_->case_.time().dt();
      if (!executeStep(step, true)) return;
    }
    reports_.flush();  // the window's reports, one sample
  }

  // One step; `hold`: an OK report waits in the batch (a step of a window). False when the step
  // failed.
  bool executeStep(const protocol::StepCommand& cmd, bool hold) {
    const auto t0 = Clock::now();
    try {
      if (!run_->config_error.empty()) throw StepFailure(run_->config_error);
      std::optional<Produced> produced;
      switch (cmd.action) {
        case Action::Initialize:
          produced = initialize(cmd);
          run_->next_level = 1;  // ADVANCE 0 comes next
          break;
        case Action::Advance:
          produced = advance(cmd);
          run_->next_level = cmd.tag.step + 2;
          break;
        case Action::Checkpoint:
          run_->server->checkpoint({});
          break;
        case Action::Restore:
          run_->server->restore({});
          break;
        default:
          throw NotSupported(fmt::format("{} is not supported by this build", protocol::toString(cmd.action)));
      }
      const double wall = seconds(Clock::now() - t0);
      // Order by who waits: surface data first (an aero server waits for the structure's
      // kinematics; the orchestrator takes an aero server's loads as its answer and its report,
      // which only carries the wall time, after them, off the critical path), then actuators
      // (the structure waits for them), the report, and sensors.
      if (produced) publishSurfaces(*produced);
      if (produced) publishActuators(*produced);
      const int64_t done = dds_time();
      if (hold)
        reports_.hold(protocol::StepReport{name(), cmd.tag, cmd.action, Status::Ok, {}, wall, "", {}, {}}, done);
      else
        report(cmd, Status::Ok, "", wall, done);
      if (produced) publishSignals(*produced);
      return true;
    } catch (const Stop&) {
      throw;
    } catch (const NotSupported& e) {
      report(cmd, Status::NotSupported, e.what(), seconds(Clock::now() - t0));
    } catch (const std::exception& e) {
      spdlog::error("{}: {} step {} failed: {}", name(), protocol::toString(cmd.action), cmd.tag.step, e.what());
      report(cmd, Status::Failed, e.what(), seconds(Clock::now() - t0));
    }
    return false;
  }

  static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

  bool isStructure() const { return role_ == casefile::STRUCTURE; }

  // The participants whose signals this server consumes: a controller reads every other
  // participant's sensors, a structure every controller's actuators. Known from the directories.
  std::vector<std::string> signalProducers() const {
    std::vector<std::string> producers;
    for (const auto& p : run_->case_.participants()) {
      if (p.name() == name()) continue;
      const bool wanted = role_ == casefile::CONTROL ? p.role() != casefile::CONTROL
                                                     : role_ == casefile::STRUCTURE && p.role() == casefile::CONTROL;
      if (!wanted) continue;
      const auto it = peer_directories_.find(p.name());
      if (it != peer_directories_.end() && !it->second.empty()) producers.push_back(p.name());
    }
    return producers;
  }

  // Waits for the directories of every participant whose signals this server consumes, then
  // hands them to the model once.
  void connectSignals() {
    if (role_ == casefile::AERO) {
      run_->server->connect({}, {});
      return;
    }
    std::vector<std::string> expected;
    for (const auto& p : run_->case_.participants())
      if (p.name() != name() && (role_ == casefile::CONTROL ? p.role() != casefile::CONTROL : p.role() == casefile::CONTROL))
        expected.push_back(p.name());
    const double timeout = run_->case_.coupling().startup_timeout() > 0 ? run_->case_.coupling().startup_timeout() : 30.0;
    const bool ok = waiter_.waitUntil(
        [&] {
          checkStop();
          return std::all_of(expected.begin(), expected.end(), [&](const auto& e) { return peer_directories_.count(e) != 0; });
        },
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout)));
    if (!ok) throw StepFailure("channel directories of the signal producers did not arrive in time");
    Directories dirs;
    for (const auto& e : expected) dirs[e] = peer_directories_.at(e);
    if (role_ == casefile::CONTROL)
      run_->server->connect(dirs, {});
    else
      run_->server->connect({}, dirs);
    run_->signal_producers = signalProducers();
  }

  // What a step produced, validated, waiting to be published.
  struct Produced {
    protocol::Tag tag;
    double time;
    StepOutputs outputs;
  };

  Produced initialize(const protocol::StepCommand& cmd) {
    if (role_ == casefile::STRUCTURE) {
      for (const auto& [surface, producer] : cmd.loads_from) run_->direct_loads.insert(surface + "|" + producer);
      awaitMatched(*kinematics_writer_, expectedWithRole(cmd, casefile::AERO), false);
    }
    if (role_ == casefile::AERO) awaitLoadsReaders(cmd);
    // Sensors go to the orchestrator and every controller; actuators to it and the structures.
    // Matching is per topic, not per kind: wait for each of them by name (our own reader, when
    // we have one, is matched at once), or a volatile sample written before a remote reader
    // matched never reaches it (seen under load: a controller waiting forever for sensors(0)).
    if (!run_->channels.empty() || !run_->actuator_channels.empty()) {
      auto readers = expectedWithRole(cmd, casefile::STRUCTURE);
      for (auto& c : expectedWithRole(cmd, casefile::CONTROL)) readers.push_back(std::move(c));
      awaitMatched(signal_writer_, readers, true);
    }
    connectSignals();
    // The structure starts from its own initial state; aero and control need level 0 inputs.
    StepInputs in = isStructure() ? StepInputs{0, cmd.time, {}, {}} : gatherInputs(cmd, 0, cmd.time);
    StepOutputs out;
    run_->server->initialize(in, out);
    return validated(cmd, 0, cmd.time, std::move(out));
  }

  Produced advance(const protocol::StepCommand& cmd) {
    const int32_t n = cmd.tag.step;
    // Serial: aero and control see the structure's new state; parallel: all work from level n.
    const int32_t level = (!isStructure() && cmd.scheme == protocol::Scheme::Serial) ? n + 1 : n;
    const double level_time = level == n ? cmd.time : cmd.time + cmd.dt;
    const StepInputs in = gatherInputs(cmd, level, level_time);
    trace(name().c_str(), "inputs", n);
    StepOutputs out;
    run_->server->advance(StepContext{cmd.tag, cmd.time, cmd.dt, cmd.scheme}, in, out);
    trace(name().c_str(), "computed", n);
    return validated(cmd, n + 1, cmd.time + cmd.dt, std::move(out));
  }

  // Structure: the loads of its surfaces (from the producer the command names, or the
  // orchestrator's coupled loads) and the controllers' actuators; aero: kinematics of the
  // surfaces it loads; control: the sensors of every other participant.
  StepInputs gatherInputs(const protocol::StepCommand& cmd, int32_t level, double time) {
    // Parallel step 0 reads the level-0 inputs again, which INITIALIZE already consumed.
    if (level == 0 && run_->level0_inputs) return *run_->level0_inputs;
    StepInputs in{level, time, {}, {}};
    const protocol::TagKey want{run_->epoch, level, 0};
    const auto& surfaces = run_->entry->surfaces();
    std::vector<std::string> keys;
    for (const auto& s : surfaces) keys.push_back(isStructure() ? s + "|" + cmd.loadsProducer(s) : s);
    // Commands that come meanwhile wait in their reader (with lookahead the next ADVANCE is
    // already on its way); only one that ends the run (FINISH, ...) wakes this wait.
    const bool ok = waiter_.waitUntil(
        [&] {
          checkStop();
          if (finishRequested()) throw RunEnd{0, "FINISH arrived while waiting for inputs; ending the run"};
          return std::all_of(keys.begin(), keys.end(), [&](const std::string& k) { return run_->inputs.has(k, want); }) &&
                 std::all_of(run_->signal_producers.begin(), run_->signal_producers.end(),
                             [&](const std::string& p) { return run_->signal_inputs.has(p, want); });
        },
        kForever, 250ms, [this] { return Waiter::kAll & ~command_bit_; });
    (void)ok;
    for (const auto& p : run_->signal_producers) {
      auto values = *run_->signal_inputs.take(p, want);
      const auto& dir = peer_directories_.at(p);
      if (values.size() != dir.size())
        throw StepFailure(fmt::format("signals of '{}' at step {} have {} values for {} channels", p, level,
                                      values.size(), dir.size()));
      for (std::size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i]))
          throw StepFailure(fmt::format("signal '{}.{}' at step {} is {}", p, dir[i].name, level, values[i]));
      in.signals.emplace(p, std::move(values));
    }
    run_->signal_inputs.consumedBefore(level);
    std::size_t key = 0;
    for (const std::string& s : surfaces) {
      auto data = *run_->inputs.take(keys[key++], want);
      const std::size_t stride = isStructure() ? protocol::loads::kStride : protocol::kinematics::kStride;
      checkNodeData("input", s, data, stride, level);
      in.surfaces.emplace(s, std::move(data));
    }
    run_->inputs.consumedBefore(level);
    if (level == 0) run_->level0_inputs = in;  // only parallel step 0 asks for a level again
    return in;
  }

  // A FINISH of this run for this server: another run's orchestrator on the same domain sends its
  // own FINISH (seen when two runs share a domain, tests/integration/ctl_test.cpp).
  bool finishRequested() {
    return std::any_of(commands_.begin(), commands_.end(), [this](const Command& c) {
      const auto& expected = c.command.expected;
      return c.command.action == Action::Finish && std::find(expected.begin(), expected.end(), name()) != expected.end() &&
             fromThisRun(c);
    });
  }

  void checkNodeData(const char* what, const std::string& surface, const std::vector<double>& data, std::size_t stride,
                     int32_t level) const {
    const auto it = run_->station_counts.find(surface);
    const std::size_t expected = (it == run_->station_counts.end() ? 0 : it->second) * stride;
    if (data.size() != expected)
      throw StepFailure(fmt::format("{} of surface '{}' at step {} has {} values; the case has {} stations x {} = {}",
                                    what, surface, level, data.size(), expected / stride, stride, expected));
    for (std::size_t i = 0; i < data.size(); ++i)
      if (!std::isfinite(data[i]))
        throw StepFailure(fmt::format("{} of surface '{}' at step {}: station {} value {} is {}", what, surface, level,
                                      i / stride, i % stride, data[i]));
  }

  // Every surface present with the case's station count, every value finite.
  Produced validated(const protocol::StepCommand& cmd, int32_t level, double time, StepOutputs out) const {
    const std::size_t stride = isStructure() ? protocol::kinematics::kStride : protocol::loads::kStride;
    for (const auto& s : run_->entry->surfaces()) {
      const auto it = out.surfaces.find(s);
      if (it == out.surfaces.end())
        throw StepFailure(fmt::format("model {} produced no data for surface '{}'", run_->server->model(), s));
      checkNodeData("output", s, it->second, stride, level);
    }
    if (out.actuators.size() != run_->actuator_channels.size())
      throw StepFailure(fmt::format("model {} produced {} actuator values for {} channels", run_->server->model(),
                                    out.actuators.size(), run_->actuator_channels.size()));
    for (std::size_t i = 0; i < out.actuators.size(); ++i)
      if (!std::isfinite(out.actuators[i]))
        throw StepFailure(fmt::format("actuator '{}' at step {} is {}", run_->actuator_channels[i].name, level, out.actuators[i]));
    if (out.sensors.size() != run_->channels.size())
      throw StepFailure(fmt::format("model {} produced {} sensor values for {} channels", run_->server->model(),
                                    out.sensors.size(), run_->channels.size()));
    for (std::size_t i = 0; i < out.sensors.size(); ++i)
      if (!std::isfinite(out.sensors[i]))
        throw StepFailure(fmt::format("sensor '{}' at step {} is {}", run_->channels[i].name, level, out.sensors[i]));
    return Produced{protocol::Tag{run_->epoch, level, 0, cmd.tag.seq}, time, std::move(out)};
  }

  void publishSurfaces(const Produced& p) {
    if (role_ == casefile::CONTROL) return;
    for (const auto& s : run_->entry->surfaces()) {
      const protocol::SurfaceView sample{s, name(), p.tag, p.time, p.outputs.surfaces.at(s)};
      if (isStructure())
        protocol::publishKinematics(*kinematics_writer_, sample);
      else
        protocol::publishLoads(*loads_writer_, sample);
    }
    trace(name().c_str(), "published", p.tag.step - 1);
  }

  void publishSignals(const Produced& p) {
    if (run_->channels.empty()) return;
    protocol::publish(signal_writer_,
                      protocol::SignalSample{name(), protocol::ChannelKind::Sensor, p.tag, p.time, p.outputs.sensors});
  }

  void publishActuators(const Produced& p) {
    if (run_->actuator_channels.empty()) return;
    protocol::publish(signal_writer_,
                      protocol::SignalSample{name(), protocol::ChannelKind::Actuator, p.tag, p.time, p.outputs.actuators});
  }

  // Any held (batched) reports go first: the orchestrator reads every server's reports in order.
  // `done`: when the step was done (DDS clock, StepReport.done_at), 0 for none.
  void report(const protocol::StepCommand& cmd, Status status, const std::string& message, double wall, int64_t done = 0) {
    reports_.flush();
    if (!run_->report_matched) {
      // The orchestrator matched our reader before it sent a command, but our report writer may
      // not have matched its reader yet (discovery is per endpoint).
      waiter_.waitUntil([this] { return transport::coversAll(report_writer_.matchedParticipants(), {run_->orchestrator}); },
                        Clock::now() + 10s, 5ms);
      run_->report_matched = true;
    }
    protocol::publish(report_writer_, protocol::StepReport{name(), cmd.tag, cmd.action, status, {}, wall, message, {},
                                                           done != 0 ? std::vector<int64_t>{done} : std::vector<int64_t>{}});
    trace(name().c_str(), "reported", cmd.tag.step);
  }

  // One run at a time: another orchestrator's INITIALIZE naming this server gets a FAILED report
  // saying who it serves, so that run stops naming the busy server instead of timing out.
  void refuseForeign(const Command& c) {
    if (c.command.action != Action::Initialize || !run_) return;
    const std::string why = fmt::format("busy: serving run '{}' (epoch {}); start this run after that one has ended",
                                        run_->config.run, run_->epoch);
    spdlog::warn("{}: refused another orchestrator's run: {}", name(), why);
    protocol::publish(report_writer_,
                      protocol::StepReport{name(), c.command.tag, c.command.action, Status::Failed, {}, 0.0, why, {}, {}});
  }

  // A reliable writer delivers what it wrote before its participant is deleted only if the reader
  // acknowledged it: wait for that, bounded, so FINISH reports are not lost on exit.
  void flushReports() { (void)dds_wait_for_acks(report_writer_.handle(), DDS_SECS(2)); }

  const ServeOptions& options_;
  const ServerFactory& factory_;
  Node node_;
  SignalWatcher& signals_;
  const transport::DomainParticipant& participant_;
  const protocol::Topics& topics_;
  Waiter& waiter_;
  const transport::Writer<swashplate_Participant>& announce_;
  transport::Reader<swashplate_Participant>& peers_;
  std::map<std::string, dds_guid_t> peer_guids_;  // announced name -> its DDS participant
  transport::Reader<swashplate_RunConfig> config_reader_;
  transport::Reader<swashplate_StepCommand> command_reader_;
  transport::Writer<swashplate_StepReport> report_writer_;
  transport::Writer<swashplate_ChannelDirectory> directory_writer_;
  transport::Writer<swashplate_Signals> signal_writer_;
  // Held OK reports of a step window, written within kMaxReportHold at the latest (after the
  // report writer: the flusher thread stops before the writer goes).
  static constexpr auto kMaxReportHold = std::chrono::milliseconds(10);
  ReportBatch reports_{[this](const protocol::StepReport& r) {
                         protocol::publish(report_writer_, r);
                         trace(name().c_str(), "reported", r.tag.step);
                       },
                       kMaxReportHold};
  std::optional<transport::Writer<swashplate_SurfaceKinematics>> kinematics_writer_;
  std::optional<transport::Reader<swashplate_SurfaceLoads>> coupled_reader_;
  std::optional<transport::Reader<swashplate_SurfaceLoads>> direct_loads_reader_;  // structure, direct routing
  std::optional<transport::Reader<swashplate_SurfaceKinematics>> kinematics_reader_;
  std::optional<transport::Writer<swashplate_SurfaceLoads>> loads_writer_;
  std::optional<transport::Reader<swashplate_Signals>> signal_reader_;
  std::optional<transport::Reader<swashplate_ChannelDirectory>> directory_reader_;
  casefile::Role role_ = casefile::ROLE_UNSPECIFIED;

  // Across runs: what the readers hold until a run asks for it.
  std::map<dds_instance_handle_t, PendingConfig> pending_configs_;  // by the orchestrator's RunConfig writer
  std::deque<Command> commands_;
  std::map<dds_instance_handle_t, dds_guid_t> writer_participants_;  // command writer -> its DDS participant
  std::map<std::string, std::vector<protocol::Channel>> peer_directories_;

  std::unique_ptr<RunState> run_;
  Waiter::Mask input_bits_ = 0;       // the readers of this server's step inputs
  Waiter::Mask command_bit_ = 0;      // every command
  Waiter::Mask not_advance_bit_ = 0;  // every command but ADVANCE
};

}  // namespace

int serve(const ServeOptions& options, const ServerFactory& factory, SignalWatcher& signals) {
  Runtime runtime(options, factory, signals);
  const int code = runtime.run();
  printThreadStats(options.name.c_str());
  return code;
}

}  // namespace swashplate::runtime
