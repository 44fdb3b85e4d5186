// Cost of the run-control hook in the stepping loop (`scripts/bench ctl` runs it): calls of
// RunControl::atBoundary with no request pending, as the orchestrator makes one per step,
// including the status it publishes every 0.5 s. Prints ns per boundary; the last line is
// `RESULT run_control_boundary_ns=<ns>`.
#include "hub/orchestrator/run_control.hpp"
#include "hub/transport/domain.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>

int main(int argc, char** argv) {
  using namespace swashplate;
  const uint32_t domain = argc > 1 ? static_cast<uint32_t>(std::atoi(argv[1])) : 13;
  const int32_t calls = argc > 2 ? std::atoi(argv[2]) : 2000000;
  transport::DomainParticipant participant(domain, "loopback");
  runtime::Waiter waiter(participant);
  orchestrator::RunIdentity identity{"bench", 1, calls, 0.0, 1e-3, calls * 1e-3, "/tmp", {"aero"}, {{"blade", "aero"}}};
  orchestrator::RunControl control(participant, waiter, identity);
  const std::vector<protocol::ParticipantStatus> participants{{"structure", "structure", "localhost", 1, 0, "OK", 1e-5},
                                                              {"aero", "aero", "localhost", 2, 0, "OK", 1e-5}};
  const orchestrator::BoundaryHooks hooks{[] {}, [] {}, [&] { return participants; }};
  int32_t stops = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int32_t n = 0; n < calls; ++n) stops += control.atBoundary(n, hooks).stop ? 1 : 0;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("{} boundaries in {:.3f} s ({} stops), status published every 0.5 s\n", calls, seconds, stops);
  fmt::print("RESULT run_control_boundary_ns={:.1f}\n", seconds / calls * 1e9);
  return 0;
}
