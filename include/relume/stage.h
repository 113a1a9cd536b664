// The one mechanism every stage uses to run: a banner, an up-to-date check (a hash of the
// stage's parameters and inputs, not mere existence), output written into a staging folder
// and swapped into WS/<stage>/ only on success, and a record.json of what was done.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "relume/json_io.h"

namespace relume {

namespace fs = std::filesystem;

class StageRun {
 public:
  // `inputs` are files or folders; a folder that holds a record.json (an earlier stage's
  // output) is represented by that record, which lists its outputs' checksums.
  StageRun(fs::path workspace, std::string stage, Json parameters,
           const std::vector<fs::path>& inputs);
  ~StageRun();  // removes the staging folder unless committed

  bool UpToDate() const;
  const std::string& Key() const { return key_; }
  // Where this run writes: WS/.<stage>.staging-<pid>/.
  const fs::path& Output() const { return staging_; }
  fs::path FinalDir() const;
  // Writes record.json (key, parameters, inputs, output checksums, time, peak memory, `summary`)
  // and swaps the staging folder into place.
  void Commit(const Json& summary = Json::object());

 private:
  fs::path workspace_;
  std::string stage_;
  Json parameters_;
  Json input_hashes_;
  std::string key_;
  fs::path staging_;
  bool committed_ = false;
  std::chrono::steady_clock::time_point start_;
};

// An exclusive flock on the file WS/`name`, taken on construction (creating the workspace) and
// released with the object or its process; one already held is an error naming the workspace
// and `holder`.
class WorkspaceFileLock {
 public:
  WorkspaceFileLock(const fs::path& workspace, const char* name, const char* holder);
  ~WorkspaceFileLock();
  WorkspaceFileLock(const WorkspaceFileLock&) = delete;
  WorkspaceFileLock& operator=(const WorkspaceFileLock&) = delete;

 private:
  int fd_ = -1;
};

// WS/.lock: one relume process writes to a workspace at a time. Taking it also recovers the
// workspace from an interrupted run (RecoverWorkspace).
class WorkspaceLock : public WorkspaceFileLock {
 public:
  explicit WorkspaceLock(const fs::path& workspace);
};

// WS/.run-lock: held by `relume run` from start to end, so that a second run cannot slip in
// between two of its stages, each of which takes WS/.lock in turn.
class RunLock : public WorkspaceFileLock {
 public:
  explicit RunLock(const fs::path& workspace)
      : WorkspaceFileLock(workspace, ".run-lock", "relume run") {}
};

// Restores WS/<stage>/ from an interrupted swap and deletes stale staging folders and the
// temporary files of writes that never finished (another process's; call it under the lock).
void RecoverWorkspace(const fs::path& workspace);

// Common shape of a stage executable: declare options on `app`, parse, then `run`. Errors
// become a one-line message and exit code 1 (2 for bad command lines).
int StageMain(const std::string& stage, int argc, char** argv,
              const std::function<void(CLI::App&)>& declare, const std::function<void()>& run);

// "[i/N] label" progress lines, at most every ~2 s or 10 %; thread-safe.
class Progress {
 public:
  Progress(std::string label, size_t total);
  void Advance(size_t n = 1);
  void Done();

 private:
  std::string label_;
  size_t total_;
  std::atomic<size_t> done_{0};
  std::mutex mutex_;
  size_t last_reported_ = 0;
  std::chrono::steady_clock::time_point last_time_;
};

// Peak resident memory of this process or of the largest program it ran, in MiB.
double PeakMemoryMiB();

}  // namespace relume
