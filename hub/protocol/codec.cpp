#include "hub/protocol/codec.hpp"

namespace swashplate::protocol {

namespace {

// DDS takes a const sample but its C types hold non-const pointers; the write only reads them.
char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class Elem>
Seq borrowSequence(const std::vector<Elem>& v) {
  Seq seq{};
  seq._maximum = static_cast<uint32_t>(v.size());
  seq._length = static_cast<uint32_t>(v.size());
  seq._buffer = const_cast<Elem*>(v.data());
  seq._release = false;
  return seq;
}

std::vector<double> copy(const dds_sequence_double& seq) {
  return seq._length == 0 ? std::vector<double>{} : std::vector<double>(seq._buffer, seq._buffer + seq._length);
}

std::string str(const char* s) { return s ? std::string(s) : std::string(); }

swashplate_Tag encode(const Tag& t) { return swashplate_Tag{t.epoch, t.step, t.iteration, t.seq}; }

ChannelKind decodeKind(swashplate_ChannelKind k) {
  return k == swashplate_CHANNEL_ACTUATOR ? ChannelKind::Actuator : ChannelKind::Sensor;
}
swashplate_ChannelKind encodeKind(ChannelKind k) {
  return k == ChannelKind::Actuator ? swashplate_CHANNEL_ACTUATOR : swashplate_CHANNEL_SENSOR;
}

}  // namespace

const char* toString(Action a) {
  switch (a) {
    case Action::Initialize: return "INITIALIZE";
    case Action::Advance: return "ADVANCE";
    case Action::Iterate: return "ITERATE";
    case Action::Accept: return "ACCEPT";
    case Action::Checkpoint: return "CHECKPOINT";
    case Action::Restore: return "RESTORE";
    case Action::Swap: return "SWAP";
    case Action::Pause: return "PAUSE";
    case Action::Finish: return "FINISH";
  }
  return "?";
}
const char* toString(Scheme s) { return s == Scheme::Parallel ? "parallel" : "serial"; }
const char* toString(Status s) {
  switch (s) {
    case Status::Ok: return "OK";
    case Status::Failed: return "FAILED";
    case Status::Diverged: return "DIVERGED";
    case Status::NotSupported: return "NOT_SUPPORTED";
  }
  return "?";
}

Tag decode(const swashplate_Tag& t) { return Tag{t.epoch, t.step, t.iteration, t.seq}; }

SurfaceSample decode(const swashplate_SurfaceKinematics& s) {
  return SurfaceSample{str(s.surface), {}, decode(s.tag), s.time, copy(s.data)};
}
SurfaceSample decode(const swashplate_SurfaceLoads& s) {
  return SurfaceSample{str(s.surface), str(s.producer), decode(s.tag), s.time, copy(s.data)};
}

ChannelDirectory decode(const swashplate_ChannelDirectory& d) {
  ChannelDirectory out{str(d.producer), decodeKind(d.kind), {}};
  for (uint32_t i = 0; i < d.channels._length; ++i) {
    const auto& c = d.channels._buffer[i];
    out.channels.push_back(Channel{str(c.name), str(c.unit), str(c.description)});
  }
  return out;
}

SignalSample decode(const swashplate_Signals& s) {
  return SignalSample{str(s.producer), decodeKind(s.kind), decode(s.tag), s.time, copy(s.values)};
}

StepCommand decode(const swashplate_StepCommand& c) {
  StepCommand out;
  out.tag = decode(c.tag);
  out.time = c.time;
  out.dt = c.dt;
  out.action = static_cast<Action>(c.action);
  out.scheme = c.scheme == swashplate_SCHEME_PARALLEL ? Scheme::Parallel : Scheme::Serial;
  for (uint32_t i = 0; i < c.expected._length; ++i) out.expected.push_back(str(c.expected._buffer[i]));
  for (uint32_t i = 0; i < c.loads_from._length; ++i)
    out.loads_from.emplace_back(str(c.loads_from._buffer[i].surface), str(c.loads_from._buffer[i].producer));
  out.steps = c.steps > 1 ? c.steps : 1;
  return out;
}

StepReport decode(const swashplate_StepReport& r) {
  return StepReport{str(r.participant), decode(r.tag), static_cast<Action>(r.action), static_cast<Status>(r.status),
                    copy(r.residuals), r.wall_time, str(r.message), copy(r.later_wall_times),
                    r.done_at._length == 0 ? std::vector<int64_t>{}
                                           : std::vector<int64_t>(r.done_at._buffer, r.done_at._buffer + r.done_at._length)};
}

Announcement decode(const swashplate_Participant& p) {
  return Announcement{str(p.name), str(p.role), str(p.model), str(p.host), p.pid, str(p.version), str(p.schema_hash)};
}

RunConfig decode(const swashplate_RunConfig& r) {
  const auto* bytes = reinterpret_cast<const char*>(r.case_pb._buffer);
  return RunConfig{str(r.run), r.epoch, str(r.case_hash), str(r.schema_hash),
                   r.case_pb._length ? std::string(bytes, r.case_pb._length) : std::string()};
}

namespace {
dds_sequence_double borrowSpan(std::span<const double> data) {
  dds_sequence_double seq{};
  seq._maximum = seq._length = static_cast<uint32_t>(data.size());
  seq._buffer = const_cast<double*>(data.data());
  seq._release = false;
  return seq;
}
}  // namespace

void publishKinematics(const transport::Writer<swashplate_SurfaceKinematics>& w, const SurfaceView& s) {
  const swashplate_SurfaceKinematics c{borrow(s.surface), encode(s.tag), s.time, borrowSpan(s.data)};
  w.write(c);
}

void publishLoads(const transport::Writer<swashplate_SurfaceLoads>& w, const SurfaceView& s) {
  const swashplate_SurfaceLoads c{borrow(s.surface), borrow(s.producer), encode(s.tag), s.time, borrowSpan(s.data)};
  w.write(c);
}

void publish(const transport::Writer<swashplate_ChannelDirectory>& w, const ChannelDirectory& d) {
  std::vector<swashplate_ChannelInfo> infos;
  infos.reserve(d.channels.size());
  for (const auto& c : d.channels) infos.push_back({borrow(c.name), borrow(c.unit), borrow(c.description)});
  const swashplate_ChannelDirectory c{borrow(d.producer), encodeKind(d.kind),
                                      borrowSequence<dds_sequence_swashplate_ChannelInfo>(infos)};
  w.write(c);
}

void withdraw(const transport::Writer<swashplate_ChannelDirectory>& w, const std::string& producer, ChannelKind kind) {
  const swashplate_ChannelDirectory key{borrow(producer), encodeKind(kind), {}};
  w.dispose(key);
}

void publish(const transport::Writer<swashplate_Signals>& w, const SignalSample& s) {
  const swashplate_Signals c{borrow(s.producer), encodeKind(s.kind), encode(s.tag), s.time,
                             borrowSequence<dds_sequence_double>(s.values)};
  w.write(c);
}

void publish(const transport::Writer<swashplate_StepCommand>& w, const StepCommand& cmd) {
  std::vector<char*> expected;
  expected.reserve(cmd.expected.size());
  for (const auto& e : cmd.expected) expected.push_back(borrow(e));
  std::vector<swashplate_LoadsSource> loads_from;
  loads_from.reserve(cmd.loads_from.size());
  for (const auto& [surface, producer] : cmd.loads_from) loads_from.push_back({borrow(surface), borrow(producer)});
  const swashplate_StepCommand c{encode(cmd.tag), cmd.time, cmd.dt, static_cast<swashplate_StepAction>(cmd.action),
                                 cmd.scheme == Scheme::Parallel ? swashplate_SCHEME_PARALLEL : swashplate_SCHEME_SERIAL,
                                 borrowSequence<dds_sequence_string>(expected),
                                 borrowSequence<dds_sequence_swashplate_LoadsSource>(loads_from), cmd.steps};
  w.write(c);
}

void publish(const transport::Writer<swashplate_StepReport>& w, const StepReport& r) {
  const swashplate_StepReport c{borrow(r.participant), encode(r.tag), static_cast<swashplate_StepAction>(r.action),
                                static_cast<swashplate_StepStatus>(r.status),
                                borrowSequence<dds_sequence_double>(r.residuals), r.wall_time, borrow(r.message),
                                borrowSequence<dds_sequence_double>(r.later_wall_times),
                                borrowSequence<dds_sequence_long_long>(r.done_at)};
  w.write(c);
}

void publish(const transport::Writer<swashplate_Participant>& w, const Announcement& a) {
  const swashplate_Participant c{borrow(a.name), borrow(a.role), borrow(a.model), borrow(a.host),
                                 a.pid, borrow(a.version), borrow(a.schema_hash)};
  w.write(c);
}

void publish(const transport::Writer<swashplate_RunConfig>& w, const RunConfig& r) {
  dds_sequence_octet pb{};
  pb._maximum = pb._length = static_cast<uint32_t>(r.case_pb.size());
  pb._buffer = reinterpret_cast<uint8_t*>(const_cast<char*>(r.case_pb.data()));
  pb._release = false;
  const swashplate_RunConfig c{borrow(r.run), r.epoch, borrow(r.case_hash), borrow(r.schema_hash), pb};
  w.write(c);
}

}  // namespace swashplate::protocol
