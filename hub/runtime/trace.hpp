// Step-level event trace for latency work: set SWASHPLATE_TRACE=1 and every process prints
// "TRACE <monotonic ns> <who> <event> <step>" to stderr. CLOCK_MONOTONIC is shared by the
// processes of one host, so the lines of all processes merge into one timeline.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace swashplate::runtime {

inline bool traceEnabled() {
  static const bool enabled = std::getenv("SWASHPLATE_TRACE") != nullptr;
  return enabled;
}

inline void trace(const char* who, const char* event, int64_t step) {
  if (!traceEnabled()) return;
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  std::fprintf(stderr, "TRACE %lld %s %s %lld\n", static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec, who,
               event, static_cast<long long>(step));
}

}  // namespace swashplate::runtime
