// The "library" controller server over real processes: the split oscillator closed by the example
// C controller (adapters/control/examples/pd_controller.c) against the built-in "pd" model, the
// refusal of broken libraries, and sensor faults applied before the library sees the sensors.
// Every run has its own DDS domain in 180..189, so the tests can run at the same time as others.
#include "tests/support/run_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace swashplate::testing {
namespace {

constexpr double kKp = 20.0;      // N/m
constexpr double kKd = 2.0;       // N s/m
constexpr double kDt = 1e-3;      // s
constexpr double kEnd = 0.3;      // s: short runs keep the suite well under 30 s
constexpr double kBias = 0.25;    // m
constexpr double kBiasStart = 0.0505;  // s, between samples so no time level sits on a window edge
constexpr double kBiasEnd = 0.1005;    // s

// The split oscillator with mass 1 driven by the actuator "pd.force" of a controller named "pd",
// described by `controller` (a participant's model line and configuration block).
std::string closedLoopCase(const std::string& controller) {
  std::string text = oscillatorCase("SERIAL", kDt, kEnd);
  const std::string structure_config = "x0: 1 v0: 0 }";
  text.replace(text.find(structure_config), structure_config.size(), "x0: 1 v0: 0 actuator: \"pd.force\" }");
  return text + fmt::format("participants {{\n  name: \"pd\" role: CONTROL {}\n}}\n", controller);
}

std::string builtinPd() {
  return fmt::format(R"(model: "pd" pd_controller {{ position_sensor: "mass1.x" rate_sensor: "mass1.v"
    kp: {} kd: {} actuator: "force" unit: "N" }})",
                     kKp, kKd);
}

// The library controller; `extra` goes into its block (faults).
std::string libraryPd(const std::string& library, const std::string& extra = "") {
  return fmt::format(R"(model: "library" library_controller {{ library: "{}" config: "kp={} kd={}"
    sensors: "mass1.x" sensors: "mass1.v" actuators {{ name: "force" unit: "N" }} {} }})",
                     library, kKp, kKd, extra);
}

struct RunResult {
  CommandResult result;
  Csv csv;
};

RunResult run(const TempDir& dir, const std::string& name, const std::string& text, int domain) {
  writeFile(dir / (name + ".case"), text);
  const auto out = dir / name;
  RunResult r{runSwashplate({"run", (dir / (name + ".case")).string(), "--output", out.string(), "--domain",
                       std::to_string(domain), "-q"}),
        {}};
  if (r.result.exit_code == 0) r.csv = readCsv(out / "histories.csv");
  return r;
}

void expectSameHistories(const Csv& a, const Csv& b) {
  ASSERT_EQ(a.names, b.names);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) ASSERT_EQ(a.rows[i], b.rows[i]) << "row " << i;
}

// Validation: the example library computes the same expression as the built-in model, so the two
// closed loops agree bit for bit in every channel at every step.
TEST(ControlLibraryValidation, ExampleLibraryMatchesBuiltinPdBitForBit) {
  TempDir dir("control-library-pd");
  const RunResult builtin = run(dir, "builtin", closedLoopCase(builtinPd()), 180);
  ASSERT_EQ(builtin.result.exit_code, 0) << builtin.result.output;
  const RunResult library = run(dir, "library", closedLoopCase(libraryPd(SWASHPLATE_EXAMPLE_CONTROLLER)), 181);
  ASSERT_EQ(library.result.exit_code, 0) << library.result.output;
  EXPECT_GT(library.csv.rows.size(), 100u);
  expectSameHistories(builtin.csv, library.csv);
  // The loop is closed: the force is not identically zero.
  const auto u = library.csv.column("pd.force");
  EXPECT_NE(library.csv.rows.back()[u], 0.0);
}

