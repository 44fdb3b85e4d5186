#include "hub/case/diagnostic.hpp"

#include <utility>

namespace swashplate::cases {

std::string Diagnostic::format() const {
  std::string out = file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  if (!out.empty()) out += ": ";
  if (!field.empty()) out += "field '" + field + "': ";
  out += message;
  return out;
}

std::string formatDiagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& diagnostic : diagnostics) {
    if (!out.empty()) out += '\n';
    out += diagnostic.format();
  }
  return out;
}

CaseInvalid::CaseInvalid(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(diagnostics.empty() ? std::string("invalid case")
                                             : formatDiagnostics(diagnostics)),
      diagnostics_(std::move(diagnostics)) {}

const std::vector<Diagnostic>& CaseInvalid::diagnostics() const { return diagnostics_; }

}  // namespace swashplate::cases
