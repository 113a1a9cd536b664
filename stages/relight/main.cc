// relume_relight: renders a bundle under the lights of a JSON file from chosen viewpoints,
// with the paper's image-based method or the fitted model. Linear EXR and sRGB PNG.
#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/light.h"
#include "relume/relight_job.h"
#include "relume/stage.h"

namespace {

// Evenly spaced photo poses of the bundle, a default set of views.
relume::CameraSet PhotoViews(const relume::Bundle& bundle, int count) {
  relume::CameraSet views;
  const size_t n = bundle.cameras.cameras.size();
  for (int i = 0; i < count && size_t(i) < n; ++i) {
    relume::Camera camera = bundle.cameras.cameras[size_t(i) * n / size_t(count)];
    camera.image_name = relume::fs::path(camera.image_name).stem().string();
    views.cameras.push_back(camera);
  }
  return views;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bundle_dir, out_dir, workspace, lights_file, views_file;
  int photo_views = 4;
  bool force = false;
  relume::RenderFlags flags;
  return relume::StageMain("relight", argc, argv, [&](CLI::App& app) {
    app.add_option("--bundle", bundle_dir, "Bundle folder");
    app.add_option("--out", out_dir, "Output folder");
    app.add_option("--workspace,-w", workspace,
                   "Workspace: reads WS/bundle and writes WS/relight (instead of --bundle/--out)");
    app.add_option("--lights", lights_file, "Light JSON (README: light files)")
        ->required()
        ->type_name("PATH");
    app.add_option("--views", views_file,
                   "Viewpoints: a cameras JSON (relume's or the datasets' eval format), a COLMAP "
                   "model or a Metashape XML; default: evenly spaced photo poses")
        ->type_name("PATH");
    app.add_option("--photo-views", photo_views, "Number of photo poses when --views is not given")
        ->capture_default_str();
    app.add_flag("--force", force, "Rerun even when up to date");
    flags.Declare(app);
  }, [&] {
    const relume::RenderOptions options = flags.Resolve();
    if (workspace.empty() && (bundle_dir.empty() || out_dir.empty())) {
      relume::Fail("give --workspace, or both --bundle and --out");
    }
    std::unique_ptr<relume::StageRun> run;
    relume::fs::path out = out_dir;
    if (!workspace.empty()) {
      bundle_dir = (relume::fs::path(workspace) / "bundle").string();
      std::vector<relume::fs::path> inputs = {bundle_dir, lights_file};
      if (!views_file.empty()) inputs.push_back(views_file);
      relume::Json params = flags.ToJson();
      params["photo_views"] = photo_views;
      run = std::make_unique<relume::StageRun>(workspace, "relight", params, inputs);
      if (!force && run->UpToDate()) {
        spdlog::info("relight is up to date; skipping (use --force to rerun)");
        return;
      }
      out = run->Output();
    }
    const relume::Bundle bundle = relume::ReadBundle(bundle_dir);
    const std::vector<relume::Light> lights = relume::ReadLights(lights_file);
    const relume::CameraSet views =
        views_file.empty() ? PhotoViews(bundle, photo_views) : relume::ReadCameras(views_file);
    relume::fs::create_directories(out);
    const relume::Renderer renderer(bundle);
    size_t done = 0;
    const size_t total = views.cameras.size() * lights.size();
    for (const relume::Camera& view : views.cameras) {
      for (const relume::Light& light : lights) {
        const std::string stem = view.image_name + "_" + light.name;
        spdlog::info("[{}/{}] {} ({}, {})", ++done, total, stem, relume::LightTypeName(light.type),
                     flags.method);
        relume::WriteRendering(out, stem, renderer.Render(view, light, options));
      }
    }
    if (run) run->Commit({{"images", total}});
  });
}
