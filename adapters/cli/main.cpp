// swashplate: `run CASE`, `replay CASE --recording FILE`, `serve ROLE`, `check CASE`, `analyze CASE`,
// `ctl ACTION`, `version`.
#include "adapters/cli/analyze.hpp"
#include "adapters/models.hpp"
#include "case.pb.h"
#include "hub/case/case_files.hpp"
#include "hub/case/case_loader.hpp"
#include "hub/case/case_validation.hpp"
#include "hub/launcher/launcher.hpp"
#include "hub/orchestrator/ctl_client.hpp"
#include "hub/orchestrator/orchestrator.hpp"
#include "hub/orchestrator/recording.hpp"
#include "hub/runtime/node.hpp"
#include "hub/runtime/participant_runtime.hpp"
#include "swashplate/schema_hash.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

namespace {

using namespace swashplate;

constexpr int kExitBadInput = 2;

std::string selfExe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("swashplate") : p.string();
}

void setUpLogging(const std::string& who, bool verbose) {
  auto logger = spdlog::stderr_color_mt(who);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
}

// Loads, fills defaults and validates; prints every problem and returns nullopt on bad input.
std::optional<cases::LoadedCase> loadValid(const std::string& path) {
  try {
    auto loaded = cases::loadCase(path);
    cases::inlineReferencedFiles(loaded);
    cases::applyDefaults(loaded.value);
    cases::requireValid(loaded, adapters::modelInfo);
    return loaded;
  } catch (const cases::CaseInvalid& e) {
    std::cerr << e.what() << (std::string(e.what()).ends_with('\n') ? "" : "\n");
    std::cerr << fmt::format("{}: invalid case ({} problem{})\n", path, e.diagnostics().size(),
                             e.diagnostics().size() == 1 ? "" : "s");
    return std::nullopt;
  }
}

// Replay needs a recording of this plant with every stream the case's participants publish; the
// controllers' own channels are checked once they publish their directories (exit 2 as well).
std::optional<orchestrator::Recording> loadRecording(const std::string& file, const casefile::Case& c) {
  try {
    auto r = orchestrator::readRecording(file);
    const std::string plant = cases::plantHash(c);
    if (r.header.plant_hash != plant)
      throw orchestrator::RecordingError(fmt::format(
          "{}: recorded from another plant: its plant_hash is {}, the case '{}' gives {} (the hash covers the case "
          "without its controllers' settings, pacing, deadlines, outputs and transport)",
          file, r.header.plant_hash, c.name(), plant));
    if (std::none_of(c.participants().begin(), c.participants().end(),
                     [](const auto& p) { return p.role() == casefile::CONTROL; }))
      throw orchestrator::RecordingError(fmt::format("case '{}' has no control participant to replay into", c.name()));
    for (const auto& p : c.participants())
      if (p.role() != casefile::CONTROL && r.find(p.name(), protocol::ChannelKind::Sensor) < 0)
        throw orchestrator::RecordingError(
            fmt::format("{}: no '# directory: {} sensor' line for participant '{}' of the case", file, p.name(), p.name()));
    const auto steps = std::llround(std::ceil((c.time().end() - c.time().start()) / c.time().dt() - 1e-9));
    if (r.lastLevel() > steps)
      throw orchestrator::RecordingError(fmt::format("{}: {} time levels, the case's time window has only {}", file,
                                                     r.lastLevel() + 1, steps + 1));
    return r;
  } catch (const orchestrator::RecordingError& e) {
    std::cerr << e.what() << "\n";
    return std::nullopt;
  }
}

