// The output folder of one run (DESIGN.md section 8). Every row is flushed as it is written, so a
// run that stops early keeps everything computed so far, and nothing is written twice.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace swashplate::orchestrator {

struct ColumnSpec {
  std::string name;  // "participant.channel"
  std::string unit;
};

// A CSV file: two header rows (names, then units), then one row per record.
class CsvWriter {
 public:
  CsvWriter() = default;
  // `preamble` (whole lines, e.g. "# key: value\n") goes before the two header rows.
  CsvWriter(const std::filesystem::path& path, const std::vector<ColumnSpec>& columns, const std::string& preamble = "");
  void row(const std::vector<double>& values);
  bool isOpen() const noexcept { return file_ != nullptr; }
  // Deferred: rows are flushed by flush() (the orchestrator calls it before it waits for anything,
  // so what it has accepted is on disk whenever the run can stop), not each by itself; a burst of
  // levels from batched reports then costs one write instead of one per row.
  void deferFlush(bool defer) noexcept { deferred_ = defer; }
  void flush();

 private:
  struct Closer {
    void operator()(std::FILE* f) const noexcept { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  std::filesystem::path path_;
  std::size_t width_ = 0;
  bool deferred_ = false;
};

class RunOutputs {
 public:
  explicit RunOutputs(std::filesystem::path directory);
  const std::filesystem::path& directory() const noexcept { return directory_; }

  // Writes a whole small file at once (resolved case, manifest, summary); replaces it atomically.
  void writeFile(const std::string& name, const std::string& content) const;

  CsvWriter histories;    // histories.csv: time, step and the recorded sensor channels
  CsvWriter couplingLog;  // coupling_log.csv: per step the wall time of each participant

 private:
  std::filesystem::path directory_;
};

}  // namespace swashplate::orchestrator
