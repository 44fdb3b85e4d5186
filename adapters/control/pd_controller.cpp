#include "adapters/control/pd_controller.hpp"

#include "case.pb.h"

#include <fmt/format.h>

#include <stdexcept>

namespace swashplate::adapters {

namespace {

// "participant.channel" -> (participant, index in its directory); throws naming what is missing.
std::pair<std::string, std::size_t> resolve(const std::string& full, const runtime::Directories& dirs,
                                            const std::string& who) {
  const auto dot = full.find('.');
  if (dot == std::string::npos)
    throw std::invalid_argument(fmt::format("{}: channel '{}' is not of the form participant.channel", who, full));
  const std::string producer = full.substr(0, dot), channel = full.substr(dot + 1);
  const auto it = dirs.find(producer);
  if (it == dirs.end())
    throw std::invalid_argument(fmt::format("{}: channel '{}': '{}' publishes no such signals", who, full, producer));
  for (std::size_t i = 0; i < it->second.size(); ++i)
    if (it->second[i].name == channel) return {producer, i};
  throw std::invalid_argument(fmt::format("{}: '{}' has no channel '{}'", who, producer, channel));
}

class PdController final : public runtime::Server {
 public:
  explicit PdController(const casefile::Participant& p) : name_(p.name()), config_(p.pd_controller()) {
    if (config_.actuator().empty())
      throw std::invalid_argument(fmt::format("participant '{}': pd_controller needs an actuator name", name_));
  }
  std::string model() const override { return "pd"; }
  std::vector<protocol::Channel> sensorChannels() const override { return {}; }
  std::vector<protocol::Channel> actuatorChannels() const override {
    return {{config_.actuator(), config_.unit(), "u = -kp * position - kd * rate"}};
  }
  void connect(const runtime::Directories& sensors, const runtime::Directories&) override {
    position_ = resolve(config_.position_sensor(), sensors, name_);
    rate_ = resolve(config_.rate_sensor(), sensors, name_);
  }
  void initialize(const runtime::StepInputs& in, runtime::StepOutputs& out) override { law(in, out); }
  void advance(const runtime::StepContext&, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    law(in, out);
  }

 private:
  void law(const runtime::StepInputs& in, runtime::StepOutputs& out) const {
    const double x = in.signals.at(position_.first)[position_.second];
    const double v = in.signals.at(rate_.first)[rate_.second];
    out.actuators = {-config_.kp() * x - config_.kd() * v};
  }

  std::string name_;
  casefile::PdController config_;
  std::pair<std::string, std::size_t> position_, rate_;
};

}  // namespace

std::unique_ptr<runtime::Server> makePdController(const casefile::Case&, const casefile::Participant& p) {
  return std::make_unique<PdController>(p);
}

std::vector<protocol::Channel> pdControllerSensorChannels() { return {}; }

}  // namespace swashplate::adapters
