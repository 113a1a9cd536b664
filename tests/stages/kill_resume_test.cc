// Kill and resume: `relume run` is killed with SIGKILL at random moments, then run again; every
// rerun must complete and give the bundle of an uninterrupted run, with no staging folder
// left behind. Half the kills take the whole process group (a machine crash), half only the
// driver: its running stage must die with it (PR_SET_PDEATHSIG), not keep the workspace lock.
// Even rounds start from an empty workspace, odd ones kill a --force rerun of a finished one
// (the swap of a new result over an old one).
//
// RELUME_KILL_SEED=N picks the delays (the seed is printed); RELUME_KILL_COUNT=N how many runs
// must be killed mid-way (default 10; a run that finishes before its kill does not count).
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "relume/bundle.h"
#include "relume/files.h"
#include "relume/json_io.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Starts BinDir()/relume with `args` in a process group of its own, output to `log`.
pid_t Start(const std::vector<std::string>& args, const fs::path& log) {
  std::string program = (testing::BinDir() / "relume").string();
  std::vector<std::string> copies = args;
  std::vector<char*> argv = {program.data()};
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);  // also here, so the group exists before any kill
  return pid;
}

// Reaps the driver and every process of its group (orphaned stages are reparented to this
// process, a child subreaper). False when some process was still alive after `patience`.
bool ReapGroup(pid_t group, std::chrono::milliseconds patience) {
  const auto deadline = Clock::now() + patience;
  while (true) {
    int status = 0;
    const pid_t pid = ::waitpid(-group, &status, WNOHANG);
    if (pid < 0 && errno == ECHILD) return true;
    if (pid > 0) continue;
    if (Clock::now() > deadline) {
      ::kill(-group, SIGKILL);
      while (::waitpid(-group, &status, 0) > 0) {
      }
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void ExpectNoLeftovers(const fs::path& ws) {
  for (const auto& entry : fs::directory_iterator(ws)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".staging-"), std::string::npos) << entry.path();
    EXPECT_EQ(name.find(".old-"), std::string::npos) << entry.path();
  }
  for (const auto& entry : fs::recursive_directory_iterator(ws)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

TEST(KillResume, EveryRerunAfterSigkillGivesTheCleanBundle) {
  const fs::path suzanne = testing::Suzanne();
  if (suzanne.empty()) GTEST_SKIP() << "no suzanne shoot";
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const fs::path dir = testing::TempDir("kill-resume");
  // Every 4th photo (and its mask) keeps each run short enough for ten kills under the
  // sanitizer build too; the truth cameras of the other photos are simply unused.
  const fs::path shoot = dir / "shoot";
  fs::create_directories(shoot / "images");
  fs::copy_file(suzanne / "shoot" / "shoot.json", shoot / "shoot.json");
  const bool masks = fs::exists(suzanne / "shoot" / "masks");
  if (masks) fs::create_directories(shoot / "masks");
  std::vector<fs::path> photos;
  for (const auto& e : fs::directory_iterator(suzanne / "shoot" / "images")) {
    photos.push_back(e.path());
  }
  std::sort(photos.begin(), photos.end());
  for (size_t i = 0; i < photos.size(); i += 4) {
    fs::copy_file(photos[i], shoot / "images" / photos[i].filename());
    const fs::path mask = suzanne / "shoot" / "masks" / (photos[i].stem().string() + ".png");
    if (masks && fs::exists(mask)) fs::copy_file(mask, shoot / "masks" / mask.filename());
  }
  auto args = [&](const fs::path& ws, bool force) {
    std::vector<std::string> extra = {"--to", "bake"};
    if (force) extra.push_back("--force");
    return testing::RunArgs(shoot, ws, suzanne / "truth", extra, {}, "64");
  };

  // The clean run, timed, so the kills fall anywhere inside a run.
  const fs::path clean = dir / "clean";
  const auto t0 = Clock::now();
  const testing::Result first = testing::Exec("relume", args(clean, false), dir);
  const double clean_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_EQ(first.status, 0) << first.output;
  const std::string clean_files =
      ReadJsonFile(clean / "bundle" / "manifest.json").at("files").dump();
  const std::string clean_manifest = Sha256File(clean / "bundle" / "manifest.json");

  const unsigned seed = unsigned(EnvInt("RELUME_KILL_SEED", 20261212));
  const int kills = EnvInt("RELUME_KILL_COUNT", 10);
  std::printf("kill_resume: seed %u, %d kills, clean run %.1f s\n", seed, kills, clean_seconds);
  std::fflush(stdout);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> fraction(0.02, 0.95);
  int killed = 0;
  const fs::path ws = dir / "ws";
  for (int round = 0; killed < kills && round < 3 * kills; ++round) {
    const bool fresh = round % 2 == 0;
    const bool whole_group = round % 4 < 2;
    if (fresh) fs::remove_all(ws);
    const auto delay = std::chrono::duration<double>(fraction(rng) * clean_seconds);
    const fs::path log = dir / ("round" + std::to_string(round) + ".log");
    const pid_t pid = Start(args(ws, !fresh), log);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(delay);
    int status = 0;
    const bool finished = ::waitpid(pid, &status, WNOHANG) == pid;
    if (!finished) {
      ::kill(whole_group ? -pid : pid, SIGKILL);
      ++killed;
    }
    ASSERT_TRUE(ReapGroup(pid, std::chrono::seconds(10)))
        << "round " << round << ": a stage outlived the killed driver";
    std::printf("kill_resume: round %d: %s after %.2f s (%s)\n", round,
                finished ? "finished before the kill" : "killed", delay.count(),
                whole_group ? "process group" : "driver only");
    std::fflush(stdout);

    const testing::Result rerun = testing::Exec("relume", args(ws, false), dir);
    ASSERT_EQ(rerun.status, 0) << "round " << round << " (seed " << seed << ")\n" << rerun.output;
    EXPECT_TRUE(ValidateBundle(ws / "bundle").empty()) << "round " << round;
    EXPECT_EQ(ReadJsonFile(ws / "bundle" / "manifest.json").at("files").dump(), clean_files)
        << "round " << round << " (seed " << seed << "): the bundle differs from a clean run's";
    EXPECT_EQ(Sha256File(ws / "bundle" / "manifest.json"), clean_manifest) << "round " << round;
    ExpectNoLeftovers(ws);
    if (HasFailure()) return;  // keep dir for inspection
  }
  EXPECT_GE(killed, kills) << "too many runs finished before their kill";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace relume
