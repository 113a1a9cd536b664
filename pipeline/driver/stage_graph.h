// The pipeline's stages in order and how `relume run` invokes each one's executable.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relume {

struct RunOptions {
  std::filesystem::path shoot;
  std::filesystem::path workspace;
  std::string import_cameras;
  std::string import_mesh;
  std::string from, to, only;
  bool force = false;
  // These override the shoot's configuration (shoot_config.h); unset (0 / empty) leaves it.
  int resolution = 0;
  int holdout_every = -1;  // separate's --holdout-every; -1 leaves the configuration's
  std::string lights;      // relight's light file; default: SHOOT/lights.json when present
  std::string method;
  std::string config;  // --config FILE
  int threads = 0;     // every stage's --threads (0: all cores)

  void Check() const;
};

const std::vector<std::string>& StageNames();

// The argument list of one stage's executable for this run: where it reads and writes, the
// resolved configuration WS/config.toml (which holds every other setting) and --force.
std::vector<std::string> StageArguments(const std::string& stage, const RunOptions& options);

struct ProgramUsage {
  double seconds = 0;          // wall clock
  double peak_memory_mib = 0;  // the program's peak resident memory, or its largest child's
};

// Runs `program` with `args` as a child process (no shell) and returns its exit status;
// `usage`, when given, receives its wall time and peak memory.
int RunProgram(const std::filesystem::path& program, const std::vector<std::string>& args,
               ProgramUsage* usage = nullptr);

// The folder holding relume's stage executables (the driver's own folder).
std::filesystem::path ExecutableDir();

}  // namespace relume
