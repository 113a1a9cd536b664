// relume: the driver. `relume run SHOOT --workspace WS` runs the stages in order, each its
// own executable that skips itself when up to date; `relume evaluate|relight|validate|<stage>`
// reach the other tools.
#include <algorithm>
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/files.h"
#include "stage_graph.h"

namespace {

int RunPipeline(relume::RunOptions options) {
  options.Check();
  if (options.lights.empty() && relume::fs::exists(options.shoot / "lights.json")) {
    options.lights = (options.shoot / "lights.json").string();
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
    spdlog::warn("no --lights and no {}/lights.json: relight is skipped",
                 options.shoot.string());
    if (first == last) return 0;
    --last;
  }
  const relume::fs::path bin = relume::ExecutableDir();
  const size_t total = last - first + 1;
  for (size_t i = first; i <= last; ++i) {
    spdlog::info("[{}/{}] stage {}", i - first + 1, total, names[i]);
    const int status = relume::RunProgram(bin / ("relume_" + names[i]),
                                          relume::StageArguments(names[i], options));
    if (status != 0) {
      spdlog::error("stage {} failed (exit {}); earlier stages' results in {} are intact",
                    names[i], status, options.workspace.string());
      return status;
    }
  }
  spdlog::info("done: bundle in {}", (options.workspace / "bundle").string());
  return 0;
}

int Validate(const std::string& bundle) {
  const std::vector<std::string> problems = relume::ValidateBundle(bundle);
  for (const std::string& p : problems) std::cout << p << "\n";
  if (problems.empty()) std::cout << bundle << ": valid relume bundle\n";
  return problems.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  // Tools that are stage executables of their own: forward the arguments untouched.
  const std::vector<std::string> tools = {"evaluate", "evaluate-geometry", "relight", "sfm",
                                          "mesh", "separate", "fit", "bake", "export"};
  if (argc >= 2 && std::find(tools.begin(), tools.end(), argv[1]) != tools.end()) {
    try {
      std::vector<std::string> args(argv + 2, argv + argc);
      return relume::RunProgram(relume::ExecutableDir() / (std::string("relume_") + argv[1]), args);
    } catch (const relume::Error& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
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
  run->add_option("--resolution", options.resolution, "Atlas texels per side")
      ->capture_default_str();
  run->add_option("--lights", options.lights, "Light JSON for relight (default SHOOT/lights.json)");
  run->add_option("--method", options.method, "relight method: ibr or fitted")
      ->capture_default_str();
  std::string bundle;
  CLI::App* validate = app.add_subcommand("validate", "Check a bundle's schema, files and checksums");
  validate->add_option("bundle", bundle, "Bundle folder")->required();
  app.footer(
      "Other commands: relume evaluate|evaluate-geometry|relight|sfm|mesh|separate|fit|bake --help");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run->parsed()) {
      options.shoot = shoot;
      options.workspace = workspace;
      return RunPipeline(options);
    }
    return Validate(bundle);
  } catch (const relume::Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
