#include "solvers/aero/strip/strip_state.hpp"

namespace swashplate::strip {

void writeState(state::StateBlobWriter& out, const SectionState& state) {
  out.f64(state.wagner.x1);
  out.f64(state.wagner.x2);
  out.f64(state.wagner.alpha_prev);
  out.flag(state.wagner.initialized);
  out.u64(state.stall.x.size());
  for (double x : state.stall.x) out.f64(x);
}

SectionState readSectionState(state::StateBlobReader& in) {
  SectionState s;
  s.wagner.x1 = in.f64("wagner.x1");
  s.wagner.x2 = in.f64("wagner.x2");
  s.wagner.alpha_prev = in.f64("wagner.alpha_prev");
  s.wagner.initialized = in.flag("wagner.initialized");
  in.count("dynamic stall state size", s.stall.x.size());
  for (double& x : s.stall.x) x = in.f64("dynamic stall state");
  return s;
}

void writeState(state::StateBlobWriter& out, const StripSurfaceState& state) {
  out.u64(state.sections.size());
  for (const SectionState& s : state.sections) writeState(out, s);
}

StripSurfaceState readStripSurfaceState(state::StateBlobReader& in, std::size_t stations) {
  StripSurfaceState state;
  in.count("station count", stations);
  state.sections.reserve(stations);
  for (std::size_t i = 0; i < stations; ++i) state.sections.push_back(readSectionState(in));
  return state;
}

void writeState(state::StateBlobWriter& out, const PittPetersState& state) {
  out.f64(state.lambda_0);
  out.f64(state.lambda_s);
  out.f64(state.lambda_c);
  for (int i = 0; i < 3; ++i) out.f64(state.forcing[i]);
  out.flag(state.has_forcing);
}

PittPetersState readPittPetersState(state::StateBlobReader& in) {
  PittPetersState s;
  s.lambda_0 = in.f64("pitt_peters.lambda_0");
  s.lambda_s = in.f64("pitt_peters.lambda_s");
  s.lambda_c = in.f64("pitt_peters.lambda_c");
  for (int i = 0; i < 3; ++i) s.forcing[i] = in.f64("pitt_peters.forcing");
  s.has_forcing = in.flag("pitt_peters.has_forcing");
  return s;
}

}  // namespace swashplate::strip
