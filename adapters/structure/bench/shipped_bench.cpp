// structure_shipped_bench: the SHIPPED BO105-like rotor (cases/bo105_hover.case) as users run it
// (issue 3, benchmark; `scripts/bench structure` runs it after structure_bench).
// The case is loaded and its airfoil files inlined as `swashplate run` does, then its two servers
// are built by the same factories the server processes use (adapters/models.cpp: the multibody
// structure server, adapters/structure/multibody_server.cpp, and the strip-theory aero server) and
// driven in this one process through the runtime::Server interface in the serial order of the
// orchestrator: structure advance(loads(n)) -> kinematics(n+1), aero advance(kinematics(n+1)) ->
// loads(n+1). So the structure does exactly the coupled run's work per step (station loads to
// nodes, actuator ramps, the Newton solve with the case's solver settings, marker kinematics of
// the four surfaces, the twelve sensors), under the live strip-theory loads of the hover the case
// describes (they change every step: start-up flapping, lag ringing), without DDS. Only the
// structure's advance() is timed (CPU time of the process, and the wall time of each call for a
// median comparable with coupling_log.csv's `rotor.wall`); the aero's steps are not counted.
// The split comes from the server's own clocks (multibodyProfile: load distribution, solve,
// marker kinematics, sensors) and the solver's (residual, matrix, factor, triangular solves).
// Printed: us per step and per iteration, iterations per step, the split, the real-time factor
// (simulated time / structure CPU time), and the final tip flap and shaft thrust (to compare
// variants: a faster setting must land on the same answer within the Newton tolerance).
// Options:
//   --case FILE     another case (default: the source tree's cases/bo105_hover.case)
//   --steps N       N steps (default: the case's whole run, 720 steps; more for profiling)
//   --solver TEXT   replace the rotor's `solver { }` block (protobuf text format of MbSolver), for A/B
//   --history FILE  the rotor's sensor channels after every step as CSV (step, then the channels)
// Ends with `RESULT structure_shipped_bo105_realtime_factor=<x>`.
#include "adapters/models.hpp"
#include "adapters/structure/multibody_server.hpp"
#include "case.pb.h"
#include "hub/case/case_files.hpp"
#include "hub/case/case_loader.hpp"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#ifndef SWASHPLATE_SOURCE_DIR_STRING
#error "SWASHPLATE_SOURCE_DIR_STRING must be defined (adapters/CMakeLists.txt)"
#endif

