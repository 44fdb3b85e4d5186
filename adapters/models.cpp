#include "adapters/models.hpp"

#include "adapters/aero/strip_server.hpp"
#include "adapters/aero/vlm_server.hpp"
#include "adapters/control/autopilot_server.hpp"
#include "adapters/control/governor_server.hpp"
#include "adapters/control/hhc_server.hpp"
#include "adapters/control/ibc_server.hpp"
#include "adapters/control/library_controller.hpp"
#include "adapters/control/pd_controller.hpp"
#include "adapters/kinematics/prescribed_rotor.hpp"
#include "adapters/structure/multibody_model.hpp"
#include "adapters/structure/multibody_server.hpp"
#include "adapters/structure/structural_analysis.hpp"
#include "adapters/testphysics/oscillator_servers.hpp"
#include "case.pb.h"

#include <fmt/format.h>

#include <functional>
#include <stdexcept>

namespace swashplate::adapters {

namespace {

using Factory = std::unique_ptr<runtime::Server> (*)(const casefile::Case&, const casefile::Participant&);

struct ModelEntry {
  casefile::Role role;
  const char* model;
  casefile::Participant::ConfigCase config;
  Factory factory;
  std::vector<protocol::Channel> (*channels)();
  // Models whose channels and checks depend on their config block; null: `channels` alone.
  cases::ModelInfo (*describe)(const casefile::Participant&) = nullptr;
};

std::vector<protocol::Channel> noChannels() { return {}; }

// The multibody model's channels come from its sensors; its checks (names, references, sections,
// the mechanism test) are the server's own, so `check` rejects what the server would.
cases::ModelInfo describeMultibody(const casefile::Participant& p) {
  cases::ModelInfo info;
  for (const auto& ch : multibodyChannels(p)) info.sensor_channels.push_back(ch.name);
  const std::vector<std::string> surfaces(p.surfaces().begin(), p.surfaces().end());
  try {
    for (auto& problem : checkMultibody(p.multibody(), surfaces))
      info.problems.push_back({std::move(problem.field), std::move(problem.message)});
    for (auto& problem : checkAnalysis(p.multibody()))  // Multibody.analysis (`swashplate analyze`)
      info.problems.push_back({std::move(problem.field), std::move(problem.message)});
  } catch (const std::exception& e) {
    // The checks passed but the solver library refused the model: still bad input, by name.
    info.problems.push_back({"multibody", std::string("the structural model cannot be built: ") + e.what()});
  }
  return info;
}

const std::vector<ModelEntry>& registry() {
  static const std::vector<ModelEntry> entries{
      {casefile::STRUCTURE, "oscillator_mass", casefile::Participant::kOscillatorMass, makeOscillatorStructure,
       oscillatorStructureChannels},
      {casefile::AERO, "oscillator_mass", casefile::Participant::kOscillatorMass, makeOscillatorAero,
       oscillatorAeroChannels},
      {casefile::STRUCTURE, "null", casefile::Participant::kNullPhysics, makeNullStructure, noChannels},
      {casefile::AERO, "null", casefile::Participant::kNullPhysics, makeNullAero, noChannels},
      {casefile::AERO, "strip", casefile::Participant::kStripAero, makeStripAero, stripChannels},
      {casefile::AERO, "vlm", casefile::Participant::kVlmAero, makeVlmAero, vlmChannels},
      {casefile::CONTROL, "pd", casefile::Participant::kPdController, makePdController, pdControllerSensorChannels},
      {casefile::CONTROL, "library", casefile::Participant::kLibraryController, makeLibraryController,
       libraryControllerSensorChannels},
      {casefile::CONTROL, "governor", casefile::Participant::kGovernor, makeGovernorController, governorSensorChannels},
      {casefile::CONTROL, "autopilot", casefile::Participant::kAutopilot, makeAutopilotController,
       autopilotSensorChannels},
      {casefile::CONTROL, "ibc", casefile::Participant::kIbc, makeIbcController, noChannels},
      {casefile::CONTROL, "hhc", casefile::Participant::kHhc, makeHhcController, noChannels, describeHhc},
      {casefile::STRUCTURE, "prescribed_rotor", casefile::Participant::kPrescribedRotor, makePrescribedRotor,
       prescribedRotorChannels},
      {casefile::STRUCTURE, "multibody", casefile::Participant::kMultibody, makeMultibody, noChannels,
       describeMultibody},
  };
  return entries;
}

const ModelEntry* find(const casefile::Participant& p) {
  for (const auto& e : registry())
    if (e.role == p.role() && p.model() == e.model && p.config_case() == e.config) return &e;
  return nullptr;
}

}  // namespace

std::unique_ptr<runtime::Server> makeServer(const casefile::Case& c, const casefile::Participant& p) {
  const ModelEntry* e = find(p);
  if (!e)
    throw std::invalid_argument(fmt::format("participant '{}': model '{}' is unknown for its role, or its "
                                            "configuration block does not match the model",
                                            p.name(), p.model()));
  return e->factory(c, p);
}

std::optional<cases::ModelInfo> modelInfo(const casefile::Participant& p) {
  const ModelEntry* e = find(p);
  if (!e) return std::nullopt;
  if (e->describe) return e->describe(p);
  cases::ModelInfo info;
  for (const auto& ch : e->channels()) info.sensor_channels.push_back(ch.name);
  return info;
}

}  // namespace swashplate::adapters
