// Helpers for integration tests that start the real `swashplate` binary as separate processes.
#pragma once

#include "hub/launcher/child_process.hpp"

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace swashplate::testing {

std::filesystem::path binary();  // the swashplate executable under test

// A fresh, empty folder for one test, removed at the end unless the test failed.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;  // 124 when the timeout killed it
  std::string output;  // stdout and stderr
};

// Runs `swashplate ARGS` to completion (bounded by `timeout`), capturing its output.
CommandResult runSwashplate(const std::vector<std::string>& args, std::chrono::seconds timeout = std::chrono::seconds(60));

// Starts `swashplate ARGS` in the background, its output going to `log`.
launcher::ChildProcess startSwashplate(const std::string& name, const std::vector<std::string>& args,
                                       const std::filesystem::path& log);

void writeFile(const std::filesystem::path& path, const std::string& content);
std::string readFile(const std::filesystem::path& path);

struct Csv {
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const;  // throws when missing
};
Csv readCsv(const std::filesystem::path& path);

// Participant name -> pid, from a run's manifest.json.
std::map<std::string, int> manifestPids(const std::filesystem::path& manifest);
// True while the process exists and is not a zombie.
bool processAlive(int pid);
// Polls `condition` every 20 ms until it holds or `timeout` passes.
bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

// The split-oscillator case of cases/split_oscillator.case with the given scheme and time step.
std::string oscillatorCase(const std::string& scheme, double dt, double end, bool aero_external = false);
// Null-physics structure and aero with `stations` nodes on one surface; `aero_config` goes into
// the aero's null_physics block (fault injection); extra text is appended to the coupling block.
std::string nullCase(int stations, double end, const std::string& aero_config = "", const std::string& coupling = "",
                     bool aero_external = false);

}  // namespace swashplate::testing
