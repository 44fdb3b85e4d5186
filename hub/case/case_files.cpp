#include "hub/case/case_files.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace swashplate::cases {
namespace {

// Whole file as text; on failure returns false with the OS's reason in `error`.
bool readText(const std::filesystem::path& path, std::string& text, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "is a directory";
    return false;
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = errno != 0 ? std::strerror(errno) : "cannot be opened";
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    error = errno != 0 ? std::strerror(errno) : "read error";
    return false;
  }
  text = std::move(buffer).str();
  return true;
}

}  // namespace

void inlineReferencedFiles(LoadedCase& loaded) {
  std::vector<Diagnostic> problems;
  const auto error = [&](const std::string& field, std::string message) {
    const SourceLocation at = loaded.locator.nearest(field);
    problems.push_back(Diagnostic{loaded.file.string(), at.line, at.column, field, std::move(message)});
  };
  const std::filesystem::path folder = loaded.file.parent_path();
  std::map<std::string, int> first_by_name;
  auto& airfoils = *loaded.value.mutable_airfoils();
  for (int i = 0; i < airfoils.size(); ++i) {
    casefile::AirfoilFile& airfoil = airfoils[i];
    const std::string at = "airfoils[" + std::to_string(i) + "]";
    if (airfoil.name().empty()) {
      error(at + ".name", "expected an airfoil name (Station.airfoil refers to it), found ''");
    } else if (const auto [first, inserted] = first_by_name.emplace(airfoil.name(), i); !inserted) {
      const int line = loaded.locator.nearest("airfoils[" + std::to_string(first->second) + "].name").line;
      error(at + ".name", "expected unique airfoil names, found '" + airfoil.name() + "' again (first on line " +
                              std::to_string(line) + ")");
    }
    // The content a server uses must be the file's, or a case could not be re-run from its files.
    if (loaded.locator.line(at + ".content") > 0) {
      error(at + ".content", "expected no content (the loader fills it from 'path'), found it written in the case (a "
                                 "case.resolved.txt carries its tables: run the original case file instead)");
    }
    if (airfoil.path().empty()) {
      error(at + ".path", "expected the path of the airfoil table file, relative to the case file, found ''");
      continue;
    }
    const std::filesystem::path file = std::filesystem::path(airfoil.path()).is_absolute()
                                           ? std::filesystem::path(airfoil.path())
                                           : folder / airfoil.path();
    std::string text, why;
    if (!readText(file, text, why)) {
      error(at + ".path", "cannot read airfoil table '" + airfoil.path() + "' (" + file.string() + "): " + why);
      continue;
    }
    airfoil.set_content(std::move(text));
  }
  if (!problems.empty()) throw CaseInvalid(std::move(problems));
}

}  // namespace swashplate::cases
