#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace swashplate::cases {

// One problem found in a case file, located like a compiler error so editors can jump to it.
struct Diagnostic {
  std::string file;
  int line = 0;    // 1-based; 0: unknown
  int column = 0;  // 1-based; 0: unknown
  std::string field;  // field path, e.g. participants[2].name; empty: none
  std::string message;

  // "FILE:LINE:COL: field 'FIELD': MESSAGE"; line/col omitted when 0, field part when empty.
  std::string format() const;
};

// Thrown when a case cannot be used; carries every problem found, not just the first.
class CaseInvalid : public std::runtime_error {
 public:
  explicit CaseInvalid(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const;

 private:
  std::vector<Diagnostic> diagnostics_;
};

// All diagnostics formatted, one per line (no trailing newline).
std::string formatDiagnostics(const std::vector<Diagnostic>& diagnostics);

}  // namespace swashplate::cases
