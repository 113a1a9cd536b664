// relume_relight: renders a bundle under the lights and rigs of a JSON file from chosen
// viewpoints (photo poses, a cameras file, or a turntable orbit), with the paper's image-based
// method or the fitted model. Linear EXR, tone-mapped PNG, and MP4 through ffmpeg.
#include <chrono>

#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/light.h"
#include "relume/relight_job.h"
#include "relume/relight_views.h"
#include "relume/stage.h"
#include "relume/video.h"

namespace {

struct ViewFlags {
  std::string views_file;
  std::vector<std::string> photos;
  int photo_views = 4;
  int orbit_frames = 0;  // 0: no orbit
  relume::OrbitOptions orbit;
  int width = 0;  // 0: the views' own size

  void Declare(CLI::App& app) {
    app.add_option("--views", views_file,
                   "Viewpoints: a cameras JSON (relume's or the datasets' eval format), a COLMAP "
                   "model or a Metashape XML")
        ->type_name("PATH");
    app.add_option("--photos", photos, "Viewpoints: these photos' poses (names or stems)")
        ->delimiter(',');
    app.add_option("--photo-views", photo_views,
                   "Viewpoints: this many evenly spaced photo poses (the default)")
        ->capture_default_str();
    app.add_option("--orbit", orbit_frames,
                   "Viewpoints: a turntable of N frames around the object (orbit_0000, ...; "
                   "0: none)");
    app.add_option("--orbit-elevation", orbit.elevation_deg,
                   "Orbit elevation in degrees (default: the photos' median)");
    app.add_option("--orbit-distance", orbit.distance,
                   "Orbit distance to the object's centre in metres (default: the photos' median)");
    app.add_option("--width", width,
                   "Render every view this many pixels wide, keeping the aspect (0: as given)");
  }

  // By value, not by whether an option was typed: a shoot configuration passes every
  // option, defaults included.
  relume::CameraSet Resolve(const relume::Bundle& bundle) const {
    const int chosen = int(!views_file.empty()) + int(!photos.empty()) + int(orbit_frames > 0);
    if (chosen > 1) relume::Fail("give one of --views, --photos and --orbit");
    if (orbit_frames < 0) relume::Fail("--orbit must be a number of frames (0: none)");
    if (orbit_frames == 0 && !(std::isnan(orbit.elevation_deg) && std::isnan(orbit.distance))) {
      relume::Fail("--orbit-elevation and --orbit-distance need --orbit N");
    }
    relume::OrbitOptions orbit_options = orbit;
    orbit_options.frames = orbit_frames;
    relume::CameraSet views = !views_file.empty() ? relume::ReadCameras(views_file)
                              : !photos.empty()   ? relume::NamedPhotoViews(bundle, photos)
                              : orbit_frames > 0  ? relume::OrbitViews(bundle, orbit_options)
                                                  : relume::PhotoViews(bundle, photo_views);
    if (views.cameras.empty()) relume::Fail("no viewpoints to render");
    if (width < 0) relume::Fail("--width must be a number of pixels (0: as given)");
    if (width > 0) relume::ResizeViews(&views, width);
    return views;
  }

