// The `colmap` program as a child process: started with fork + exec (no shell, so paths need
// no quoting), its output streamed into a log, and its options named the way the installed
// version names them (3.13 moved SiftExtraction.* to FeatureExtraction.*, ...).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace relume {

// The program `name` (searched in PATH, or a path); throws relume::Error naming it when there
// is no such executable.
std::filesystem::path FindColmapExecutable(const std::string& name);

struct ColmapVersion {
  int major = 0, minor = 0;
  bool known = false;
  bool AtLeast(int ma, int mi) const { return major > ma || (major == ma && minor >= mi); }
};

// The version in the text `colmap help` prints ("COLMAP 3.8 ..."); unknown when it has none.
ColmapVersion ParseColmapVersion(const std::string& help);

// The option name, among `candidates` (newest first), that a command's `-h` listing offers;
// empty (with a warning) when it offers none. Without a listing, the version decides: newest
// from 3.13, oldest before.
std::string PickColmapOption(const std::string& help, const ColmapVersion& version,
                             const std::vector<std::string>& candidates);

using ColmapKeyValues = std::vector<std::pair<std::string, std::string>>;

// `--name value` for each option the command's `-h` listing offers.
std::vector<std::string> ListedColmapOptions(const std::string& help, const ColmapVersion& version,
                                             const ColmapKeyValues& key_values);

// Appends `--name value` for the options the command knows, `section` being "Extraction" or
// "Matching" (FeatureX in 3.13+, SiftX before).
void AddColmapSectionOptions(const std::string& help, const ColmapVersion& version,
                             const std::string& section, const ColmapKeyValues& key_values,
                             std::vector<std::string>* args);

// One `colmap` executable and the log its pipeline steps write to (truncated when opened).
class ColmapProgram {
 public:
  ColmapProgram(std::filesystem::path exe, std::filesystem::path log_path);
  ~ColmapProgram();
  ColmapProgram(const ColmapProgram&) = delete;
  ColmapProgram& operator=(const ColmapProgram&) = delete;

  // Output of a command that only prints (help); empty when it fails.
  std::string Capture(const std::vector<std::string>& args) const;

  // A pipeline step: streamed into the log, progress lines echoed every 10 s or so. Throws
  // relume::Error naming the step, the command, its exit status and the log's last lines.
  void Run(const std::string& step, const std::vector<std::string>& args);

  const std::filesystem::path& log_path() const { return log_path_; }
  // The reprojection error (pixels) the last step's bundle adjustment ended at, as Ceres's
  // summary in its output says; -1 when it printed none.
  double final_cost_px() const { return final_cost_px_; }

 private:
  std::filesystem::path exe_;
  std::filesystem::path log_path_;
  std::FILE* log_;
  double final_cost_px_ = -1;
};

}  // namespace relume
