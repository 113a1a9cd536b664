// relume_report: the dataset validation report of a workspace: WS/report/index.html (with
// its PNGs beside it; opens offline) and WS/report/report.json. Sections whose stage has not
// run say so. Written into a staging folder and swapped in, so a failed report leaves the last.
#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/report.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  relume::ReportOptions options;
  std::string workspace, shoot;
  bool force = false;
  return relume::StageMain("report", argc, argv, [&](CLI::App& app) {
    app.add_option("workspace", workspace, "Workspace folder")->required();
    app.add_option("--shoot", shoot, "Shoot folder (default: the one the sfm stage used)");
    app.add_option("--thumbnail-width", options.thumbnail_width, "Contact sheet cell width")
        ->capture_default_str();
    app.add_option("--render-width", options.render_width, "Long side of the mesh renderings (cropped to the object)")
        ->capture_default_str();
    app.add_option("--prediction-max-size", options.prediction_max_size,
                   "Long side of the held-out renderings in pixels (0: the photo's size)")
        ->capture_default_str();
    app.add_option("--pixel-samples", options.pixel_samples,
                   "Camera rays per pixel in the held-out renderings")
        ->capture_default_str();
    app.add_option("--coverage-min-photos", options.coverage_min_photos,
                   "Texels seen by fewer photos are flagged under-sampled")
        ->capture_default_str();
    app.add_option("--coverage-min-spread", options.coverage_min_spread_deg,
                   "Texels whose halfway vectors lie in a narrower cone (degrees) are flagged")
        ->capture_default_str();
    app.add_option("--coverage-peak", options.coverage_peak_deg,
                   "Texels no photo saw with its halfway vector within this angle (degrees) of "
                   "the normal are counted as never seen near their highlight")
        ->capture_default_str();
    app.add_flag("--force", force, "Rerun even when up to date");
  }, [&] {
    options.workspace = workspace;
    options.shoot = shoot;
    options.Check();
    const relume::fs::path ws(workspace);
    if (!relume::fs::is_directory(ws)) relume::Fail("{}: workspace not found", workspace);
    // Up to date by the stages' records and the shoot; absent stages are simply not inputs.
    std::vector<relume::fs::path> inputs;
    for (const char* folder : {"sfm", "mesh", "separate", "fit", "bundle", "relight"}) {
      if (relume::fs::exists(ws / folder / "record.json")) inputs.push_back(ws / folder);
    }
    if (!shoot.empty()) inputs.push_back(relume::fs::path(shoot) / "images");
    const relume::Json params = {{"shoot", shoot},
                                 {"thumbnail_width", options.thumbnail_width},
                                 {"render_width", options.render_width},
                                 {"prediction_max_size", options.prediction_max_size},
                                 {"pixel_samples", options.pixel_samples},
                                 {"coverage_min_photos", options.coverage_min_photos},
                                 {"coverage_min_spread_deg", options.coverage_min_spread_deg},
                                 {"coverage_peak_deg", options.coverage_peak_deg}};
    relume::StageRun run(ws, "report", params, inputs);
    if (!force && run.UpToDate()) {
      spdlog::info("report is up to date; skipping (use --force to rerun)");
      return;
    }
    const relume::Json report = relume::WriteReport(options, run.Output());
    relume::Json summary = relume::Json::object();
    if (report["prediction"].value("available", false)) {
      summary["prediction"] = report["prediction"]["mean"];
    }
    run.Commit(summary);
    spdlog::info("wrote {}", (run.FinalDir() / "index.html").string());
  });
}
