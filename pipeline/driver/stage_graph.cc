#include "stage_graph.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "relume/error.h"

extern char** environ;

namespace relume {

const std::vector<std::string>& StageNames() {
  static const std::vector<std::string> names = {"sfm", "mesh", "separate", "fit", "bake",
                                                 "relight"};
  return names;
}

void RunOptions::Check() const {
  for (const std::string* name : {&from, &to, &only}) {
    if (!name->empty() &&
        std::find(StageNames().begin(), StageNames().end(), *name) == StageNames().end()) {
      Fail("unknown stage \"{}\" (stages: sfm, mesh, separate, fit, bake, relight)", *name);
    }
  }
  if (!only.empty() && (!from.empty() || !to.empty())) Fail("--only excludes --from and --to");
}

std::vector<std::string> StageArguments(const std::string& stage, const RunOptions& o) {
  const std::string ws = o.workspace.string(), shoot = o.shoot.string();
  std::vector<std::string> args;
  if (stage == "sfm") {
    args = {shoot, "--workspace", ws};
    if (!o.import_cameras.empty()) args.insert(args.end(), {"--import-cameras", o.import_cameras});
  } else if (stage == "mesh") {
    args = {shoot, "--workspace", ws};  // the photos and masks, for a mesh built from them
    if (!o.import_mesh.empty()) args.insert(args.end(), {"--import-mesh", o.import_mesh});
  } else if (stage == "separate") {
    args = {shoot, "--workspace", ws, "--resolution", std::to_string(o.resolution)};
  } else if (stage == "fit" || stage == "bake") {
    args = {shoot, "--workspace", ws};
  } else if (stage == "relight") {
    args = {"--workspace", ws, "--lights", o.lights, "--method", o.method};
  }
  if (o.force) args.push_back("--force");
  return args;
}

int RunProgram(const std::filesystem::path& program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string program_string = program.string();
  argv.push_back(program_string.data());
  std::vector<std::string> copies = args;
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  const int rc = posix_spawn(&pid, program_string.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) Fail("{}: cannot start: {}", program_string, std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) Fail("{}: wait failed: {}", program_string, std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) Fail("cannot locate relume's executables: {}", ec.message());
  return self.parent_path();
}

}  // namespace relume