int runCase(const std::string& path, const std::string& output, std::optional<uint32_t> domain_override,
            std::string profile, bool quiet, const std::string& recording_file = "") {
  auto loaded = loadValid(path);
  if (!loaded) return kExitBadInput;
  // `--output` goes into the case itself, so that the resolved case, its hash and every server
  // (e.g. one writing VTK files next to the histories) agree on where the run's outputs are.
  // A replay writes beside the recorded run by default, never over it.
  if (!output.empty())
    loaded->value.mutable_output()->set_directory(output);
  else if (!recording_file.empty())
    loaded->value.mutable_output()->set_directory(loaded->value.output().directory() + "-replay");
  const casefile::Case& c = loaded->value;
  std::optional<orchestrator::Recording> recording;
  if (!recording_file.empty()) {
    recording = loadRecording(recording_file, c);
    if (!recording) return kExitBadInput;
  }
  const uint32_t domain = domain_override.value_or(c.transport().domain());
  if (domain > 230) {
    std::cerr << fmt::format("--domain {}: expected a DDS domain id in 0..230\n", domain);
    return kExitBadInput;
  }
  if (profile.empty()) profile = c.transport().profile();
  const auto lease = std::chrono::milliseconds(std::llround(c.coupling().liveliness_lease() * 1000.0));
  // Children and this process share the participant lease through the profile's variable.
  setenv("SWASHPLATE_DDS_LEASE", fmt::format("{} ms", lease.count()).c_str(), 1);

  runtime::SignalWatcher signals;
  launcher::Launcher launcher(signals);
  std::vector<launcher::ServerLaunch> servers;
  const std::string exe = selfExe();
  for (const auto& p : c.participants()) {
    if (p.launch() == casefile::EXTERNAL) continue;
    if (recording && p.role() != casefile::CONTROL) continue;  // the recording plays the plant
    servers.push_back({p.name(), {exe, "serve", runtime::roleName(p.role()), "--name", p.name(), "--domain", std::to_string(domain),
                                  "--dds-profile", profile, "--lease-ms", std::to_string(lease.count()),
                                  "--config-timeout", "60", "--once"}});
  }
  orchestrator::OrchestratorOptions options;
  options.output_dir = std::filesystem::path(c.output().directory());
  options.domain = domain;
  options.profile = profile;
  options.lease = lease;
  options.progress = !quiet;
  options.resolved_case = cases::resolvedText(c);
  options.case_hash = cases::caseHash(c);
  options.plant_hash = cases::plantHash(c);
  options.replay = recording ? &*recording : nullptr;
  int code = 1;
  try {
    launcher.start(servers);
    code = orchestrator::runOrchestrator(c, options, signals, &launcher);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    code = 1;
  }
  // After FINISH the servers exit by themselves; after a failure they may be stuck, so wait less.
  const bool clean = code == 0 || code == orchestrator::kExitStoppedByCtl;
  launcher.stopAll(clean ? std::chrono::seconds(5) : std::chrono::seconds(2));
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread exists: signals go to the watcher thread only (hub/runtime/signals.hpp).
  runtime::SignalWatcher::blockSignals();

  CLI::App app{"swashplate: distributed aeroelastic co-simulation hub"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging");

  std::string case_path, output, profile;
  std::optional<uint32_t> domain;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run a case: start the orchestrator and its servers on this host");
  run->add_option("case", case_path, "case file (protobuf text, see idl/case.proto)")->required();
  run->add_option("-o,--output", output, "output folder (default: the case's output.directory)");
  run->add_option("--domain", domain, "DDS domain id, overrides the case");
  run->add_option("--dds-profile", profile, "loopback, lan, or a Cyclone DDS XML file; overrides the case");
  run->add_flag("-q,--quiet", quiet, "no progress lines");

  std::string recording_file;
  auto* replay = app.add_subcommand("replay",
                                    "replay a closed-loop recording into the case's controllers (no plant servers) and "
                                    "compare their outputs bit for bit: exit 0 identical, 1 different, 2 bad input");
  replay->add_option("case", case_path, "case file whose controllers are replayed")->required();
  replay->add_option("--recording", recording_file, "recording.csv of a `swashplate run` of this plant")->required();
  replay->add_option("-o,--out,--output", output, "output folder (default: the case's output.directory + \"-replay\")");
  replay->add_option("--domain", domain, "DDS domain id, overrides the case");
  replay->add_option("--dds-profile", profile, "loopback, lan, or a Cyclone DDS XML file; overrides the case");
  replay->add_flag("-q,--quiet", quiet, "no progress lines");

  auto* check = app.add_subcommand("check", "validate a case without running it");
  check->add_option("case", case_path, "case file")->required();

  std::string analyze_participant;
  auto* analyze = app.add_subcommand("analyze", "run the structural analysis of the case's multibody participant "
                                                "(Multibody.analysis) in process: no coupling, no DDS");
  analyze->add_option("case", case_path, "case file")->required();
  analyze->add_option("-o,--output", output, "output folder (default: the case's output.directory)");
  analyze->add_option("--participant", analyze_participant, "multibody participant (default: the first)");

  runtime::ServeOptions serve_options;
  int64_t lease_ms = 4000, config_timeout = 0;
  uint32_t serve_domain = 0;
  auto* serve = app.add_subcommand("serve", "run a generic server daemon; it gets its case from the orchestrator");
  serve->add_option("role", serve_options.role, "structure, aero or control")
      ->required()
      ->check(CLI::IsMember({"structure", "aero", "control"}));
  serve->add_option("--name", serve_options.name, "participant name in the case (default: the role)");
  serve->add_option("--domain", serve_domain, "DDS domain id")->check(CLI::Range(0, 230));
  serve->add_option("--dds-profile", serve_options.profile, "loopback (default), lan, or a Cyclone DDS XML file");
  serve->add_option("--lease-ms", lease_ms, "liveliness lease in ms (>= 3000)")->check(CLI::Range(int64_t{3000}, int64_t{3600000}));
  serve->add_option("--config-timeout", config_timeout,
                    "seconds to wait for each run configuration; 0 = forever");
  serve->add_flag("--once", serve_options.once,
                  "serve one run and exit (default: serve run after run until SIGINT/SIGTERM)");
  serve->add_option("--fake-schema-hash", serve_options.schema_hash_override,
                    "TESTING ONLY: announce this schema hash instead of the build's")->group("");

  orchestrator::CtlOptions ctl_options;
  auto* ctl = app.add_subcommand("ctl",
                                 "control a running run over DDS: status, pause, resume, swap, stop (applied at the next "
                                 "step boundary); exit 0 accepted, 1 refused, 2 bad input, 3 no run found, 4 no reply");
  // The action is checked by runCtl, so that a wrong one exits 2 like any bad input of ctl.
  ctl->add_option("action", ctl_options.action, "status, pause, resume, swap or stop")->required();
  ctl->add_option("argument", ctl_options.argument, "swap: the aero server to make active");
  ctl->add_option("--domain", ctl_options.domain, "DDS domain id of the run")->check(CLI::Range(0, 230));
  ctl->add_option("--run", ctl_options.run, "run name (the case's name); needed when several runs share the domain");
  ctl->add_option("--timeout", ctl_options.timeout, "seconds to wait for the reply (finding the run: at most 3 s)")
      ->check(CLI::PositiveNumber);
  ctl->add_option("--dds-profile", ctl_options.profile, "loopback (default), lan, or a Cyclone DDS XML file");

  app.add_subcommand("version", "print version and schema hash");

  CLI11_PARSE(app, argc, argv);

  if (app.got_subcommand("version")) {
    fmt::print("swashplate {} (schema {})\n", kVersion, kSchemaHash);
    return 0;
  }
  if (check->parsed()) {
    auto loaded = loadValid(case_path);
    if (!loaded) return kExitBadInput;
    fmt::print("{}: valid ({} participants, {} surfaces, {} steps of {} s)\n", case_path,
               loaded->value.participants_size(), loaded->value.surfaces_size(),
               std::llround(std::ceil((loaded->value.time().end() - loaded->value.time().start()) / loaded->value.time().dt() - 1e-9)),
               loaded->value.time().dt());
    return 0;
  }
  if (ctl->parsed()) return orchestrator::runCtl(ctl_options);
  if (analyze->parsed()) {
    auto loaded = loadValid(case_path);
    if (!loaded) return kExitBadInput;
    return adapters::analyzeCase(loaded->value, case_path, output, analyze_participant);
  }
  if (run->parsed()) {
    setUpLogging("run", verbose);
    return runCase(case_path, output, domain, profile, quiet);
  }
  if (replay->parsed()) {
    setUpLogging("replay", verbose);
    return runCase(case_path, output, domain, profile, quiet, recording_file);
  }
  if (serve->parsed()) {
    if (serve_options.name.empty()) serve_options.name = serve_options.role;
    setUpLogging(serve_options.name, verbose);
    serve_options.domain = serve_domain;
    serve_options.lease = std::chrono::milliseconds(lease_ms);
    serve_options.config_timeout = std::chrono::seconds(config_timeout);
    setenv("SWASHPLATE_DDS_LEASE", fmt::format("{} ms", lease_ms).c_str(), 0);
    try {
      runtime::SignalWatcher signals;
      signals.exitAfterStop(std::chrono::seconds(2));
      return runtime::serve(serve_options, adapters::makeServer, signals);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
  }
  return 0;
}