namespace {

using namespace swashplate;

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int usage(const char* message) {
  std::fprintf(stderr, "structure_shipped_bench: %s (options: --case FILE, --steps N, --solver TEXT, --history FILE)\n", message);
  return 2;
}

int channelIndex(const std::vector<protocol::Channel>& channels, const std::string& name) {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = std::string(SWASHPLATE_SOURCE_DIR_STRING) + "/cases/bo105_hover.case";
  long maxSteps = -1;
  std::string solverText;
  bool replaceSolver = false;
  std::string historyFile;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (i + 1 >= argc) return usage(("option " + key + " needs a value").c_str());
    const std::string value = argv[i + 1];
    if (key == "--case") {
      file = value;
    } else if (key == "--steps") {
      char* end = nullptr;
      maxSteps = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || maxSteps <= 0)
        return usage(("--steps expects a positive integer, found '" + value + "'").c_str());
    } else if (key == "--history") {
      historyFile = value;
    } else if (key == "--solver") {
      solverText = value;
      replaceSolver = true;
    } else {
      return usage(("unknown option '" + key + "'").c_str());
    }
  }
  try {
    cases::LoadedCase loaded = cases::loadCase(file);
    cases::inlineReferencedFiles(loaded);
    casefile::Case& c = loaded.value;
    const casefile::Participant* structure = nullptr;
    const casefile::Participant* aero = nullptr;
    for (auto& p : *c.mutable_participants()) {
      if (p.role() == casefile::STRUCTURE && p.has_multibody()) {
        if (replaceSolver) {
          casefile::MbSolver s;
          if (!google::protobuf::TextFormat::ParseFromString(solverText, &s))
            return usage(("--solver: not a valid MbSolver text: '" + solverText + "'").c_str());
          *p.mutable_multibody()->mutable_solver() = s;
        }
        structure = &p;
      }
      if (p.role() == casefile::AERO) aero = &p;
    }
    if (structure == nullptr || aero == nullptr) {
      std::fprintf(stderr, "structure_shipped_bench: %s: expected a multibody structure and an aero participant\n",
                   file.c_str());
      return 1;
    }
    const double dt = c.time().dt();
    long steps = std::lround((c.time().end() - c.time().start()) / dt);
    if (maxSteps > 0) steps = maxSteps;
    std::unique_ptr<runtime::Server> rotor = adapters::makeServer(c, *structure);
    std::unique_ptr<runtime::Server> air = adapters::makeServer(c, *aero);
    rotor->connect({}, {});
    air->connect({}, {});
    const std::vector<protocol::Channel> channels = rotor->sensorChannels();
    const int tipFlap = channelIndex(channels, "tip_flap");
    const int thrust = channelIndex(channels, "shaft_thrust");
    runtime::StepOutputs kinematics;
    runtime::StepOutputs loads;
    const double t0 = c.time().start();
    rotor->initialize({0, t0, {}, {}}, kinematics);
    air->initialize({0, t0, kinematics.surfaces, {}}, loads);
    std::FILE* history = historyFile.empty() ? nullptr : std::fopen(historyFile.c_str(), "w");
    if (!historyFile.empty() && history == nullptr) {
      std::fprintf(stderr, "structure_shipped_bench: cannot write --history file '%s'\n", historyFile.c_str());
      return 1;
    }
    if (history != nullptr) {
      std::fprintf(history, "step");
      for (const auto& ch : channels) std::fprintf(history, ",%s", ch.name.c_str());
      std::fprintf(history, "\n");
    }
    std::vector<double> wall;
    wall.reserve(static_cast<std::size_t>(steps));
    double cpu = 0.0;
    for (long n = 0; n < steps; ++n) {
      const auto step = static_cast<std::int32_t>(n);
      const double tn = t0 + static_cast<double>(n) * dt;
      const runtime::StepContext ctx{{1, step, 0, 0}, tn, dt, protocol::Scheme::Serial};
      const double c0 = cpuSeconds();
      const auto w0 = std::chrono::steady_clock::now();
      rotor->advance(ctx, {step, tn, loads.surfaces, {}}, kinematics);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
      cpu += cpuSeconds() - c0;
      air->advance(ctx, {step + 1, tn + dt, kinematics.surfaces, {}}, loads);
      if (history != nullptr) {
        std::fprintf(history, "%ld", n + 1);
        for (const double v : kinematics.sensors) std::fprintf(history, ",%.17g", v);
        std::fprintf(history, "\n");
      }
    }
    if (history != nullptr) std::fclose(history);
    const adapters::MultibodyProfile profile = adapters::multibodyProfile(*rotor).value();
    std::vector<double> sorted = wall;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    double wallTotal = 0.0;
    for (const double w : wall) wallTotal += w;
    const double perStep = 1e6 / static_cast<double>(steps);
    const double toCpu = cpu / wallTotal;  // the wall-clock split applied as shares of the CPU time
    const structure::DynamicStats& s = profile.solver;
    const double iterations = static_cast<double>(profile.iterations) / static_cast<double>(steps);
    const double other = profile.solveSeconds - s.residualSeconds - s.jacobianSeconds - s.factorSeconds - s.solveSeconds;
    std::printf("shipped %s (%s), %ld steps of %.6g s (%.4g s simulated), solver { %s }\n", c.name().c_str(),
                file.c_str(), steps, dt, static_cast<double>(steps) * dt,
                structure->multibody().solver().ShortDebugString().c_str());
    std::printf("  structure advance(): %.1f us/step CPU (median wall %.1f us, mean wall %.1f us), %.2f iterations/step "
                "(%.1f us/iteration), %.3f matrices/step, %ld step cuts\n",
                cpu * perStep, 1e6 * median, wallTotal * perStep, iterations, cpu * perStep / iterations,
                static_cast<double>(s.jacobianEvaluations) / static_cast<double>(steps), s.stepCuts);
    std::printf("  split (CPU us/step): loads %.1f | solve %.1f = residual %.1f + matrix %.1f + factor %.1f + "
                "triangular solves %.1f + solver other %.1f | markers %.1f | sensors %.1f\n",
                profile.loadSeconds * toCpu * perStep, profile.solveSeconds * toCpu * perStep,
                s.residualSeconds * toCpu * perStep, s.jacobianSeconds * toCpu * perStep,
                s.factorSeconds * toCpu * perStep, s.solveSeconds * toCpu * perStep, other * toCpu * perStep,
                profile.markerSeconds * toCpu * perStep, profile.sensorSeconds * toCpu * perStep);
    if (tipFlap >= 0 && thrust >= 0)
      std::printf("  final tip_flap %.10f m, shaft_thrust %.6f N\n", kinematics.sensors[static_cast<std::size_t>(tipFlap)],
                  kinematics.sensors[static_cast<std::size_t>(thrust)]);
    const double factor = static_cast<double>(steps) * dt / cpu;
    std::printf("  x%.2f real time (CPU), x%.2f by the median wall step\n", factor, dt / median);
    std::printf("RESULT structure_shipped_bo105_realtime_factor=%.3f\n", factor);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "structure_shipped_bench: %s\n", e.what());
    return 1;
  }
}
