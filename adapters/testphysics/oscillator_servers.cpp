#include "adapters/testphysics/oscillator_servers.hpp"

#include "case.pb.h"
#include "hub/protocol/layout.hpp"
#include "solvers/testphysics/split_oscillator.hpp"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>

namespace swashplate::adapters {

namespace {

namespace kin = protocol::kinematics;
namespace lds = protocol::loads;
using testphysics::AeroMass;
using testphysics::MassParams;
using testphysics::StructureMass;

MassParams massParams(const casefile::OscillatorMass& m) {
  return MassParams{m.mass(), m.k_wall(), m.k_coupling(), m.x0(), m.v0(), m.substeps() == 0 ? 1u : m.substeps()};
}

// The oscillator moves along the inertial x axis; its one surface has exactly one station.
const std::string& singleSurface(const casefile::Case& c, const casefile::Participant& p) {
  if (p.surfaces_size() != 1)
    throw std::invalid_argument(fmt::format("participant '{}': model oscillator_mass needs exactly one surface, got {}",
                                            p.name(), p.surfaces_size()));
  for (const auto& s : c.surfaces())
    if (s.name() == p.surfaces(0) && s.stations_size() != 1)
      throw std::invalid_argument(fmt::format("participant '{}': surface '{}' must have one station for "
                                              "oscillator_mass, it has {}",
                                              p.name(), s.name(), s.stations_size()));
  return p.surfaces(0);
}

class OscillatorStructure final : public runtime::Server {
 public:
  OscillatorStructure(const casefile::Case& c, const casefile::Participant& p)
      : name_(p.name()),
        surface_(singleSurface(c, p)),
        actuator_(p.oscillator_mass().actuator()),
        mass_(massParams(p.oscillator_mass())) {}

  std::string model() const override { return "oscillator_mass"; }
  std::vector<protocol::Channel> sensorChannels() const override { return oscillatorStructureChannels(); }

  // The actuator channel, if any, is resolved once to (controller, index).
  void connect(const runtime::Directories&, const runtime::Directories& actuators) override {
    if (actuator_.empty()) return;
    const auto dot = actuator_.find('.');
    const auto it = dot == std::string::npos ? actuators.end() : actuators.find(actuator_.substr(0, dot));
    if (it != actuators.end())
      for (std::size_t i = 0; i < it->second.size(); ++i)
        if (it->second[i].name == actuator_.substr(dot + 1)) {
          actuator_index_ = {it->first, i};
          return;
        }
    throw std::invalid_argument(
        fmt::format("participant '{}': actuator '{}' is published by no controller of the case", name_, actuator_));
  }

  void initialize(const runtime::StepInputs&, runtime::StepOutputs& out) override { write(out); }

  // Zero-order hold over the step of the coupling force F(n) and of the actuator u(n).
  void advance(const runtime::StepContext& ctx, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    double force = in.surfaces.at(surface_)[lds::kForce];
    if (actuator_index_) force += in.signals.at(actuator_index_->first)[actuator_index_->second];
    mass_.setForce(force);
    mass_.advance(ctx.dt);
    write(out);
  }

 private:
  void write(runtime::StepOutputs& out) const {
    const auto s = mass_.state();
    std::vector<double> node(kin::kStride, 0.0);
    node[kin::kPosition] = s.x;
    node[kin::kOrientation] = 1.0;  // identity quaternion: the node does not rotate
    node[kin::kVelocity] = s.v;
    node[kin::kAcceleration] = s.a;
    out.surfaces[surface_] = std::move(node);
    out.sensors = {s.x, s.v, s.a};
  }

  std::string name_;
  std::string surface_;
  std::string actuator_;
  std::optional<std::pair<std::string, std::size_t>> actuator_index_;
  StructureMass mass_;
};

class OscillatorAero final : public runtime::Server {
 public:
  OscillatorAero(const casefile::Case& c, const casefile::Participant& p)
      : surface_(singleSurface(c, p)), mass_(massParams(p.oscillator_mass())) {}

