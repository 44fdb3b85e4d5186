// The standalone structural analyses of a case's Multibody block (Multibody.analysis, idl/case.proto):
// static, steady rotation, modal, fan plot, implicit Floquet and buckling, run by
// `swashplate analyze CASE` in process on the model that buildMultibody makes (no coupling, no DDS,
// no aero loads: the loads are the block's constant point loads and gravity). The solvers are
// solvers/structure's (static_solver, steady_rotation, modal_analysis, fan_plot, floquet); this file
// checks the analysis block, resolves its defaults, runs it and writes CSV files with headers of
// names and units.
#pragma once

#include "adapters/structure/multibody_model.hpp"
#include "case.pb.h"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::adapters {

// Problems of Multibody.analysis (fields "multibody.analysis.<field>"), found without running it:
// the kind, fields the kind does not use, ranges, the rotor joint (a driven REVOLUTE with a
// constant-rate time function) and the rotation axis. Empty when valid or when there is no block.
std::vector<MultibodyProblem> checkAnalysis(const casefile::Multibody& config);

// A solver that did not converge, or options the solver refused: the message says which analysis,
// where (speed, load factor) and why.
struct AnalysisError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct AnalysisReport {
  std::string summary;              // a few lines for the terminal
  std::vector<std::string> files;   // written, relative to the output folder
};

// Runs the analysis of `config` (which must pass checkMultibody and checkAnalysis) and writes its
// results into `output` (created if missing). Throws AnalysisError when a solver fails,
// std::invalid_argument on an invalid block.
AnalysisReport runAnalysis(const casefile::Multibody& config, const std::filesystem::path& output);

}  // namespace swashplate::adapters
