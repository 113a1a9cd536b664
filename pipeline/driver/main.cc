// relume: the driver. `relume run SHOOT --workspace WS` runs the stages in order, each its
// own executable that skips itself when up to date; `relume evaluate|relight|validate|<stage>`
// reach the other tools.
#include <algorithm>
#include <exception>
#include <iostream>
#include <new>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/stage.h"
#include "shoot_config.h"
#include "stage_graph.h"

namespace {

// relume run's own flags as configuration values (they override the files).
relume::Json Overrides(const relume::RunOptions& o) {
  relume::Json overrides = relume::Json::object();
  if (!o.import_cameras.empty()) overrides["sfm"]["import-cameras"] = o.import_cameras;
  if (!o.import_mesh.empty()) overrides["mesh"]["import-mesh"] = o.import_mesh;
  if (o.resolution != 0) overrides["separate"]["resolution"] = o.resolution;
  if (o.holdout_every >= 0) overrides["separate"]["holdout-every"] = o.holdout_every;
  if (!o.lights.empty()) overrides["relight"]["lights"] = o.lights;
  if (!o.method.empty()) overrides["relight"]["method"] = o.method;
  return overrides;
}

// Arguments relume run does not know. A stage's own option (--pixel-samples) is the usual
// one: the message says which stage has it and how to set it in the shoot's configuration.
std::string ExplainStrayArguments(const std::vector<std::string>& stray) {
  const relume::Json options_of = relume::StageOptions(relume::ExecutableDir());
  std::string text = "relume run: not an option of relume run:";
  for (const std::string& arg : stray) text += " " + arg;
  for (size_t i = 0; i < stray.size(); ++i) {
    if (stray[i].rfind("--", 0) != 0) continue;
    const std::string flag = stray[i].substr(2);
    const size_t equals = flag.find('=');
    const std::string name = flag.substr(0, equals);
    std::string value;  // --name=value, or --name value
    if (equals != std::string::npos) {
      value = flag.substr(equals + 1);
    } else if (i + 1 < stray.size() && stray[i + 1].rfind("--", 0) != 0) {
      value = stray[i + 1];
    }
    for (const auto& [stage, options] : options_of.items()) {
      for (const relume::Json& option : options) {
        if (option.at("name") != name) continue;
        const std::string type = option.at("type");
        std::string shown = value.empty() ? (type == "bool" ? "true" : "...") : value;
        if (!value.empty() && (type == "string" || type == "path"))
          shown = fmt::format("\"{}\"", value);
        if (!value.empty() && option.at("list")) shown = fmt::format("[{}]", shown);
        text += fmt::format(
            "\n--{} is an option of the {} stage: set it in SHOOT/relume.toml, or in a file "
            "given with --config, as\n  [{}]\n  {} = {}",
            name, stage, stage, name, shown);
      }
    }
  }
  return text +
         "\n(relume config --defaults lists every stage's options; relume run --help "
         "relume run's own)";
}

int RunPipeline(relume::RunOptions options) {
  options.Check();
  // Held to the end: a second run on this workspace stops here, even between two stages.
  const relume::RunLock run_lock(options.workspace);
  {
    // The driver's own files are written under the workspace lock, which each stage then
    // takes in turn: a stage run on its own stops the run here, and a run killed while
    // writing leaves nothing the next one keeps.
    const relume::WorkspaceLock lock(options.workspace);
    const relume::Json options_of =
        relume::StageOptions(relume::ExecutableDir(), options.workspace / ".stage-options.json");
    relume::Json config =
        relume::ResolveShootConfig(options.shoot, options.config, Overrides(options), options_of);
    relume::Json& lights = config["relight"]["lights"];
    if (lights.get<std::string>().empty() && relume::fs::exists(options.shoot / "lights.json")) {
      lights = relume::fs::absolute(options.shoot / "lights.json").lexically_normal().string();
    }
    options.lights = lights.get<std::string>();
    spdlog::info("configuration: {}",
                 relume::WriteResolvedConfig(options.workspace, config, options_of).string());
  }
  const auto& names = relume::StageNames();
  size_t first = 0, last = names.size() - 1;
  auto index = [&](const std::string& name) {
    return size_t(std::find(names.begin(), names.end(), name) - names.begin());
  };
  if (!options.only.empty()) first = last = index(options.only);
  if (!options.from.empty()) first = index(options.from);
  if (!options.to.empty()) last = index(options.to);
  if (options.lights.empty() && last == names.size() - 1) {
    spdlog::warn("no --lights and no {}/lights.json: relight is skipped", options.shoot.string());
    if (first == last) return 0;
    --last;
  }
  const relume::fs::path bin = relume::ExecutableDir();
  const size_t total = last - first + 1;
  std::vector<relume::ProgramUsage> usage(total);
  for (size_t i = first; i <= last; ++i) {
    spdlog::info("[{}/{}] stage {}", i - first + 1, total, names[i]);
    const int status = relume::RunProgram(
        bin / ("relume_" + names[i]), relume::StageArguments(names[i], options), &usage[i - first]);
    if (status != 0) {
      spdlog::error("stage {} failed (exit {}); earlier stages' results in {} are intact", names[i],
                    status, options.workspace.string());
      return status;
    }
  }
  // The benchmark of a run: each stage's wall time and peak memory (its own or that of a
  // program it ran, such as COLMAP); a stage that was up to date shows its check's time.
  double seconds = 0, peak = 0;
  for (size_t i = first; i <= last; ++i) {
    const relume::ProgramUsage& u = usage[i - first];
    spdlog::info("  {:<9} {:>9.1f} s {:>8.0f} MiB", names[i], u.seconds, u.peak_memory_mib);
    seconds += u.seconds;
    peak = std::max(peak, u.peak_memory_mib);
  }
  spdlog::info("  {:<9} {:>9.1f} s {:>8.0f} MiB peak", "total", seconds, peak);
  spdlog::info("done: {}", last >= index("bake")
                               ? "bundle in " + (options.workspace / "bundle").string()
                               : "results in " + options.workspace.string());
  return 0;
}

// `relume config --defaults`, or a shoot's resolved configuration.
int PrintConfig(bool defaults, const std::string& shoot, const std::string& config_file) {
  const relume::Json options_of = relume::StageOptions(relume::ExecutableDir());
  if (!defaults && shoot.empty() && config_file.empty()) {
    relume::Fail("give --defaults, a shoot folder, or --config FILE");
  }
  const relume::Json config = relume::ResolveShootConfig(
      defaults ? "" : shoot, defaults ? "" : config_file, relume::Json::object(), options_of);
  std::cout << relume::ShootConfigToml(config, options_of, defaults);
  return 0;
}

int Validate(const std::string& bundle) {
  const std::vector<std::string> problems = relume::ValidateBundle(bundle);
  for (const std::string& p : problems) std::cout << p << "\n";
  if (problems.empty()) std::cout << bundle << ": valid relume bundle\n";
  return problems.empty() ? 0 : 1;
}

int Driver(int argc, char** argv) {
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  // Tools that are stage executables of their own: forward the arguments untouched.
  const std::vector<std::string> tools = {"evaluate", "evaluate-cameras", "evaluate-geometry",
                                          "relight",  "report",           "sfm",
                                          "mesh",     "separate",         "fit",
                                          "bake",     "export",           "benchmark-render"};
  if (argc >= 2 && std::find(tools.begin(), tools.end(), argv[1]) != tools.end()) {
    std::vector<std::string> args(argv + 2, argv + argc);
    std::string program = std::string("relume_") + argv[1];
    std::replace(program.begin(), program.end(), '-', '_');  // evaluate-cameras
    return relume::RunProgram(relume::ExecutableDir() / program, args);
  }
  CLI::App app{"relume: relightable objects from camera-mounted-flash photo shoots"};
  app.set_version_flag("--version", RELUME_VERSION);
  app.require_subcommand(1);
  relume::RunOptions options;
  std::string shoot, workspace;
  CLI::App* run = app.add_subcommand("run", "Run the pipeline on a shoot");
  run->add_option("shoot", shoot, "Shoot folder (images/, masks/, shoot.json)")->required();
  run->add_option("--workspace,-w", workspace, "Workspace folder")->required();
  run->add_option("--import-cameras", options.import_cameras,
                  "Cameras made elsewhere (JSON, COLMAP model folder, Metashape XML)");
  run->add_option("--import-mesh", options.import_mesh, "Mesh made elsewhere, with UVs");
  run->add_option("--from", options.from, "First stage to run");
  run->add_option("--to", options.to, "Last stage to run");
  run->add_option("--only", options.only, "Run only this stage");
  run->add_flag("--force", options.force, "Rerun stages even when up to date");
  run->add_option("--config", options.config,
                  "Shoot configuration (TOML), over SHOOT/relume.toml; see relume config");
  run->add_option("--resolution", options.resolution,
                  "Atlas texels per side (separate's resolution; default 1024)");
  run->add_option("--holdout-every", options.holdout_every,
                  "separate leaves every Nth photo out, for `relume report` (0: none; default 10)");
  run->add_option("--lights", options.lights, "Light JSON for relight (default SHOOT/lights.json)");
  run->add_option("--method", options.method, "relight method: ibr (default) or fitted");
  run->add_option("--threads", options.threads, "Worker threads per stage (0: all cores)");
  run->allow_extras();  // explained below, with the stage each belongs to
  bool defaults = false;
  std::string config_shoot, config_file;
  CLI::App* config = app.add_subcommand(
      "config", "Print every stage's options with their defaults, or a shoot's resolved ones");
  config->add_flag("--defaults", defaults, "Every stage's options with defaults, commented");
  config->add_option("shoot", config_shoot, "Shoot folder (reads SHOOT/relume.toml)");
  config->add_option("--config", config_file, "Configuration file over SHOOT/relume.toml");
  std::string bundle;
  CLI::App* validate =
      app.add_subcommand("validate", "Check a bundle's schema, files and checksums");
  validate->add_option("bundle", bundle, "Bundle folder")->required();
  app.footer(
      "Other commands: relume config|evaluate|evaluate-cameras|evaluate-geometry|relight|report|"
      "sfm|mesh|separate|fit|bake|export|benchmark-render --help");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (run->parsed()) {
    if (!run->remaining().empty()) {
      spdlog::error("{}", ExplainStrayArguments(run->remaining()));
      return 2;
    }
    options.shoot = shoot;
    options.workspace = workspace;
    return RunPipeline(options);
  }
  if (config->parsed()) return PrintConfig(defaults, config_shoot, config_file);
  return Validate(bundle);
}

}  // namespace

// Every error ends in one line and exit code 1, whatever threw it.
int main(int argc, char** argv) {
  try {
    return Driver(argc, argv);
  } catch (const relume::Error& e) {
    spdlog::error("{}", e.what());
  } catch (const std::bad_alloc&) {
    spdlog::error("relume: out of memory");
  } catch (const std::exception& e) {
    spdlog::error("relume: unexpected error: {}", e.what());
  }
  return 1;
}
