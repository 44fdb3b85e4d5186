// The vortex-lattice aero server in process (no DDS): its CHECKPOINT/RESTORE hooks. Player
// (prescribed_rotor) and server in lockstep as the runtime drives them, on the free-wake hover case
// with a prescribed start, a short free wake and the helical far wake, so that every piece of the
// solver state (wake nodes, circulations, ages, cores, the Adams-Bashforth 2 history, the far wake
// attached to the truncated wake, the bound circulation, the factored lattice) is live.
#include "adapters/models.hpp"
#include "hub/case/case_files.hpp"
#include "hub/case/case_loader.hpp"
#include "hub/case/case_validation.hpp"
#include "solvers/state/state_blob.hpp"
#include "tests/support/server_lockstep.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::testing {
namespace {

std::filesystem::path sourceRoot() { return SWASHPLATE_SOURCE_ROOT; }
bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

casefile::Case freeWakeCase() {
  auto loaded = cases::loadCase(sourceRoot() / "cases" / "vlm_hover_free_wake.case");
  cases::inlineReferencedFiles(loaded);
  cases::applyDefaults(loaded.value);
  casefile::VlmAero& cfg = *loaded.value.mutable_participants(1)->mutable_vlm_aero();
  cfg.set_vtk_interval(0);
  cfg.set_max_wake_rows(12);  // 120 deg of free wake: truncated after 12 steps
  cfg.set_far_wake_revolutions(2.0);
  cfg.set_prescribed_start(true);
  cfg.mutable_prescribed_inflow()->set_z(-6.28);
  cases::requireValid(loaded, adapters::modelInfo);
  return loaded.value;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("swashplate_vlm_ckpt_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::vector<char> readBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::filesystem::path& file, const std::vector<char>& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string restoreError(runtime::Server& server, const std::filesystem::path& dir) {
  try {
    server.restore(dir);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// Checkpoint at step 16 (free wake for 4 steps, far wake attached), 8 more steps; a fresh server
// restored from the file, and the original sent back to it, repeat those 8 steps bit for bit.
TEST(VlmServer, CheckpointRestoreIsBitForBit) {
  checkRestoreIsBitForBit(freeWakeCase(), 16, 8, scratch("bit"), "vlm free wake");
}

TEST(VlmServer, RestoreRefusesWrongKindVersionAndTruncation) {
  const casefile::Case c = freeWakeCase();
  const auto dir = scratch("bad");
  Lockstep run(c);
  for (int n = 0; n < 14; ++n) run.step(n);
  run.aero->checkpoint(dir);
  const std::filesystem::path file = dir / "aero.vlm-state";
  const std::vector<char> good = readBytes(file);
  ASSERT_GT(good.size(), 1000u);

  std::string e = restoreError(*run.aero, dir / "missing");
  EXPECT_TRUE(contains(e, "aero: cannot read its checkpoint")) << e;
  EXPECT_TRUE(contains(e, "aero.vlm-state")) << e;
  // Another model's state (the strip server's kind).
  {
    state::StateBlobWriter other("strip-aero-server", 1);
    other.u64(4);
    const auto& b = other.bytes();
    writeBytes(file, std::vector<char>(b.begin(), b.end()));
  }
  e = restoreError(*run.aero, dir);
  EXPECT_TRUE(contains(e, "aero.vlm-state: byte 8, field 'kind'")) << e;
  // Another version of this kind.
  {
    state::StateBlobWriter other("vlm-aero-server", 2);
    const auto& b = other.bytes();
    writeBytes(file, std::vector<char>(b.begin(), b.end()));
  }
  e = restoreError(*run.aero, dir);
  EXPECT_TRUE(contains(e, "aero.vlm-state")) << e;
  EXPECT_TRUE(contains(e, "version")) << e;
  // Truncated in the middle of the wake: the field and byte are named.
  writeBytes(file, std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2)));
  e = restoreError(*run.aero, dir);
  EXPECT_TRUE(contains(e, "aero.vlm-state: byte ")) << e;
  EXPECT_TRUE(contains(e, "field 'wake")) << e;
  // Bytes left over: a blob of another layout.
  std::vector<char> longer = good;
  longer.push_back('x');
  writeBytes(file, longer);
  e = restoreError(*run.aero, dir);
  EXPECT_TRUE(contains(e, "aero.vlm-state")) << e;
  // A checkpoint of a case with another station count is refused, naming the count.
  casefile::Case other = c;
  for (int s = 0; s < other.surfaces_size(); ++s) other.mutable_surfaces(s)->mutable_stations()->RemoveLast();
  Lockstep fewer(other);
  writeBytes(file, good);
  e = restoreError(*fewer.aero, dir);
  EXPECT_TRUE(contains(e, "aero.vlm-state")) << e;
  EXPECT_TRUE(contains(e, "wake nodes count")) << e;

  // Every refusal left the server as it was: it still continues like a twin that never tried.
  Lockstep twin(c);
  for (int n = 0; n < 14; ++n) twin.step(n);
  run.step(14);
  twin.step(14);
  EXPECT_EQ(run.loads.sensors, twin.loads.sensors);
  std::filesystem::remove_all(dir);
}

// relaxed_start: the server replaces its start-up wake by the relaxed periodic free wake
// (hover_relaxation.hpp) at its first evaluation and time-marches from there, so CT is that of the
// periodic wake from the first step on (an impulsive start begins at CT ~ 0 and overshoots).
casefile::Case relaxedCase() {
  casefile::Case c = freeWakeCase();
  casefile::VlmAero& cfg = *c.mutable_participants(1)->mutable_vlm_aero();
  cfg.set_prescribed_start(false);
  cfg.set_relaxed_start(true);
  cfg.set_max_wake_rows(36);  // one revolution of 10-degree rows
  cfg.set_far_wake_revolutions(20.0);
  cfg.set_core_growth_delta(1000.0);  // the wake core: relaxed_start's default of one element (0.25 diverges)
  return c;
}

std::size_t ctChannel() {
  const auto channels = adapters::makeServer(relaxedCase(), relaxedCase().participants(1))->sensorChannels();
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == "ct") return i;
  throw std::runtime_error("no ct channel");
}

TEST(VlmServerRelaxed, RelaxedStartIsPeriodicFromTheFirstStep) {
  const std::size_t ct = ctChannel();
  Lockstep run(relaxedCase());
  const double ct0 = run.loads.sensors[ct];
  double worst = 0.0;
  for (int n = 0; n < 18; ++n) {
    run.step(n);
    worst = std::max(worst, std::abs(run.loads.sensors[ct] / ct0 - 1.0));
  }
  std::printf("relaxed start: CT %.5e at the first step, largest change over half a revolution %.2e\n", ct0, worst);
  EXPECT_GT(ct0, 2.5e-3);
  EXPECT_LT(ct0, 4.5e-3);
  // TOLERANCE 5%: measured 0.57% on 2026-12-13 (3.7% recorded in session 4) with this one revolution of free wake (kept short for time); with
  // two revolutions (vlm_free_wake_hover, in process) CT stays within 0.2% over a revolution.
  EXPECT_LT(worst, 0.05);
}

TEST(VlmServerRelaxed, RelaxedStartOptionsAreChecked) {
  const auto error = [](const casefile::Case& c) -> std::string {
    try {
      Lockstep run(c);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no error)";
  };
  casefile::Case c = relaxedCase();
  c.mutable_participants(1)->mutable_vlm_aero()->set_prescribed_start(true);
  EXPECT_TRUE(contains(error(c), "vlm_aero.relaxed_start applies to VLM_FREE_WAKE without prescribed_start"))
      << error(c);
  c = relaxedCase();
  c.mutable_participants(1)->mutable_vlm_aero()->set_max_wake_rows(0);
  c.mutable_participants(1)->mutable_vlm_aero()->set_far_wake_revolutions(0.0);
  c.mutable_participants(1)->mutable_vlm_aero()->set_max_wake_age(1.0);  // a wake length, so no default wake
  EXPECT_TRUE(contains(error(c), "vlm_aero.relaxed_start needs vlm_aero.max_wake_rows >= 2")) << error(c);
  // With no wake length at all the default applies, which in edgewise flight has no rows to relax.
  c.mutable_participants(1)->mutable_vlm_aero()->set_max_wake_age(0.0);
  c.mutable_flight()->mutable_free_stream()->set_x(30.0);
  EXPECT_TRUE(contains(error(c), "relaxed_start applies to hover and axial flight, and the default wake found edgewise "
                                 "flight (mu 0.2)"))
      << error(c);
  c = relaxedCase();
  c.mutable_participants(1)->mutable_vlm_aero()->set_relaxed_start(false);
  c.mutable_participants(1)->mutable_vlm_aero()->set_relaxed_start_iterations(10);
  EXPECT_TRUE(contains(error(c), "relaxed_start_iterations applies to relaxed_start only")) << error(c);
}

// A hover case that sets no wake length gets the rotor default (rotor_wake_defaults.hpp): two
// revolutions of near wake, then a helical far wake whose end lies 4 diameters below the disk. The
// server says both in its log; the test reads them there (the far wake is not in any output).
casefile::Case defaultWakeCase() {
  auto loaded = cases::loadCase(sourceRoot() / "cases" / "vlm_hover.case");  // prescribed wake, 22.5 deg steps
  cases::inlineReferencedFiles(loaded);
  cases::applyDefaults(loaded.value);
  casefile::VlmAero& cfg = *loaded.value.mutable_participants(1)->mutable_vlm_aero();
  cfg.set_vtk_interval(0);
  cfg.set_max_wake_rows(0);
  cases::requireValid(loaded, adapters::modelInfo);
  return loaded.value;
}

TEST(VlmServerDefaultWake, HoverWithoutAWakeLengthGetsAFarWakeToFourDiameters) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  spdlog::default_logger()->sinks().push_back(sink);
  {
    Lockstep run(defaultWakeCase());
    for (int n = 0; n < 36; ++n) run.step(n);  // 33 node rows (2 x 16 + 1): truncated from step 32 on
  }
  spdlog::default_logger()->sinks().pop_back();
  std::string log;
  for (const std::string& line : sink->last_formatted()) log += line;
  EXPECT_TRUE(contains(log, "default wake (hover/axial flight, mu 0): 2 revolutions of near wake (33 node rows), then "
                            "a helical far wake to 40 m (4 diameters) below the disk"))
      << log;
  const auto at = log.find("its end ");
  ASSERT_NE(at, std::string::npos) << log;
  const double depth = std::stod(log.substr(at + 8));
  // TOLERANCE: whole far-wake segments, each 1/12 turn of the 6.2832 m/s descent (0.110 m) deep.
  const double segment = 6.2832 * 2.0 * std::numbers::pi / 30.0 / 12.0;
  std::printf("default wake: far-wake end %.4f m below the disk (4 diameters: 40 m)\n", depth);
  EXPECT_GE(depth, 40.0 - 1e-3);
  EXPECT_LT(depth, 40.0 + segment + 1e-3);

  // default_wake_diameters belongs to the default only.
  casefile::Case c = defaultWakeCase();
  c.mutable_participants(1)->mutable_vlm_aero()->set_max_wake_rows(40);
  c.mutable_participants(1)->mutable_vlm_aero()->set_default_wake_diameters(6.0);
  try {
    Lockstep bad(c);
    ADD_FAILURE() << "default_wake_diameters with max_wake_rows was accepted";
  } catch (const std::exception& e) {
    EXPECT_TRUE(contains(e.what(), "vlm_aero.default_wake_diameters applies to the default wake only")) << e.what();
  }
}

}  // namespace
}  // namespace swashplate::testing
