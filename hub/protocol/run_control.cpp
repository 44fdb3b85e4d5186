#include "hub/protocol/run_control.hpp"

namespace swashplate::protocol {

namespace {

// DDS takes a const sample but its C types hold non-const pointers; the write only reads them.
char* borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string str(const char* s) { return s ? std::string(s) : std::string(); }

template <class Seq, class Elem>
Seq borrowSequence(std::vector<Elem>& v) {
  Seq seq{};
  seq._maximum = seq._length = static_cast<uint32_t>(v.size());
  seq._buffer = v.data();
  seq._release = false;
  return seq;
}

}  // namespace

const char* toString(RunAction a) {
  switch (a) {
    case RunAction::Pause: return "pause";
    case RunAction::Resume: return "resume";
    case RunAction::Swap: return "swap";
    case RunAction::Stop: return "stop";
  }
  return "?";
}

const char* toString(RunState s) {
  switch (s) {
    case RunState::Running: return "RUNNING";
    case RunState::Paused: return "PAUSED";
    case RunState::Stopping: return "STOPPING";
    case RunState::Finished: return "FINISHED";
    case RunState::Failed: return "FAILED";
  }
  return "?";
}

RunRequest decode(const swashplate_RunControl& r) {
  return RunRequest{str(r.request_id), str(r.requester), str(r.run), r.epoch, static_cast<RunAction>(r.action),
                    str(r.argument)};
}

RunStatus decode(const swashplate_RunStatus& s) {
  RunStatus out{str(s.run),     s.epoch,         str(s.host), s.pid,
                static_cast<RunState>(s.state), s.step,       s.steps,
                s.time,         s.start_time,    s.end_time,  s.steps_per_second,
                s.eta,          str(s.output_dir), str(s.detail), {}, {}};
  for (uint32_t i = 0; i < s.participants._length; ++i) {
    const auto& p = s.participants._buffer[i];
    out.participants.push_back(ParticipantStatus{str(p.name), str(p.role), str(p.host), p.pid, p.step, str(p.report), p.wall_time});
  }
  for (uint32_t i = 0; i < s.replies._length; ++i) {
    const auto& r = s.replies._buffer[i];
    out.replies.push_back(ControlReply{str(r.request_id), static_cast<RunAction>(r.action), r.accepted, str(r.reason), r.step});
  }
  return out;
}

void publish(const transport::Writer<swashplate_RunControl>& w, const RunRequest& r) {
  const swashplate_RunControl c{borrow(r.request_id), borrow(r.requester), borrow(r.run), r.epoch,
                                static_cast<swashplate_RunAction>(r.action), borrow(r.argument)};
  w.write(c);
}

void publish(const transport::Writer<swashplate_RunStatus>& w, const RunStatus& s) {
  std::vector<swashplate_ParticipantStatus> participants;
  participants.reserve(s.participants.size());
  for (const auto& p : s.participants)
    participants.push_back({borrow(p.name), borrow(p.role), borrow(p.host), p.pid, p.step, borrow(p.report), p.wall_time});
  std::vector<swashplate_ControlReply> replies;
  replies.reserve(s.replies.size());
  for (const auto& r : s.replies)
    replies.push_back({borrow(r.request_id), static_cast<swashplate_RunAction>(r.action), r.accepted, borrow(r.reason), r.step});
  const swashplate_RunStatus c{borrow(s.run),
                               s.epoch,
                               borrow(s.host),
                               s.pid,
                               static_cast<swashplate_RunState>(s.state),
                               s.step,
                               s.steps,
                               s.time,
                               s.start_time,
                               s.end_time,
                               s.steps_per_second,
                               s.eta,
                               borrow(s.output_dir),
                               borrow(s.detail),
                               borrowSequence<dds_sequence_swashplate_ParticipantStatus>(participants),
                               borrowSequence<dds_sequence_swashplate_ControlReply>(replies)};
  w.write(c);
}

}  // namespace swashplate::protocol
