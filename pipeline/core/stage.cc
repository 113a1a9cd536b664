#include "relume/stage.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include "relume/config.h"
#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

constexpr const char* kRecordName = "record.json";

// A file's size, modification and change times (ns): the cheap test of whether it is still
// the file a record hashed. Renaming the folder keeps them; an edit, a copy or a restored
// modification time does not (the change time follows every write).
Json FileStamp(const fs::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return nullptr;
  auto ns = [](const timespec& t) { return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec; };
  return Json::array({int64_t(st.st_size), ns(st.st_mtim), ns(st.st_ctim)});
}

// The checksum of a stage output `name` in `dir` now: the record's while the file's stamp is the
// recorded one, else hashed anew ("" for a missing file).
std::string CurrentOutputHash(const fs::path& dir, const std::string& name, const Json& record) {
  const fs::path file = dir / name;
  const Json stamp = FileStamp(file);
  if (stamp.is_null()) return "";
  const Json& stamps = record.contains("output_stamps") ? record["output_stamps"] : Json();
  if (stamps.is_object() && stamps.contains(name) && stamps[name] == stamp) {
    return record["outputs"][name].get<std::string>();
  }
  return Sha256File(file);
}

// An earlier stage's output folder is represented by its record's key and its outputs' current
// checksums (not its timing), so rerunning it with identical results leaves later stages up to
// date, and an output edited by hand since makes them rerun with the edit.
std::string HashInput(const fs::path& input) {
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    const fs::path record = input / kRecordName;
    if (fs::exists(record)) {
      const Json json = ReadJsonFile(record);
      if (!json.is_object() || !json.contains("key") || !json.contains("outputs") ||
          !json["outputs"].is_object()) {
        Fail("{}: not a stage record (rerun that stage)", record.string());
      }
      Json outputs = Json::object();
      for (const auto& [name, hash] : json["outputs"].items()) {
        if (!hash.is_string()) Fail("{}: not a stage record (rerun that stage)", record.string());
        outputs[name] = CurrentOutputHash(input, name, json);
      }
      return Sha256Hex(json["key"].dump() + outputs.dump());
    }
    return Sha256Tree(input);
  }
  if (fs::is_regular_file(input, ec)) return Sha256File(input);
  Fail("{}: input not found", input.string());
}

std::unique_ptr<WorkspaceLock> g_stage_lock;

}  // namespace

WorkspaceFileLock::WorkspaceFileLock(const fs::path& workspace, const char* name,
                                     const char* holder) {
  std::error_code ec;
  fs::create_directories(workspace, ec);
  if (ec) Fail("{}: cannot create the workspace: {}", workspace.string(), ec.message());
  const fs::path lock = workspace / name;
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) Fail("{}: cannot create the workspace lock (read-only workspace?)", lock.string());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    Fail("{}: the workspace is in use by another {}", workspace.string(), holder);
  }
}

WorkspaceFileLock::~WorkspaceFileLock() { ::close(fd_); }

WorkspaceLock::WorkspaceLock(const fs::path& workspace)
    : WorkspaceFileLock(workspace, ".lock", "relume process") {
  RecoverWorkspace(workspace);
}

void RecoverWorkspace(const fs::path& workspace) {
  std::error_code ec;
  if (!fs::is_directory(workspace, ec)) return;
  const std::string own_temporary = fmt::format(".tmp-{}-", getpid());
  for (const auto& entry : fs::directory_iterator(workspace)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 2 || name[0] != '.') continue;
    const size_t staging = name.find(".staging-");
    const size_t old = name.find(".old-");
    if (staging != std::string::npos) {
      fs::remove_all(entry.path(), ec);
    } else if (old != std::string::npos) {
      const fs::path final_dir = workspace / name.substr(1, old - 1);
      if (!fs::exists(final_dir)) {
        spdlog::warn("Restoring {} from an interrupted run", final_dir.string());
        fs::rename(entry.path(), final_dir, ec);
      } else {
        fs::remove_all(entry.path(), ec);
      }
    } else if (name.find(".tmp-") != std::string::npos &&
               name.find(own_temporary) == std::string::npos) {
      // A file write (WriteFileAtomic) that a killed process never renamed into place.
      fs::remove(entry.path(), ec);
    }
  }
}

StageRun::StageRun(fs::path workspace, std::string stage, Json parameters,
                   const std::vector<fs::path>& inputs)
    : workspace_(std::move(workspace)),
      stage_(std::move(stage)),
      parameters_(std::move(parameters)),
      start_(std::chrono::steady_clock::now()) {
  // The shoot configuration's values for this stage (relume/config.h) are parameters too.
  if (!ActiveStageConfig().empty()) parameters_["config"] = ActiveStageConfig();
  // Held until the stage exits; taking it recovers the workspace from an interrupted run.
  if (g_stage_lock == nullptr) g_stage_lock = std::make_unique<WorkspaceLock>(workspace_);
  // Inputs enter the key by content only, in the stage's own order, so moving a shoot or a
  // workspace keeps stages up to date.
  Json key_source = {{"stage", stage_}, {"version", RELUME_VERSION},
                     {"parameters", parameters_}, {"inputs", Json::array()}};
  input_hashes_ = Json::object();
  for (const fs::path& input : inputs) {
    const std::string hash = HashInput(input);
    input_hashes_[input.string()] = hash;
    key_source["inputs"].push_back(hash);
  }
  key_ = Sha256Hex(key_source.dump());
  staging_ = workspace_ / fmt::format(".{}.staging-{}", stage_, getpid());
}

