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
  int resolution = 1024;
  int holdout_every = 10;  // separate's --holdout-every (photos kept for the report)
  std::string lights;  // relight's light file; default: SHOOT/lights.json when present
  std::string method = "ibr";

  void Check() const;
};

const std::vector<std::string>& StageNames();

// The argument list of one stage's executable for this run.
std::vector<std::string> StageArguments(const std::string& stage, const RunOptions& options);

// Runs `program` with `args` as a child process (no shell) and returns its exit status.
int RunProgram(const std::filesystem::path& program, const std::vector<std::string>& args);

// The folder holding relume's stage executables (the driver's own folder).
std::filesystem::path ExecutableDir();

}  // namespace relume