  std::string model() const override { return "oscillator_mass"; }
  std::vector<protocol::Channel> sensorChannels() const override { return oscillatorAeroChannels(); }

  void initialize(const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    x_other_ = in.surfaces.at(surface_)[kin::kPosition];
    write(out);
  }

  // Serial: interpolate the structure between x1(n) and the x1(n+1) just received. Parallel: only
  // x1(n) is known, held over the step. Either way the force uses the newest x1 known.
  void advance(const runtime::StepContext& ctx, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    const double x_new = in.surfaces.at(surface_)[kin::kPosition];
    const double x_begin = ctx.scheme == protocol::Scheme::Serial ? x_other_ : x_new;
    mass_.advance(ctx.dt, x_begin, x_new);
    x_other_ = x_new;
    write(out);
  }

 private:
  void write(runtime::StepOutputs& out) const {
    const double force = mass_.couplingForce(x_other_);
    std::vector<double> node(lds::kStride, 0.0);
    node[lds::kForce] = force;
    out.surfaces[surface_] = std::move(node);
    const auto s = mass_.state(x_other_);
    out.sensors = {s.x, s.v, force};
  }

  std::string surface_;
  AeroMass mass_;
  double x_other_ = 0.0;
};

// Null physics: exchanges the case's node counts with no computation, to measure the hub alone.
// It can also inject a failure or a hang at a set time level, to test how the hub copes.
class NullServer final : public runtime::Server {
 public:
  NullServer(const casefile::Case& c, const casefile::Participant& p, std::size_t stride)
      : fail_at_(p.null_physics().fail_at_step()), hang_at_(p.null_physics().hang_at_step()) {
    for (const auto& name : p.surfaces())
      for (const auto& s : c.surfaces())
        if (s.name() == name) {
          std::vector<double> data(static_cast<std::size_t>(s.stations_size()) * stride, 0.0);
          if (stride == kin::kStride)
            for (std::size_t i = 0; i < data.size(); i += stride) data[i + kin::kOrientation] = 1.0;
          outputs_.surfaces[name] = std::move(data);
        }
  }
  std::string model() const override { return "null"; }
  std::vector<protocol::Channel> sensorChannels() const override { return {}; }
  void initialize(const runtime::StepInputs&, runtime::StepOutputs& out) override { out = outputs_; }
  void advance(const runtime::StepContext& ctx, const runtime::StepInputs&, runtime::StepOutputs& out) override {
    const auto level = static_cast<uint32_t>(ctx.tag.step + 1);
    if (level == fail_at_) throw std::runtime_error(fmt::format("null physics: failure injected at step {}", level));
    if (level == hang_at_)
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));  // a hung solver: only SIGKILL ends it
    out = outputs_;
  }

 private:
  uint32_t fail_at_ = 0;
  uint32_t hang_at_ = 0;
  runtime::StepOutputs outputs_;
};

}  // namespace

std::vector<protocol::Channel> oscillatorStructureChannels() {
  return {{"x", "m", "displacement of mass 1"},
          {"v", "m/s", "velocity of mass 1"},
          {"a", "m/s^2", "acceleration of mass 1 under the held coupling force"}};
}

std::vector<protocol::Channel> oscillatorAeroChannels() {
  return {{"x", "m", "displacement of mass 2"},
          {"v", "m/s", "velocity of mass 2"},
          {"force", "N", "coupling-spring force on mass 1, k_coupling (x2 - x1)"}};
}

std::unique_ptr<runtime::Server> makeOscillatorStructure(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<OscillatorStructure>(c, p);
}
std::unique_ptr<runtime::Server> makeOscillatorAero(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<OscillatorAero>(c, p);
}
std::unique_ptr<runtime::Server> makeNullStructure(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<NullServer>(c, p, kin::kStride);
}
std::unique_ptr<runtime::Server> makeNullAero(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<NullServer>(c, p, lds::kStride);
}

}  // namespace swashplate::adapters
