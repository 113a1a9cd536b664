// A shoot's resolved configuration for `relume run` and `relume config`: each stage's
// defaults (from the stage executables' own --print-defaults), then SHOOT/relume.toml, then
// --config FILE, then relume run's own flags; saved as WS/config.toml, which every stage reads.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/json_io.h"

namespace relume {

// {stage: [ConfigOption JSON]} for the pipeline's stages, asked of their executables in `bin`
// (each loads many libraries, slow for a workflow of many short jobs, so when `cache` is given
// the answer is kept there, keyed by the executables' paths, sizes and times).
Json StageOptions(const std::filesystem::path& bin, const std::filesystem::path& cache = {});

// Tables a configuration file may hold besides the stages': [workflow] is read by the
// Snakemake workflow (threads, memory), not by relume.
const std::vector<std::string>& ExtraConfigTables();

// Defaults, then `shoot`/relume.toml when present, then `config_file` when given, then
// `overrides` ({stage: {key: value}}, paths relative to the working directory). Relative paths
// in a file are relative to that file's folder; all paths come out absolute. Unknown tables
// or keys and wrong types fail naming the file and key.
Json ResolveShootConfig(const std::filesystem::path& shoot, const std::string& config_file,
                        const Json& overrides, const Json& options_of);

// TOML text of a configuration, tables in pipeline order.
std::string ShootConfigToml(const Json& config, const Json& options_of, bool comments);

// Writes WS/config.toml atomically, only when its content changes (so its time says when the
// configuration last changed), and returns its path.
std::filesystem::path WriteResolvedConfig(const std::filesystem::path& workspace,
                                          const Json& config, const Json& options_of);

}  // namespace relume
