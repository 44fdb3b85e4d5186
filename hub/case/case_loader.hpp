#pragma once

#include <filesystem>
#include <string_view>

#include "case.pb.h"
#include "hub/case/diagnostic.hpp"
#include "hub/case/field_locator.hpp"

namespace swashplate::cases {

// A parsed case with where each field was written, for semantic messages that name a line.
struct LoadedCase {
  casefile::Case value;
  std::filesystem::path file;
  FieldLocator locator;
};

// Parses a protobuf text-format case file. Throws CaseInvalid naming file, line and column (and the
// field when protobuf's error names one) on any syntax error, unknown field or unknown enum value,
// and when the file cannot be read.
casefile::Case loadCaseText(const std::filesystem::path& file);

// Same, keeping field locations.
LoadedCase loadCase(const std::filesystem::path& file);

// Same, from text already in memory; `file_for_messages` is only used in diagnostics.
LoadedCase parseCase(std::string_view text, const std::filesystem::path& file_for_messages);

}  // namespace swashplate::cases
