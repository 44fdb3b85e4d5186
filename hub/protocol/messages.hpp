// C++ value types of the protocol samples. The transport carries the idlc C types; these are what
// the runtime and the orchestrator hold, copied out of DDS loans (hub/protocol/codec.hpp).
#pragma once

#include <compare>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace swashplate::protocol {

// Step identity. Samples are matched on (epoch, step, iteration); seq names the command answered.
struct Tag {
  uint32_t epoch = 1;
  int32_t step = 0;
  uint32_t iteration = 0;
  uint64_t seq = 0;
};

// The part of a tag a consumer waits for.
struct TagKey {
  uint32_t epoch = 1;
  int32_t step = 0;
  uint32_t iteration = 0;
  auto operator<=>(const TagKey&) const = default;
};
inline TagKey keyOf(const Tag& t) { return {t.epoch, t.step, t.iteration}; }

enum class Action { Initialize, Advance, Iterate, Accept, Checkpoint, Restore, Swap, Pause, Finish };
enum class Scheme { Serial, Parallel };
enum class Status { Ok, Failed, Diverged, NotSupported };
enum class ChannelKind { Sensor, Actuator };

const char* toString(Action);
const char* toString(Scheme);
const char* toString(Status);

// Kinematics or loads of one surface at one time level (layouts: hub/protocol/layout.hpp).
struct SurfaceSample {
  std::string surface;
  std::string producer;  // loads only: the server that computed them, or "orchestrator" when coupled
  Tag tag;
  double time = 0.0;
  std::vector<double> data;
};

// A surface sample to publish, borrowing its data: publishing copies nothing on our side.
struct SurfaceView {
  const std::string& surface;
  const std::string& producer;
  Tag tag;
  double time;
  std::span<const double> data;
};
inline SurfaceView view(const SurfaceSample& s) { return {s.surface, s.producer, s.tag, s.time, s.data}; }

struct Channel {
  std::string name;
  std::string unit;
  std::string description;
};

struct ChannelDirectory {
  std::string producer;
  ChannelKind kind = ChannelKind::Sensor;
  std::vector<Channel> channels;
};

struct SignalSample {
  std::string producer;
  ChannelKind kind = ChannelKind::Sensor;
  Tag tag;
  double time = 0.0;
  std::vector<double> values;
};

struct StepCommand {
  Tag tag;
  double time = 0.0;
  double dt = 0.0;
  Action action = Action::Advance;
  Scheme scheme = Scheme::Serial;
  std::vector<std::string> expected;
  // Direct loads routing (docs/PROTOCOL.md): surface -> the aero server whose SurfaceLoads the
  // structure reads; a surface not listed reads the orchestrator's CoupledLoads.
  std::vector<std::pair<std::string, std::string>> loads_from;
  // ADVANCE: the steps this command covers, tag.step .. tag.step + steps - 1 (a step window).
  int32_t steps = 1;

  // The producer whose loads of `surface` the structure reads for this command.
  const std::string& loadsProducer(const std::string& surface) const {
    static const std::string orchestrator = "orchestrator";
    for (const auto& [s, producer] : loads_from)
      if (s == surface) return producer;
    return orchestrator;
  }
};

struct StepReport {
  std::string participant;
  Tag tag;
  Action action = Action::Advance;
  Status status = Status::Ok;
  std::vector<double> residuals;
  double wall_time = 0.0;
  std::string message;
  // A batched report also answers the steps after tag.step (docs/PROTOCOL.md, "Step windows").
  std::vector<double> later_wall_times;  // s, one per later step
  std::vector<int64_t> done_at;          // ns, DDS clock: tag.step, then each later step; may be empty
};

struct Announcement {
  std::string name;
  std::string role;
  std::string model;
  std::string host;
  int32_t pid = 0;
  std::string version;
  std::string schema_hash;
};

struct RunConfig {
  std::string run;
  uint32_t epoch = 1;
  std::string case_hash;
  std::string schema_hash;
  std::string case_pb;  // serialized swashplate.casefile.Case
};

}  // namespace swashplate::protocol