void expectFailure(const std::string& library, int domain, const std::string& what) {
  TempDir dir("control-library-bad");
  const RunResult r = run(dir, "bad", closedLoopCase(libraryPd(library)), domain);
  EXPECT_EQ(r.result.exit_code, 1) << r.result.output;
  EXPECT_NE(r.result.output.find(library), std::string::npos) << r.result.output;
  EXPECT_NE(r.result.output.find(what), std::string::npos) << r.result.output;
  // The run's own verdict names the cause, not a consequence in another participant.
  const auto verdict = r.result.output.find("run stopped");
  ASSERT_NE(verdict, std::string::npos) << r.result.output;
  const std::string line = r.result.output.substr(verdict, r.result.output.find('\n', verdict) - verdict);
  EXPECT_NE(line.find(what), std::string::npos) << line;
}

TEST(ControlLibraryBad, WrongAbiVersionFailsNamingLibraryAndVersions) {
  expectFailure(SWASHPLATE_WRONG_ABI_CONTROLLER, 182, "has ABI version 99, expected 1");
}

TEST(ControlLibraryBad, MissingStepSymbolFailsNamingIt) {
  expectFailure(SWASHPLATE_MISSING_STEP_CONTROLLER, 183, "required symbol 'swashplate_controller_step'");
}

TEST(ControlLibraryBad, NanActuatorFailsNamingChannel) {
  expectFailure(SWASHPLATE_NAN_CONTROLLER, 184, "returned nan for actuator 'force'");
}

// A bias on the position sensor in [t0, t1): the library sees x + bias there and x elsewhere,
// which the recorded force shows exactly (u at level n comes from the sensors of level n).
TEST(ControlLibraryFaults, BiasShiftsTheSensorOnlyInItsWindow) {
  TempDir dir("control-library-bias");
  const std::string fault = fmt::format(
      R"(faults {{ channel: "mass1.x" kind: BIAS magnitude: {} start_time: {} end_time: {} }})", kBias, kBiasStart,
      kBiasEnd);
  const RunResult r = run(dir, "bias", closedLoopCase(libraryPd(SWASHPLATE_EXAMPLE_CONTROLLER, fault)), 185);
  ASSERT_EQ(r.result.exit_code, 0) << r.result.output;
  const auto t = r.csv.column("time"), x = r.csv.column("mass1.x"), v = r.csv.column("mass1.v");
  const auto u = r.csv.column("pd.force");
  int inside = 0;
  for (const auto& row : r.csv.rows) {
    const bool active = row[t] >= kBiasStart && row[t] < kBiasEnd;
    inside += active ? 1 : 0;
    const double seen = active ? row[x] + kBias : row[x];
    ASSERT_EQ(row[u], -kKp * seen - kKd * row[v]) << "t = " << row[t];
  }
  EXPECT_EQ(inside, 50);  // samples 0.051 .. 0.100 s
}

// Seeded noise: two runs give the same histories bit for bit, and the noise does act.
TEST(ControlLibraryFaults, SeededNoiseIsReproducible) {
  TempDir dir("control-library-noise");
  const std::string fault = R"(faults { channel: "mass1.v" kind: NOISE magnitude: 0.01 seed: 42 })";
  const std::string text = closedLoopCase(libraryPd(SWASHPLATE_EXAMPLE_CONTROLLER, fault));
  const RunResult a = run(dir, "a", text, 186);
  ASSERT_EQ(a.result.exit_code, 0) << a.result.output;
  const RunResult b = run(dir, "b", text, 187);
  ASSERT_EQ(b.result.exit_code, 0) << b.result.output;
  expectSameHistories(a.csv, b.csv);
  const auto x = a.csv.column("mass1.x"), v = a.csv.column("mass1.v"), u = a.csv.column("pd.force");
  int noisy = 0;
  for (const auto& row : a.csv.rows) noisy += row[u] != -kKp * row[x] - kKd * row[v] ? 1 : 0;
  EXPECT_EQ(noisy, static_cast<int>(a.csv.rows.size()));
}

}  // namespace
}  // namespace swashplate::testing
