#include "adapters/cli/analyze.hpp"

#include "adapters/structure/structural_analysis.hpp"
#include "hub/case/case_validation.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace swashplate::adapters {

int analyzeCase(const casefile::Case& c, const std::string& path, const std::string& output,
                const std::string& participant) {
  constexpr int kBadInput = 2;
  int index = -1;
  std::string multibodies;
  for (int i = 0; i < c.participants_size(); ++i) {
    const auto& p = c.participants(i);
    if (!p.has_multibody()) continue;
    multibodies += (multibodies.empty() ? "'" : ", '") + p.name() + "'";
    if (participant.empty() ? index < 0 : p.name() == participant) index = i;
  }
  if (index < 0) {
    std::cerr << fmt::format("{}: {}: expected {}, found {}\n", path,
                             participant.empty() ? "participants" : "--participant",
                             participant.empty() ? "a STRUCTURE participant with model \"multibody\""
                                                 : "the name of a multibody participant (" +
                                                       (multibodies.empty() ? std::string("none") : multibodies) + ")",
                             participant.empty() ? "none" : "'" + participant + "'");
    return kBadInput;
  }
  const casefile::Participant& p = c.participants(index);
  if (!p.multibody().has_analysis()) {
    std::cerr << fmt::format("{}: participants[{}].multibody.analysis: expected an analysis block (kind STATIC, "
                             "STEADY_ROTATION, MODAL, FAN_PLOT, FLOQUET or BUCKLING) in participant '{}', found none\n",
                             path, index, p.name());
    return kBadInput;
  }
  const std::filesystem::path dir = output.empty() ? std::filesystem::path(c.output().directory()) : std::filesystem::path(output);
  try {
    AnalysisReport report = runAnalysis(p.multibody(), dir);
    {
      std::ofstream f(dir / "case.resolved.txt");
      f << cases::resolvedText(c);
      std::ofstream s(dir / "analysis_summary.txt");
      s << report.summary;
      if (!f || !s) throw AnalysisError("cannot write into " + dir.string());
    }
    report.files.insert(report.files.begin(), {"case.resolved.txt", "analysis_summary.txt"});
    std::cout << fmt::format("{}: participant '{}' (standalone structural analysis: no coupling, no DDS)\n", path, p.name())
              << report.summary;
    std::cout << fmt::format("wrote {} files to {}/ ({}{})\n", report.files.size(), dir.string(),
                             fmt::join(report.files.begin(), report.files.begin() + std::min<std::size_t>(report.files.size(), 6), ", "),
                             report.files.size() > 6 ? ", ..." : "");
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << fmt::format("{}: participants[{}]: {}\n", path, index, e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << fmt::format("{}: analysis failed: {}\n", path, e.what());
    return 1;
  }
}

}  // namespace swashplate::adapters
