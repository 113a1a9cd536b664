// Starts `colmap` with fork + exec and streams its output; finds the installed version's
// option names (see colmap_program.h).
#include "relume/colmap_program.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <regex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

constexpr size_t kTailLines = 30;

std::string JoinCommand(const fs::path& exe, const std::vector<std::string>& args) {
  std::string s = exe.string();
  for (const auto& a : args) s += " " + a;
  return s;
}

// One line of output at a time, with the last lines kept for error messages.
class OutputSink {
 public:
  OutputSink(std::FILE* log, std::function<void(const std::string&)> on_line)
      : log_(log), on_line_(std::move(on_line)) {}

  void Append(const char* data, size_t size) {
    if (log_ != nullptr) std::fwrite(data, 1, size, log_);
    for (size_t i = 0; i < size; ++i) {
      if (data[i] == '\n' || data[i] == '\r') {
        EndLine();
      } else if (partial_.size() < 4096) {  // a runaway line cannot grow without bound
        partial_.push_back(data[i]);
      }
    }
  }
  void EndLine() {
    if (partial_.empty()) return;
    if (on_line_) on_line_(partial_);
    tail_.push_back(std::move(partial_));
    if (tail_.size() > kTailLines) tail_.pop_front();
    partial_.clear();
  }
  std::string Tail() const {
    std::string s;
    for (const auto& line : tail_) s += "  " + line + "\n";
    return s;
  }

 private:
  std::FILE* log_;
  std::function<void(const std::string&)> on_line_;
  std::string partial_;
  std::deque<std::string> tail_;
};

// Runs `exe args...` with stdin from /dev/null and stdout+stderr into `sink`; returns the
// wait status.
int RunChild(const fs::path& exe, const std::vector<std::string>& args, OutputSink* sink) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) Fail("pipe: {}", std::strerror(errno));
  std::vector<std::string> argv_storage{exe.string()};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_storage.size() + 1);
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);

  // fork + exec rather than posix_spawn, to set PR_SET_PDEATHSIG in the child: COLMAP must not
  // outlive a killed sfm stage and go on writing into a staging folder that is gone.
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    Fail("cannot start {}: {}", exe.string(), std::strerror(error));
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec. The parent may have died before prctl.
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(127);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd < 0 || ::dup2(null_fd, 0) < 0 || ::dup2(pipe_fds[1], 1) < 0 ||
        ::dup2(pipe_fds[1], 2) < 0) {
      ::_exit(127);
    }
    ::execv(argv[0], argv.data());
    constexpr char kMessage[] = "relume: cannot execute the program\n";
    [[maybe_unused]] const ssize_t n = ::write(2, kMessage, sizeof(kMessage) - 1);
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      sink->Append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  sink->EndLine();
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) Fail("waitpid for {}: {}", exe.string(), std::strerror(errno));
  }
  return status;
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return fmt::format("exit code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("wait status {}", status);
}

bool Succeeded(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

}  // namespace

fs::path FindColmapExecutable(const std::string& name) {
  fs::path found = FindProgram(name);
  if (!found.empty()) return found;
  if (name.find('/') != std::string::npos) {
    Fail("colmap executable '{}' not found or not executable", name);
  }
  Fail("{} not found in PATH (install COLMAP 3.x, or give the program's path)", name);
}

ColmapVersion ParseColmapVersion(const std::string& help) {
  std::smatch m;
  static const std::regex kVersion(R"(COLMAP\s+(\d+)\.(\d+))");
  if (!std::regex_search(help, m, kVersion)) return {};
  return {std::stoi(m[1]), std::stoi(m[2]), true};
}

std::string PickColmapOption(const std::string& help, const ColmapVersion& version,
                             const std::vector<std::string>& candidates) {
  if (help.empty()) {
    return version.known && !version.AtLeast(3, 13) ? candidates.back() : candidates.front();
  }
  for (const auto& c : candidates) {
    if (help.find("--" + c + " ") != std::string::npos) return c;
  }
  spdlog::warn("colmap does not list option {}; leaving it at its default", candidates.front());
  return {};
}

std::vector<std::string> ListedColmapOptions(const std::string& help, const ColmapVersion& version,
                                             const ColmapKeyValues& key_values) {
  std::vector<std::string> args;
  for (const auto& [key, value] : key_values) {
    const std::string name = PickColmapOption(help, version, {key});
    if (!name.empty()) args.insert(args.end(), {"--" + name, value});
  }
  return args;
}

void AddColmapSectionOptions(const std::string& help, const ColmapVersion& version,
                             const std::string& section, const ColmapKeyValues& key_values,
                             std::vector<std::string>* args) {
  const std::string sift = section == "Extraction" ? "SiftExtraction" : "SiftMatching";
  for (const auto& [key, value] : key_values) {
    const std::string name = PickColmapOption(
        help, version,
        {fmt::format("Feature{}.{}", section, key), fmt::format("{}.{}", sift, key)});
    if (!name.empty()) args->insert(args->end(), {"--" + name, value});
  }
}

ColmapProgram::ColmapProgram(fs::path exe, fs::path log_path)
    : exe_(std::move(exe)), log_path_(std::move(log_path)) {
  log_ = std::fopen(log_path_.c_str(), "w");
  if (log_ == nullptr) Fail("{}: cannot write: {}", log_path_.string(), std::strerror(errno));
}

ColmapProgram::~ColmapProgram() { std::fclose(log_); }

std::string ColmapProgram::Capture(const std::vector<std::string>& args) const {
  std::string text;
  OutputSink sink(nullptr, [&](const std::string& line) {
    if (text.size() < (1 << 20)) text += line + "\n";
  });
  return Succeeded(RunChild(exe_, args, &sink)) ? text : std::string();
}

void ColmapProgram::Run(const std::string& step, const std::vector<std::string>& args) {
  const std::string command = JoinCommand(exe_, args);
  std::fprintf(log_, "\n$ %s\n", command.c_str());
  std::fflush(log_);
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  // COLMAP 3.x progress lines; other versions just report less often.
  static const std::regex kProgress(
      R"(Processed file \[\d+/\d+\]|Matching (block|image) \[[^\]]*\]|Registering image #\d+ \(\d+\))");
  // Ceres's summary of a bundle adjustment: "Final cost : 0.240136 [px]" (RMS reprojection).
  static const std::regex kFinalCost(R"(Final cost\s*:\s*([0-9.eE+-]+)\s*\[px\])");
  final_cost_px_ = -1;
  OutputSink sink(log_, [&](const std::string& line) {
    std::smatch m;
    if (line.find("Final cost") != std::string::npos && std::regex_search(line, m, kFinalCost)) {
      final_cost_px_ = std::atof(m[1].str().c_str());
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::seconds(10) && std::regex_search(line, m, kProgress)) {
      spdlog::info("  {}: {}", step, m.str());
      last_report = now;
    }
  });
  const int status = RunChild(exe_, args, &sink);
  std::fflush(log_);
  if (!Succeeded(status)) {
    Fail("COLMAP {} failed ({}): {}\nlast lines of {}:\n{}", step, DescribeStatus(status), command,
         log_path_.string(), sink.Tail());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("  {} done in {:.1f} s", step, seconds);
}

}  // namespace relume
