// Shoot configuration: every stage's parameters in one TOML file, one table per stage whose
// keys are the stage's own long option names ([separate] resolution = 1024). The options
// and their defaults come from each stage's CLI11 declarations (`relume_<stage>
// --print-defaults`), so the file format cannot drift from the stages. A stage given
// `--config FILE` reads its table as if its values were on the command line (the command line
// still wins), and the table enters its StageRun key.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "relume/json_io.h"

namespace relume {

// One option a configuration file may set.
struct ConfigOption {
  std::string name;   // long name without "--"
  std::string type;   // "int", "uint", "float", "string", "path" or "bool" (a flag)
  bool list = false;  // takes several values (a TOML array)
  Json default_value;
  std::string description;

  Json ToJson() const;
  static ConfigOption FromJson(const Json& json);
};

// The options of a stage's command line that a configuration may set: every long option
// except where the stage reads and writes and how it is invoked (workspace, bundle, out,
// config, force, threads, help, version, print-defaults) and positionals.
std::vector<ConfigOption> ConfigurableOptions(const CLI::App& app);

// A TOML file as JSON (tables become objects). Errors name the file, line and column.
Json ReadTomlFile(const std::filesystem::path& path);

// Checks `table` (the [stage] table of `file`) against `options` and returns its values as
// the options' types (integers for float options become floats; relative paths are resolved
// against `base_dir` unless it is empty). Unknown keys and wrong types fail naming the file,
// the table and the key.
Json CheckConfigTable(const Json& table, const std::vector<ConfigOption>& options,
                      const std::string& stage, const std::filesystem::path& file,
                      const std::filesystem::path& base_dir);

// TOML text of `config` ({stage: {key: value}}), tables in `stage_order`, keys in each stage's
// declaration order (`options_of`: {stage: [ConfigOption JSON]}), with each option's
// description as a comment when `comments`.
std::string ConfigToToml(const Json& config, const std::vector<std::string>& stage_order,
                         const Json& options_of, bool comments);

// Hooks for StageMain (one stage process):
// `--print-defaults` in argv: the JSON description of the stage's configurable options.
bool WantsPrintDefaults(int argc, char** argv);
Json DescribeStage(const std::string& stage, const CLI::App& app);
// `--config FILE` in argv: the arguments that set FILE's [stage] values, to be placed before
// the real arguments (keys also given on the command line are left to the command line).
// Remembers the applied values, less paths (their contents are already stage inputs, and
// moving a shoot must not rerun it), for ActiveStageConfig().
std::vector<std::string> StageConfigArguments(const std::string& stage, const CLI::App& app,
                                              int argc, char** argv);
// The configuration values this stage process applied (an empty object when none): StageRun
// adds them to its key and record.
const Json& ActiveStageConfig();

}  // namespace relume
