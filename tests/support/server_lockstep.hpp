// In-process drive of a kinematics player and an aero server as the participant runtime drives
// them (serial scheme, no DDS), and the bit-for-bit check of an aero server's checkpoint/restore.
// Shared by the strip and vortex-lattice server tests.
#pragma once

#include "adapters/models.hpp"
#include "case.pb.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace swashplate::testing {

// Player (participant 0) and aero server (participant 1) in lockstep: both initialized at
// construction.
struct Lockstep {
  explicit Lockstep(const casefile::Case& c)
      : rotor(adapters::makeServer(c, c.participants(0))), aero(adapters::makeServer(c, c.participants(1))),
        dt(c.time().dt()) {
    rotor->initialize({0, 0.0, {}, {}}, kinematics);
    aero->initialize({0, 0.0, kinematics.surfaces, {}}, loads);
  }
  runtime::StepContext context(int n) const { return {{1, n, 0, 0}, n * dt, dt, protocol::Scheme::Serial}; }
  // Step n of any aero server of this case: loads(n+1) from kinematics(n+1).
  runtime::StepOutputs advanceAero(runtime::Server& server, int n, const runtime::StepOutputs& kin) const {
    runtime::StepOutputs out;
    server.advance(context(n), {n + 1, (n + 1) * dt, kin.surfaces, {}}, out);
    return out;
  }
  // Step n: the player's kinematics(n+1), then this aero server's loads(n+1).
  void step(int n) {
    rotor->advance(context(n), {n, n * dt, loads.surfaces, {}}, kinematics);
    loads = advanceAero(*aero, n, kinematics);
  }
  std::unique_ptr<runtime::Server> rotor;
  std::unique_ptr<runtime::Server> aero;
  double dt;
  runtime::StepOutputs kinematics;
  runtime::StepOutputs loads;
};

// Runs `at` steps, checkpoints the aero server into `dir`, runs `after` more; then a fresh server
// restored from the file, and the original sent back to it, repeat those steps with exactly the
// same loads and sensors (bit for bit). A server that skipped the restore must differ, so the
// state carried really matters.
inline void checkRestoreIsBitForBit(const casefile::Case& c, int at, int after, const std::filesystem::path& dir,
                                    const std::string& label) {
  std::filesystem::create_directories(dir);
  Lockstep run(c);
  for (int n = 0; n < at; ++n) run.step(n);
  run.aero->checkpoint(dir);
  std::vector<runtime::StepOutputs> kin_after, first;
  for (int n = at; n < at + after; ++n) {
    run.step(n);
    kin_after.push_back(run.kinematics);
    first.push_back(run.loads);
  }
  auto fresh = adapters::makeServer(c, c.participants(1));
  runtime::StepOutputs ignored;
  fresh->initialize({0, 0.0, kin_after.front().surfaces, {}}, ignored);  // a different state, replaced
  fresh->restore(dir);
  run.aero->restore(dir);
  for (std::size_t k = 0; k < kin_after.size(); ++k) {
    const int n = at + static_cast<int>(k);
    for (runtime::Server* server : {fresh.get(), run.aero.get()}) {
      const runtime::StepOutputs again = run.advanceAero(*server, n, kin_after[k]);
      ASSERT_EQ(again.sensors, first[k].sensors) << label << " step " << n;
      ASSERT_EQ(again.surfaces, first[k].surfaces) << label << " step " << n;
    }
  }
  auto unrestored = adapters::makeServer(c, c.participants(1));
  unrestored->initialize({0, 0.0, kin_after.front().surfaces, {}}, ignored);
  EXPECT_NE(run.advanceAero(*unrestored, at, kin_after.front()).sensors, first.front().sensors) << label;
  std::filesystem::remove_all(dir);
}

}  // namespace swashplate::testing
