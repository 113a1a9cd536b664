// relume_sfm: the cameras of a shoot, imported (relume/datasets JSON, COLMAP model folder,
// Metashape XML) or computed by running COLMAP. Writes WS/sfm/cameras.json.
#include <spdlog/spdlog.h>

#include "relume/colmap_model.h"
#include "relume/colmap_sfm.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/separation.h"
#include "relume/shoot.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string shoot_dir, workspace, import_cameras, colmap = "colmap", matcher = "auto";
  bool force = false;
  return relume::StageMain("sfm", argc, argv, [&](CLI::App& app) {
    app.add_option("shoot", shoot_dir, "Shoot folder (images/, masks/, shoot.json)")->required();
    app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
    app.add_option("--import-cameras", import_cameras,
                   "Cameras made elsewhere: cameras.json, a COLMAP model folder or a Metashape XML");
    app.add_option("--colmap", colmap, "The colmap program");
    app.add_option("--matcher", matcher, "COLMAP matching: auto, exhaustive, sequential");
    app.add_flag("--force", force, "Rerun even when up to date");
  }, [&] {
    const relume::Shoot shoot = relume::LoadShoot(shoot_dir);
    std::vector<relume::fs::path> inputs = {shoot.images_dir, shoot.root / "shoot.json"};
    if (!import_cameras.empty()) inputs.push_back(import_cameras);
    relume::Json params = {{"import_cameras", !import_cameras.empty()}, {"matcher", matcher}};
    relume::StageRun run(workspace, "sfm", params, inputs);
    if (!force && run.UpToDate()) {
      spdlog::info("sfm is up to date; skipping (use --force to rerun)");
      return;
    }
    relume::fs::create_directories(run.Output());
    relume::CameraSet cameras;
    relume::Json summary;
    if (!import_cameras.empty()) {
      spdlog::info("[1/1] importing cameras from {}", import_cameras);
      cameras = relume::MatchCamerasToShoot(shoot, relume::ReadCameras(import_cameras));
      summary["source"] = "import";
    } else {
      relume::ColmapSfmOptions options;
      options.images_dir = shoot.images_dir;
      options.work_dir = run.Output() / "colmap";
      options.colmap = colmap;
      options.matcher = matcher;
      relume::ColmapSfmResult result;
      try {
        result = relume::RunColmapSfm(options);
      } catch (const relume::Error& e) {
        // The staging folder, and the log in it, is removed on failure: keep the log.
        const relume::fs::path log = options.work_dir / "colmap.log";
        const relume::fs::path kept = relume::fs::path(workspace) / "sfm-colmap-failed.log";
        std::error_code ec;
        if (relume::fs::exists(log, ec)) {
          relume::WriteTextFileAtomic(kept, relume::ReadTextFile(log));
          throw relume::Error(std::string(e.what()) + "\n(COLMAP's whole log: " + kept.string() +
                              ")");
        }
        throw;
      }
      relume::WriteColmapTextModel(run.Output() / "sparse", result.model);
      cameras = relume::MatchCamerasToShoot(shoot, result.model.cameras);
      summary["source"] = "colmap";
      summary["dropped"] = result.dropped;
      spdlog::warn("COLMAP's reconstruction has no metric scale; the flash falloff needs "
                   "metres (a known scale is not applied yet)");
    }
    summary["registered"] = cameras.cameras.size();
    summary["photos"] = shoot.image_names.size();
    spdlog::info("{} of {} photos have cameras", cameras.cameras.size(), shoot.image_names.size());
    relume::WriteCamerasJson(run.Output() / "cameras.json", cameras);
    run.Commit(summary);
  });
}
