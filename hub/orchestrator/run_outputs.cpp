#include "hub/orchestrator/run_outputs.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace swashplate::orchestrator {

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<ColumnSpec>& columns, const std::string& preamble)
    : file_(std::fopen(path.c_str(), "w")), path_(path), width_(columns.size()) {
  if (!file_) throw std::runtime_error(fmt::format("cannot write '{}': {}", path.string(), std::strerror(errno)));
  std::string names, units;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    names += (i ? "," : "") + columns[i].name;
    units += (i ? "," : "") + (columns[i].unit.empty() ? std::string("-") : columns[i].unit);
  }
  std::fprintf(file_.get(), "%s%s\n%s\n", preamble.c_str(), names.c_str(), units.c_str());
  std::fflush(file_.get());
}

void CsvWriter::row(const std::vector<double>& values) {
  if (!file_) return;
  if (values.size() != width_)
    throw std::logic_error(fmt::format("{}: row of {} values for {} columns", path_.string(), values.size(), width_));
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += fmt::format("{:.17g}", values[i]);  // round-trips exactly: runs are compared bit for bit
  }
  line += '\n';
  if (std::fputs(line.c_str(), file_.get()) < 0 || (!deferred_ && std::fflush(file_.get()) != 0))
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
}

void CsvWriter::flush() {
  if (file_ && std::fflush(file_.get()) != 0)
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
}

RunOutputs::RunOutputs(std::filesystem::path directory) : directory_(std::move(directory)) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output folder '{}': {}", directory_.string(), ec.message()));
}

void RunOutputs::writeFile(const std::string& name, const std::string& content) const {
  const auto path = directory_ / name;
  const auto tmp = directory_ / (name + ".tmp");
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << content;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", tmp.string()));
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace swashplate::orchestrator
