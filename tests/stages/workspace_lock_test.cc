// The workspace lock: one relume process writes to a workspace at a time, and taking the lock
// clears what an interrupted run left (a staging folder, a swap half done, a file write that a
// kill stopped before its rename), but nothing of a live writer's.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "relume/error.h"
#include "relume/files.h"
#include "relume/stage.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The pid of a process that has exited and been reaped.
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(WorkspaceLock, TakingItClearsWhatAnInterruptedRunLeft) {
  const fs::path ws = testing::TempDir("workspace-lock-recover");
  const pid_t dead = DeadPid();
  const fs::path stale_temporary = ws / fmt::format(".config.tmp-{}-0.toml", dead);
  const fs::path own_temporary = ws / fmt::format(".record.tmp-{}-7.json", ::getpid());
  const fs::path staging = ws / fmt::format(".fit.staging-{}", dead);
  const fs::path half_swapped = ws / fmt::format(".bake.old-{}", dead);
  WriteTextFileAtomic(ws / "config.toml", "# kept\n");
  WriteTextFileAtomic(stale_temporary, "[sfm]\n");
  WriteTextFileAtomic(own_temporary, "{}\n");
  fs::create_directories(staging);
  WriteTextFileAtomic(staging / "albedo.exr", "partial");
  fs::create_directories(half_swapped);
  WriteTextFileAtomic(half_swapped / "manifest.json", "{}\n");

  { const WorkspaceLock lock(ws); }

  EXPECT_FALSE(fs::exists(stale_temporary));
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(half_swapped));
  // The old result of a swap that stopped between its renames is put back.
  EXPECT_EQ(ReadTextFile(ws / "bake" / "manifest.json"), "{}\n");
  EXPECT_EQ(ReadTextFile(ws / "config.toml"), "# kept\n");
  EXPECT_TRUE(fs::exists(own_temporary)) << "a write of this very process is not stale";
  fs::remove_all(ws);
}

TEST(WorkspaceLock, ASecondWriterIsRefusedUntilTheFirstLetsGo) {
  const fs::path ws = testing::TempDir("workspace-lock-refuse");
  {
    const WorkspaceLock first(ws);
    try {
      const WorkspaceLock second(ws);
      ADD_FAILURE() << "a second lock on the same workspace was granted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("in use by another relume process"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(ws.string()), std::string::npos) << e.what();
    }
    // relume run stops before writing anything of its own into a workspace in use.
    const testing::Result run = testing::Exec(
        "relume", {"run", (testing::SampleShoot() / "shoot").string(), "-w", ws.string()}, ws);
    EXPECT_NE(run.status, 0) << run.output;
    EXPECT_NE(run.output.find("in use by another relume process"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(ws / "config.toml"));
  }
  EXPECT_NO_THROW(WorkspaceLock{ws});
  fs::remove_all(ws);
}

// relume run releases WS/.lock between its stages; its run lock keeps a second run out there.
TEST(WorkspaceLock, ASecondRunIsRefusedWhileTheFirstHoldsItsRunLock) {
  const fs::path ws = testing::TempDir("workspace-lock-run");
  {
    const RunLock first(ws);
    EXPECT_THROW(RunLock{ws}, Error);
    EXPECT_NO_THROW(WorkspaceLock{ws}) << "a stage of the run takes the workspace lock";
    const testing::Result run = testing::Exec(
        "relume", {"run", (testing::SampleShoot() / "shoot").string(), "-w", ws.string()}, ws);
    EXPECT_NE(run.status, 0) << run.output;
    EXPECT_NE(run.output.find("in use by another relume run"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find(ws.string()), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(ws / "config.toml"));
  }
  EXPECT_NO_THROW(RunLock{ws});
  fs::remove_all(ws);
}

}  // namespace
}  // namespace relume
