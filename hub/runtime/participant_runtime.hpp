// Runs one generic server daemon: `swashplate serve ROLE --name NAME`.
// Announce -> receive RunConfig -> build the server -> loop on step commands -> finish.
// The runtime owns every DDS exchange; the Server (server.hpp) only computes.
#pragma once

#include "hub/runtime/server.hpp"
#include "hub/runtime/signals.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace swashplate::runtime {

struct ServeOptions {
  std::string role;      // structure, aero or control: must match the case entry of `name`
  std::string name;      // participant name in the case; defaults to the role
  uint32_t domain = 0;
  std::string profile = "loopback";
  std::chrono::milliseconds lease{4000};
  std::chrono::seconds config_timeout{0};  // 0: wait for a RunConfig forever (a daemon)
  std::string schema_hash_override;        // testing only: announce another schema hash
};

// Returns the process exit code: 0 after FINISH, nonzero (with the reason logged) otherwise.
int serve(const ServeOptions& options, const ServerFactory& factory, SignalWatcher& signals);

}  // namespace swashplate::runtime
