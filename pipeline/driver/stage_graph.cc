#include "stage_graph.h"

#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>

#include "relume/error.h"

namespace relume {

const std::vector<std::string>& StageNames() {
  static const std::vector<std::string> names = {"sfm", "mesh", "separate",
                                                 "fit", "bake", "relight"};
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
  // Stages that read the photos (mesh: for a surface built from them) get the shoot folder.
  if (stage == "sfm" || stage == "mesh" || stage == "separate" || stage == "fit" ||
      stage == "bake") {
    args = {shoot, "--workspace", ws};
  } else {
    args = {"--workspace", ws};
  }
  args.insert(args.end(), {"--config", (o.workspace / "config.toml").string()});
  if (o.threads > 0) args.insert(args.end(), {"--threads", std::to_string(o.threads)});
  if (o.force) args.push_back("--force");
  return args;
}

int RunProgram(const std::filesystem::path& program, const std::vector<std::string>& args,
               ProgramUsage* usage) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<char*> argv;
  std::string program_string = program.string();
  argv.push_back(program_string.data());
  std::vector<std::string> copies = args;
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  // fork + exec rather than posix_spawn, to set PR_SET_PDEATHSIG in the child: a stage must not
  // outlive a killed driver, or it would keep the workspace lock and race the rerun.
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) Fail("{}: cannot start: {}", program_string, std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls until exec. The parent may have died before prctl.
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(127);
    ::execv(program_string.c_str(), argv.data());
    constexpr char kMessage[] = "relume: cannot execute a stage program\n";
    [[maybe_unused]] const ssize_t n = ::write(2, kMessage, sizeof(kMessage) - 1);
    ::_exit(127);
  }
  int status = 0;
  rusage resources{};
  while (wait4(pid, &status, 0, &resources) < 0) {
    if (errno != EINTR) Fail("{}: wait failed: {}", program_string, std::strerror(errno));
  }
  if (usage != nullptr) {
    usage->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // wait4's ru_maxrss is the larger of the child's peak and its own largest child's.
    usage->peak_memory_mib = double(resources.ru_maxrss) / 1024.0;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && !std::filesystem::exists(program)) {
    Fail("{}: cannot start: no such program", program_string);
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
