#include "hub/case/case_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/text_format.h>

namespace swashplate::cases {
namespace {

namespace pb = google::protobuf;

// Turns protobuf's parse errors into Diagnostics instead of letting them go to stderr.
class DiagnosticCollector final : public pb::io::ErrorCollector {
 public:
  DiagnosticCollector(std::string file, std::string_view text) : file_(std::move(file)), text_(text) {}

  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    Diagnostic diagnostic;
    diagnostic.file = file_;
    diagnostic.field = fieldNamedIn(message);
    diagnostic.message = message;
    if (line >= 0) {
      diagnostic.line = line + 1;
      diagnostic.column = column >= 0 ? column + 1 : 0;
      pointAtName(diagnostic, line, column, message);
    }
    diagnostics_.push_back(std::move(diagnostic));
  }

  std::vector<Diagnostic>& diagnostics() { return diagnostics_; }

 private:
  // protobuf's messages quote the field: `... has no field named "nme".`, `... for field "role".`,
  // `Field "b" is specified along with field "a", ...` (the first quoted one is the offender).
  static std::string fieldNamedIn(const std::string& message) {
    static const std::regex kField(R"(field (?:named )?\"([^\"]+)\")", std::regex::icase);
    std::smatch match;
    return std::regex_search(message, match, kField) ? match[1].str() : std::string();
  }

  // protobuf reports at the token after the offending one (the ':' or even the next line). Move the
  // position back to the name the user has to fix: the unknown enum value, else the field.
  void pointAtName(Diagnostic& diagnostic, int line, int column, const std::string& message) const {
    static const std::regex kUnknownEnum(R"(Unknown enumeration value of \"([^\"]+)\")");
    std::smatch match;
    const std::string name =
        std::regex_search(message, match, kUnknownEnum) ? match[1].str() : diagnostic.field;
    if (name.empty()) return;
    // The offender is on the reported line before the column, or on one of the two lines above.
    for (int l = line; l >= 0 && l >= line - 2; --l) {
      std::string_view text = lineText(l);
      if (l == line) text = text.substr(0, std::min(text.size(), static_cast<std::size_t>(std::max(column, 0))));
      const std::size_t at = rfindWord(text, name);
      if (at != std::string_view::npos) {
        diagnostic.line = l + 1;
        diagnostic.column = static_cast<int>(at) + 1;
        return;
      }
    }
  }

  // Last occurrence of `word` in `text` that is a whole identifier (not part of a longer one).
  static std::size_t rfindWord(std::string_view text, std::string_view word) {
    const auto isIdentifier = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
    };
    for (std::size_t at = text.rfind(word); at != std::string_view::npos;
         at = at == 0 ? std::string_view::npos : text.rfind(word, at - 1)) {
      const std::size_t end = at + word.size();
      if ((at == 0 || !isIdentifier(text[at - 1])) && (end == text.size() || !isIdentifier(text[end]))) {
        return at;
      }
    }
    return std::string_view::npos;
  }

  std::string_view lineText(int wanted) const {
    std::size_t begin = 0;
    for (int l = 0; l < wanted; ++l) {
      const std::size_t newline = text_.find('\n', begin);
      if (newline == std::string_view::npos) return {};
      begin = newline + 1;
    }
    const std::size_t end = text_.find('\n', begin);
    return text_.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin);
  }

  std::string file_;
  std::string_view text_;
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace

LoadedCase parseCase(std::string_view text, const std::filesystem::path& file_for_messages) {
  const std::string file = file_for_messages.string();
  if (text.size() > static_cast<std::size_t>(INT_MAX)) {
    throw CaseInvalid({Diagnostic{file, 0, 0, "", "case file too large (" + std::to_string(text.size()) + " bytes)"}});
  }

  LoadedCase loaded;
  loaded.file = file_for_messages;
  DiagnosticCollector collector(file, text);
  pb::TextFormat::ParseInfoTree tree;
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.WriteLocationsTo(&tree);
  pb::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  const bool parsed = parser.Parse(&input, &loaded.value);
  if (!parsed || !collector.diagnostics().empty()) {
    if (collector.diagnostics().empty()) {
      collector.diagnostics().push_back(Diagnostic{file, 0, 0, "", "cannot parse case text"});
    }
    throw CaseInvalid(std::move(collector.diagnostics()));
  }
  loaded.locator = FieldLocator::fromParseInfo(*casefile::Case::descriptor(), tree);
  return loaded;
}

LoadedCase loadCase(const std::filesystem::path& file) {
  const auto cannotRead = [&](const std::string& why) {
    return CaseInvalid({Diagnostic{file.string(), 0, 0, "", "cannot read case file: " + why}});
  };
  std::error_code error;
  if (std::filesystem::is_directory(file, error)) throw cannotRead("is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw cannotRead(std::strerror(errno));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw cannotRead(std::strerror(errno));
  return parseCase(contents.str(), file);
}

casefile::Case loadCaseText(const std::filesystem::path& file) { return std::move(loadCase(file).value); }

}  // namespace swashplate::cases