  relume::Json ToJson() const {
    return {{"photos", photos},
            {"photo_views", photo_views},
            {"orbit_frames", orbit_frames},
            {"orbit_elevation_deg", std::isnan(orbit.elevation_deg) ? -999.0 : orbit.elevation_deg},
            {"orbit_distance", std::isnan(orbit.distance) ? -1.0 : orbit.distance},
            {"width", width}};
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string bundle_dir, out_dir, workspace, lights_file;
  std::vector<std::string> only;
  bool force = false, video = false;
  double fps = 24;
  relume::RenderFlags flags;
  relume::DisplayFlags display_flags;
  ViewFlags view_flags;
  return relume::StageMain(
      "relight", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--bundle", bundle_dir, "Bundle folder");
        app.add_option("--out", out_dir, "Output folder");
        app.add_option(
            "--workspace,-w", workspace,
            "Workspace: reads WS/bundle and writes WS/relight (instead of --bundle/--out)");
        app.add_option("--lights", lights_file,
                       "Light JSON with optional rigs (README: light files)")
            ->required()
            ->type_name("PATH");
        app.add_option("--only", only, "Render only these lights and rigs (names, comma-separated)")
            ->delimiter(',');
        app.add_flag(
            "--video", video,
            "Also encode the views of each light or rig, in order, as <name>.mp4 (ffmpeg)");
        app.add_option("--fps", fps, "Video frame rate")->capture_default_str();
        app.add_flag("--force", force, "Rerun even when up to date");
        view_flags.Declare(app);
        flags.Declare(app);
        display_flags.Declare(app);
      },
      [&] {
        relume::RenderOptions options = flags.Resolve();
        const relume::DisplayOptions display = display_flags.Resolve();
        options.background = !display.transparent;
        if (workspace.empty() && (bundle_dir.empty() || out_dir.empty())) {
          relume::Fail("give --workspace, or both --bundle and --out");
        }
        if (video) relume::CheckVideoEncoder();
        std::unique_ptr<relume::StageRun> run;
        relume::fs::path out = out_dir;
        if (!workspace.empty()) {
          bundle_dir = (relume::fs::path(workspace) / "bundle").string();
          std::vector<relume::fs::path> inputs = {bundle_dir, lights_file};
          if (!view_flags.views_file.empty()) inputs.push_back(view_flags.views_file);
          relume::Json params = flags.ToJson();
          params.update(display_flags.ToJson());
          params.update(view_flags.ToJson());
          params["only"] = only;
          params["video"] = video;
          params["fps"] = fps;
          run = std::make_unique<relume::StageRun>(workspace, "relight", params, inputs);
          if (!force && run->UpToDate()) {
            spdlog::info("relight is up to date; skipping (use --force to rerun)");
            return;
          }
          out = run->Output();
        }
        const relume::Bundle bundle = relume::ReadBundle(bundle_dir);
        const relume::LightSetup setup = relume::ReadLightSetup(lights_file);
        const std::vector<relume::LightRig> rigs = relume::RenderedRigs(setup, only);
        const relume::CameraSet views = view_flags.Resolve(bundle);
        relume::fs::create_directories(out);

        std::vector<std::unique_ptr<relume::VideoWriter>> videos;
        if (video) {
          const relume::Intrinsics& k = views.cameras.front().intrinsics;
          for (const relume::Camera& view : views.cameras) {
            if (view.intrinsics.width != k.width || view.intrinsics.height != k.height) {
              relume::Fail("--video: view {} is {}x{}, view {} {}x{}; a video needs one frame size",
                           view.image_name, view.intrinsics.width, view.intrinsics.height,
                           views.cameras.front().image_name, k.width, k.height);
            }
          }
          for (const relume::LightRig& rig : rigs) {
            videos.push_back(std::make_unique<relume::VideoWriter>(out / (rig.name + ".mp4"),
                                                                   k.width, k.height, fps));
          }
        }
        const relume::Renderer renderer(bundle);
        size_t done = 0;
        const size_t total = views.cameras.size() * rigs.size();
        const auto start = std::chrono::steady_clock::now();
        for (const relume::Camera& view : views.cameras) {
          for (size_t r = 0; r < rigs.size(); ++r) {
            const std::string stem = view.image_name + "_" + rigs[r].name;
            const relume::Image rgba = relume::RenderRig(renderer, view, setup, rigs[r], options);
            relume::WriteRendering(out, stem, rgba, display);
            if (video) videos[r]->AddFrame(relume::ToDisplay(rgba, display));
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            ++done;
            spdlog::info("[{}/{}] {} ({} light{}, {}) {:.1f} s, about {:.0f} s left", done, total,
                         stem, rigs[r].members.size(), rigs[r].members.size() == 1 ? "" : "s",
                         flags.method, seconds, seconds / double(done) * double(total - done));
          }
        }
        for (size_t r = 0; r < videos.size(); ++r) {
          videos[r]->Finish();
          spdlog::info("video {} ({} frames at {} fps)", (out / (rigs[r].name + ".mp4")).string(),
                       videos[r]->Frames(), fps);
        }
        if (run) run->Commit({{"images", total}, {"videos", videos.size()}});
      });
}
