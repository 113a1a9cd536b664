// relume_separate: every photo projected onto the mesh's texel atlas with visibility, the
// flash falloff undone, and a robust diffuse estimate (METHOD §1). Writes WS/separate/.
#include <spdlog/spdlog.h>

#include "relume/separation.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string shoot_dir, workspace;
  relume::SeparationOptions options;
  bool force = false;
  return relume::StageMain("separate", argc, argv, [&](CLI::App& app) {
    app.add_option("shoot", shoot_dir, "Shoot folder")->required();
    app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
    app.add_option("--resolution", options.resolution, "Atlas texels per side")
        ->capture_default_str();
    app.add_option("--min-cosine", options.min_cosine, "Drop samples more grazing than this")
        ->capture_default_str();
    app.add_option("--hold-out", options.held_out, "Photos left out by name (for validation)");
    app.add_option("--holdout-every", options.holdout_every,
                   "Leave every Nth photo out of the samples, for the report's prediction (0: none)")
        ->capture_default_str();
    app.add_flag("--force", force, "Rerun even when up to date");
  }, [&] {
    options.Check();
    const relume::Shoot shoot = relume::LoadShoot(shoot_dir);
    const relume::fs::path ws(workspace);
    std::vector<relume::fs::path> inputs = {ws / "sfm", ws / "mesh", shoot.images_dir,
                                            shoot.root / "shoot.json"};
    if (!shoot.masks_dir.empty()) inputs.push_back(shoot.masks_dir);
    const relume::Json params = {{"resolution", options.resolution},
                                 {"min_cosine", options.min_cosine},
                                 {"held_out", options.held_out},
                                 {"holdout_every", options.holdout_every}};
    relume::StageRun run(ws, "separate", params, inputs);
    if (!force && run.UpToDate()) {
      spdlog::info("separate is up to date; skipping (use --force to rerun)");
      return;
    }
    const relume::CameraSet cameras = relume::ReadCamerasJson(ws / "sfm" / "cameras.json");
    const relume::Mesh mesh = relume::ReadMesh(ws / "mesh" / "mesh.obj");
    const relume::SeparationResult result = relume::SeparateShoot(shoot, cameras, mesh, options);
    relume::fs::create_directories(run.Output());
    relume::WriteCamerasJson(run.Output() / "cameras.json", cameras);
    relume::WriteAtlas(run.Output() / "atlas.bin", result.atlas);
    relume::WriteSampleStack(run.Output() / "samples.bin", result.samples);
    relume::WriteImage(run.Output() / "diffuse_estimate.exr", result.diffuse_estimate, true);
    // The held-out photos keep their cameras in cameras.json; this says which they are.
    relume::WriteJsonFileAtomic(run.Output() / "holdout.json",
                                {{"holdout_every", options.holdout_every},
                                 {"held_out", result.held_out}});
    run.Commit({{"texels", result.atlas.Count()},
                {"samples", result.samples.obs.size()},
                {"photos_used", result.photos_used},
                {"shadowed_samples", result.shadowed_samples},
                {"held_out", result.held_out}});
  });
}
