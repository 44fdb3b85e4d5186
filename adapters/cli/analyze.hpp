// `swashplate analyze CASE [--output DIR] [--participant NAME]`: the standalone structural analysis
// (Multibody.analysis) of a case's multibody participant, in process (no coupling, no DDS):
// adapters/structure/structural_analysis.hpp.
#pragma once

#include "case.pb.h"

#include <string>

namespace swashplate::adapters {

// `c` is the loaded, defaulted and validated case from `path`. Writes the results and the resolved
// case to `output` (empty: the case's output.directory) and prints a summary. Returns 0, 2 for bad
// input (no multibody participant of that name, no analysis block), 1 when the analysis fails.
int analyzeCase(const casefile::Case& c, const std::string& path, const std::string& output,
                const std::string& participant);

}  // namespace swashplate::adapters
