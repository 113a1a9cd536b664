// Running the pipeline's executables from tests: the suzanne shoot, a command runner that
// captures output, `relume run` arguments, and the shared base workspace (a run on the
// suzanne shoot at --resolution 128 with imported truth cameras and mesh, to bake), built
// once per build tree under a file lock and shared by every stage test.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relume::testing {

// The suzanne shoot and truth: the project's sample when complete, else the shared dataset
// (empty when neither is there).
std::filesystem::path Suzanne();

struct Result {
  int status = -1;
  std::string output;
};

// `s` single-quoted for the shell.
std::string Quote(const std::string& s);

// Runs `command_line` through the shell, stdout and stderr captured together (via a log file
// under `log_dir`, removed afterwards).
Result Shell(const std::string& command_line, const std::filesystem::path& log_dir);

// Runs BinDir()/program with `args`, stdout and stderr captured together.
Result Exec(const std::string& program, const std::vector<std::string>& args,
            const std::filesystem::path& log_dir);

// Arguments for `relume run` on `shoot` into `ws`, importing truth/cameras.json and a mesh
// (truth/mesh.obj unless `mesh` is given), at `resolution`, followed by `extra`.
std::vector<std::string> RunArgs(const std::filesystem::path& shoot,
                                 const std::filesystem::path& ws,
                                 const std::filesystem::path& truth,
                                 const std::vector<std::string>& extra = {},
                                 const std::filesystem::path& mesh = {},
                                 const std::string& resolution = "128");

// The shared base workspace, built (or found up to date) under a lock.
std::filesystem::path BaseWorkspace();

}  // namespace relume::testing