StageRun::~StageRun() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

fs::path StageRun::FinalDir() const { return workspace_ / stage_; }

bool StageRun::UpToDate() const {
  const fs::path record = FinalDir() / kRecordName;
  std::error_code ec;
  if (!fs::exists(record, ec)) return false;
  try {
    const Json json = ReadJsonFile(record);
    if (json.value("key", "") != key_) return false;
    // The outputs must still be what the record says (nobody edited or truncated them).
    for (const auto& [name, hash] : json.at("outputs").items()) {
      if (CurrentOutputHash(FinalDir(), name, json) != hash) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void StageRun::Commit(const Json& summary) {
  Json outputs = Json::object();
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(staging_)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  Json stamps = Json::object();
  for (const fs::path& file : files) {
    const std::string name = fs::relative(file, staging_).generic_string();
    outputs[name] = Sha256File(file);
    stamps[name] = FileStamp(file);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  Json record = {{"stage", stage_},
                 {"relume_version", RELUME_VERSION},
                 {"key", key_},
                 {"parameters", parameters_},
                 {"inputs", input_hashes_},
                 {"outputs", outputs},
                 {"output_stamps", stamps},
                 {"seconds", seconds},
                 {"peak_memory_mib", PeakMemoryMiB()},
                 {"summary", summary}};
  WriteJsonFileAtomic(staging_ / kRecordName, record);

  // Swap: old result aside, new one in, old one removed. RecoverWorkspace undoes a crash
  // between the two renames.
  const fs::path final_dir = FinalDir();
  const fs::path old_dir = workspace_ / fmt::format(".{}.old-{}", stage_, getpid());
  std::error_code ec;
  if (fs::exists(final_dir)) {
    fs::rename(final_dir, old_dir, ec);
    if (ec) Fail("{}: cannot replace: {}", final_dir.string(), ec.message());
  }
  fs::rename(staging_, final_dir, ec);
  if (ec) {
    std::error_code ignored;
    fs::rename(old_dir, final_dir, ignored);
    Fail("{}: cannot move the new result into place: {}", final_dir.string(), ec.message());
  }
  committed_ = true;
  fs::remove_all(old_dir, ec);
  spdlog::info("{} done in {:.1f} s, peak memory {:.0f} MiB -> {}", stage_, seconds,
               PeakMemoryMiB(), final_dir.string());
}

int StageMain(const std::string& stage, int argc, char** argv,
              const std::function<void(CLI::App&)>& declare, const std::function<void()>& run) {
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  CLI::App app{"relume " + stage + " stage"};
  app.set_version_flag("--version", RELUME_VERSION);
  // Every default is shown in --help and known to --print-defaults.
  app.option_defaults()->always_capture_default();
  declare(app);
  std::string config_file;
  int threads = 0;
  bool print_defaults = false;  // handled before parsing: required options need not be given
  app.add_option("--config", config_file,
                 "Shoot configuration (TOML): its [" + stage + "] table sets this stage's "
                 "options by long name; the command line wins")
      ->type_name("PATH");
  app.add_option("--threads", threads, "Worker threads (0: all cores)");
  app.add_flag("--print-defaults", print_defaults,
               "Print the options a configuration may set (JSON) and exit");
  if (WantsPrintDefaults(argc, argv)) {
    std::cout << DescribeStage(stage, app).dump(2) << "\n";
    return 0;
  }
  try {
    // The configuration's values go first, as if typed before the real arguments.
    std::vector<std::string> args = StageConfigArguments(stage, app, argc, argv);
    args.insert(args.end(), argv + 1, argv + argc);
    std::reverse(args.begin(), args.end());  // CLI11 takes the vector back to front
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const Error& e) {
    spdlog::error("{}: {}", stage, e.what());
    return 2;
  }
  spdlog::info("==== relume {} ====", stage);
  std::optional<tbb::global_control> thread_limit;
  if (threads > 0) thread_limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
  try {
    run();
    return 0;
  } catch (const Error& e) {
    spdlog::error("{}: {}", stage, e.what());
  } catch (const std::bad_alloc&) {
    spdlog::error("{}: out of memory", stage);
  } catch (const std::exception& e) {
    spdlog::error("{}: unexpected error: {}", stage, e.what());
  }
  return 1;
}

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)), total_(total), last_time_(std::chrono::steady_clock::now()) {}

void Progress::Advance(size_t n) {
  const size_t done = done_.fetch_add(n) + n;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  const bool step = done * 10 / std::max<size_t>(total_, 1) != last_reported_ * 10 / std::max<size_t>(total_, 1);
  if ((step || now - last_time_ > std::chrono::seconds(2)) && done < total_) {
    spdlog::info("[{}/{}] {}", done, total_, label_);
    last_reported_ = done;
    last_time_ = now;
  }
}

void Progress::Done() { spdlog::info("[{}/{}] {}", total_, total_, label_); }

double PeakMemoryMiB() {
  // A stage's heaviest work may be a program it runs (COLMAP's matcher and mapper, Poisson):
  // the larger of this process's peak and its largest waited-for child's.
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  return double(std::max(self.ru_maxrss, children.ru_maxrss)) / 1024.0;
}

}  // namespace relume
