#include "relume/mesh_poisson.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"

extern char** environ;

namespace relume {
namespace {

fs::path Which(const std::string& name) {
  const fs::path found = FindProgram(name);
  if (!found.empty()) return found;
  Fail(
      "cannot find the '{}' program in PATH (COLMAP's poisson_mesher builds the surface; "
      "install colmap)",
      name);
}

}  // namespace

Mesh PoissonReconstruct(const fs::path& points_ply, const fs::path& mesh_ply,
                        const fs::path& log_path, const PoissonOptions& o) {
  const fs::path exe = Which(o.colmap);
  std::vector<std::string> args = {exe.string(),
                                   "poisson_mesher",
                                   "--input_path",
                                   points_ply.string(),
                                   "--output_path",
                                   mesh_ply.string(),
                                   "--PoissonMeshing.depth",
                                   std::to_string(o.depth),
                                   "--PoissonMeshing.trim",
                                   fmt::format("{}", o.DensityTrim()),
                                   "--PoissonMeshing.point_weight",
                                   fmt::format("{}", o.point_weight),
                                   "--PoissonMeshing.num_threads",
                                   std::to_string(o.num_threads)};
  std::string command;
  for (const std::string& a : args) command += (command.empty() ? "" : " ") + a;
  spdlog::info("running {}", command);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // The child's environment, with OpenMP threads that sleep rather than spin when idle.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "OMP_WAIT_POLICY=", 16) != 0) env_strings.push_back(*e);
  }
  env_strings.push_back("OMP_WAIT_POLICY=PASSIVE");
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) Fail("{}: cannot start: {}", exe.string(), std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) Fail("{}: wait failed: {}", exe.string(), std::strerror(errno));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::exists(mesh_ply)) {
    Fail("surface reconstruction failed: `{}` exited with status {}; {} ends with:\n{}", command,
         WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), log_path.string(),
         ReadFileTail(log_path, 1500));
  }
  size_t dropped = 0;
  Mesh mesh = ReadMeshDroppingNonFinite(mesh_ply, &dropped);
  if (dropped > 0) {
    spdlog::warn(
        "poisson_mesher's surface had {} vertices with a non-finite coordinate: they "
        "and their faces are removed",
        dropped);
  }
  return mesh;
}

}  // namespace relume
