#include "stage_runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "relume/files.h"
#include "test_paths.h"

namespace relume::testing {

namespace fs = std::filesystem;

fs::path Suzanne() {
  const fs::path sample = SampleShoot();
  if (fs::exists(sample / "truth" / "mesh.obj") && fs::exists(sample / "truth" / "cameras.json") &&
      fs::exists(sample / "truth" / "eval" / "view0_flash.exr")) {
    return sample;
  }
  return SharedDataset("suzanne_dielectric");
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q.push_back(c);
    }
  }
  return q + "'";
}

Result Shell(const std::string& command_line, const fs::path& log_dir) {
  static int counter = 0;
  const fs::path log = log_dir / ("run-" + std::to_string(getpid()) + "-" +
                                  std::to_string(counter++) + ".log");
  const int rc = std::system((command_line + " > " + Quote(log.string()) + " 2>&1").c_str());
  Result r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  fs::remove(log);
  return r;
}

Result Exec(const std::string& program, const std::vector<std::string>& args,
            const fs::path& log_dir) {
  std::string command = Quote((BinDir() / program).string());
  for (const std::string& a : args) {
    command.push_back(' ');
    command.append(Quote(a));
  }
  return Shell(command, log_dir);
}

std::vector<std::string> RunArgs(const fs::path& shoot, const fs::path& ws, const fs::path& truth,
                                 const std::vector<std::string>& extra, const fs::path& mesh,
                                 const std::string& resolution) {
  std::vector<std::string> args = {"run", shoot.string(), "--workspace", ws.string(),
                                   "--import-cameras", (truth / "cameras.json").string(),
                                   "--import-mesh",
                                   (mesh.empty() ? truth / "mesh.obj" : mesh).string(),
                                   "--resolution", resolution};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

fs::path BaseWorkspace() {
  static fs::path cached;
  if (!cached.empty()) return cached;
  // Keyed by the build (executables' times): stage keys do not change when only code does.
  std::string id = BinDir().string() + "|" + Suzanne().string();
  for (const char* exe : {"relume", "relume_sfm", "relume_mesh", "relume_separate", "relume_fit",
                          "relume_bake"}) {
    id += "|" + std::to_string(fs::last_write_time(BinDir() / exe).time_since_epoch().count());
  }
  const std::string tag = Sha256Hex(id).substr(0, 12);
  const fs::path base = fs::temp_directory_path() / ("relume-test-base-" + tag);
  const fs::path lock = fs::temp_directory_path() / ("relume-test-base-" + tag + ".lock");
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  EXPECT_GE(fd, 0);
  ::flock(fd, LOCK_EX);
  fs::create_directories(base);
  const Result r = Exec(
      "relume", RunArgs(Suzanne() / "shoot", base / "ws", Suzanne() / "truth", {"--to", "bake"}),
      base);
  ::flock(fd, LOCK_UN);
  ::close(fd);
  EXPECT_EQ(r.status, 0) << r.output;
  if (r.status == 0) cached = base / "ws";
  return base / "ws";
}

}  // namespace relume::testing
