#include "shoot_config.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "relume/config.h"
#include "relume/error.h"
#include "relume/files.h"
#include "stage_graph.h"

extern char** environ;

namespace relume {

namespace fs = std::filesystem;

namespace {

// Runs `program args...` and returns its standard output; fails when it exits non-zero.
std::string CaptureProgram(const fs::path& program, const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) Fail("cannot create a pipe: {}", std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<std::string> copies = args;
  std::string program_string = program.string();
  std::vector<char*> argv = {program_string.data()};
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  const int rc = posix_spawn(&pid, program_string.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (rc != 0) {
    ::close(pipe_fds[0]);
    Fail("{}: cannot start: {}", program_string, std::strerror(rc));
  }
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) {
      out.append(buffer, size_t(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    Fail("{} {}: failed", program_string, args.empty() ? "" : args.front());
  }
  return out;
}

std::vector<std::string> TableOrder() {
  std::vector<std::string> order = StageNames();
  for (const std::string& t : ExtraConfigTables()) order.push_back(t);
  return order;
}

std::vector<ConfigOption> OptionsOf(const Json& options_of, const std::string& stage) {
  std::vector<ConfigOption> out;
  for (const Json& o : options_of.at(stage)) out.push_back(ConfigOption::FromJson(o));
  return out;
}

// Lays `file`'s tables over `config`.
void Overlay(Json& config, const Json& layer, const fs::path& file, const fs::path& base_dir,
             const Json& options_of) {
  if (!layer.is_object()) Fail("{}: not a table of stages", file.string());
  for (const auto& [table, value] : layer.items()) {
    const auto& extra = ExtraConfigTables();
    if (std::find(extra.begin(), extra.end(), table) != extra.end()) {
      if (!value.is_object()) Fail("{}: {} must be a table ([{}])", file.string(), table, table);
      config[table].update(value);  // read by the workflow, which checks it
      continue;
    }
    if (!options_of.contains(table)) {
      std::string names;
      for (const std::string& t : TableOrder()) names += (names.empty() ? "" : ", ") + t;
      if (!value.is_object()) {
        Fail("{}: {}: settings belong in a stage's table ({})", file.string(), table, names);
      }
      Fail("{}: [{}]: no such stage (tables: {})", file.string(), table, names);
    }
    config[table].update(
        CheckConfigTable(value, OptionsOf(options_of, table), table, file, base_dir));
  }
}

}  // namespace

const std::vector<std::string>& ExtraConfigTables() {
  static const std::vector<std::string> tables = {"workflow"};
  return tables;
}

Json StageOptions(const fs::path& bin, const fs::path& cache) {
  std::string key;
  for (const std::string& stage : StageNames()) {
    const fs::path exe = bin / ("relume_" + stage);
    std::error_code ec;
    const auto size = fs::file_size(exe, ec);
    const auto time = fs::last_write_time(exe, ec).time_since_epoch().count();
    key += fmt::format("{}|{}|{}\n", exe.string(), size, time);
  }
  if (!cache.empty() && fs::exists(cache)) {
    try {
      const Json cached = ReadJsonFile(cache);
      if (cached.at("key") == key) return cached.at("options");
    } catch (const std::exception&) {
      // unreadable: ask the stages again
    }
  }
  Json options_of = Json::object();
  for (const std::string& stage : StageNames()) {
    const fs::path exe = bin / ("relume_" + stage);
    const std::string text = CaptureProgram(exe, {"--print-defaults"});
    try {
      options_of[stage] = Json::parse(text).at("options");
    } catch (const std::exception& e) {
      Fail("{} --print-defaults: unreadable output: {}", exe.string(), e.what());
    }
  }
  if (!cache.empty()) {
    std::error_code ec;
    fs::create_directories(cache.parent_path(), ec);
    WriteJsonFileAtomic(cache, Json{{"key", key}, {"options", options_of}});
  }
  return options_of;
}

Json ResolveShootConfig(const fs::path& shoot, const std::string& config_file,
                        const Json& overrides, const Json& options_of) {
  Json config = Json::object();
  for (const auto& [stage, options] : options_of.items()) {
    config[stage] = Json::object();
    for (const Json& o : options) {
      if (!o.value("default", Json()).is_null()) config[stage][o.at("name")] = o.at("default");
    }
  }
  std::vector<fs::path> files;
  if (!shoot.empty() && fs::exists(shoot / "relume.toml")) files.push_back(shoot / "relume.toml");
  if (!config_file.empty()) files.push_back(config_file);
  for (const fs::path& file : files) {
    Overlay(config, ReadTomlFile(file), file, fs::absolute(file).parent_path(), options_of);
  }
  Overlay(config, overrides, "the command line", fs::current_path(), options_of);
  // Paths from defaults (none today, but a stage may declare one) are made absolute too.
  for (const auto& [stage, options] : options_of.items()) {
    for (const Json& o : options) {
      const std::string name = o.at("name");
      if (o.at("type") != "path" || !config[stage].contains(name)) continue;
      Json& v = config[stage][name];
      if (v.is_string() && !v.get<std::string>().empty()) {
        v = fs::absolute(v.get<std::string>()).lexically_normal().string();
      }
    }
  }
  return config;
}

std::string ShootConfigToml(const Json& config, const Json& options_of, bool comments) {
  return ConfigToToml(config, TableOrder(), options_of, comments);
}

fs::path WriteResolvedConfig(const fs::path& workspace, const Json& config,
                             const Json& options_of) {
  std::error_code ec;
  fs::create_directories(workspace, ec);
  if (ec) Fail("{}: cannot create the workspace: {}", workspace.string(), ec.message());
  const fs::path path = workspace / "config.toml";
  const std::string text =
      "# The resolved configuration of this workspace's shoot, written by relume run: the\n"
      "# stages' defaults, then SHOOT/relume.toml, then --config FILE, then the command line.\n"
      "# Each stage reads its table; edit the shoot's relume.toml instead of this file.\n\n" +
      ShootConfigToml(config, options_of, false);
  if (fs::exists(path) && ReadTextFile(path) == text) return path;
  WriteTextFileAtomic(path, text);
  return path;
}

}  // namespace relume
