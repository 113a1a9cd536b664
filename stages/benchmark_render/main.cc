// relume_benchmark_render: times the renderer on one bundle. Renders a frame of about
// --megapixels from a photo's pose under one light (default: the file's first environment)
// with each method, with and without shadows, --frames times each, and prints seconds per
// frame, rays per second and peak memory; then Embree alone on the same camera rays, the
// machine's ceiling for first-hit queries on this mesh. Measures, asserts nothing.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/light.h"
#include "relume/raycast.h"
#include "relume/relight_job.h"
#include "relume/relight_views.h"
#include "relume/render.h"
#include "relume/stage.h"

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

const relume::Light& ChooseLight(const std::vector<relume::Light>& lights,
                                 const std::string& name) {
  for (const relume::Light& light : lights) {
    if (name.empty() ? light.type == relume::LightType::kEnvironment : light.name == name) {
      return light;
    }
  }
  if (name.empty()) relume::Fail("the light file has no environment light; give --light NAME");
  relume::Fail("the light file has no light named \"{}\"", name);
}

// Embree alone: every camera ray of the frame, first hit only, no shading.
relume::Json TraceOnly(const relume::RayScene& scene, const relume::Camera& view, int repeats) {
  const int width = view.intrinsics.width, height = view.intrinsics.height;
  const glm::vec3 origin(view.Center());
  std::vector<double> seconds;
  std::atomic<uint64_t> hits{0};
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
      uint64_t local = 0;
      for (int y = rows.begin(); y != rows.end(); ++y) {
        for (int x = 0; x < width; ++x) {
          local += scene.Intersect(origin, glm::vec3(view.PixelRay({x + 0.5, y + 0.5}))).hit;
        }
      }
      hits += local;
    });
    seconds.push_back(Since(start));
  }
  const double s = Median(seconds), rays = double(width) * height;
  return {{"config", "embree first hits only"},
          {"seconds_per_frame", s},
          {"rays_per_second", rays / s},
          {"camera_rays", rays},
          {"hit_fraction", double(hits) / (rays * repeats)}};
}

// The same camera moved along its optical axis, aimed at the mesh's bounding sphere, to where
// that sphere just fits the frame's shorter side: the object fills the frame.
relume::Camera FillFrame(const relume::Camera& camera, const relume::Mesh& mesh) {
  glm::vec3 lo, hi;
  if (!mesh.Bounds(&lo, &hi)) relume::Fail("the bundle's mesh is empty");
  const glm::dvec3 center = 0.5 * (glm::dvec3(lo) + glm::dvec3(hi));
  double radius = 0;
  for (const glm::vec3& p : mesh.positions) {
    radius = std::max(radius, glm::length(glm::dvec3(p) - center));
  }
  const relume::Intrinsics& k = camera.intrinsics;
  const double half_fov =
      std::min(std::atan(0.5 * k.width / k.fx), std::atan(0.5 * k.height / k.fy));
  relume::Camera filled = camera;
  filled.intrinsics.cx = 0.5 * k.width;
  filled.intrinsics.cy = 0.5 * k.height;
  filled.t = -filled.R * (center - camera.Forward() * (radius / std::sin(half_fov)));
  filled.image_name = camera.image_name + "_filled";
  return filled;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bundle_dir, lights_file, light_name, photo, json_out;
  double megapixels = 1.0;
  int frames = 3;
  int photos = 0;
  std::vector<std::string> methods = {"ibr", "fitted"};
  std::string shadow_rows = "both";
  bool fill = false;
  relume::RenderFlags flags;
  // A benchmark frame: one camera ray per pixel, direct light (override as in relight).
  flags.options.pixel_samples = 1;
  flags.options.bounces = 0;
  return relume::StageMain(
      "benchmark-render", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--bundle", bundle_dir, "Bundle folder")->required();
        app.add_option("--lights", lights_file, "Light JSON")->required()->type_name("PATH");
        app.add_option("--light", light_name, "Light to render (default: the first environment)");
        app.add_option("--photo", photo, "Photo pose to render from (default: the first photo)");
        app.add_option("--megapixels", megapixels, "Frame size at the photo's aspect ratio")
            ->capture_default_str();
        app.add_option("--frames", frames,
                       "Frames per configuration (the first also builds caches)")
            ->capture_default_str();
        app.add_option("--methods", methods, "Methods to time")->delimiter(',');
        app.add_option("--shadows", shadow_rows, "Rows with shadow rays: both, on or off")
            ->check(CLI::IsMember({"both", "on", "off"}))
            ->capture_default_str();
        app.add_flag("--fill", fill,
                     "Move the camera along its axis until the object fills the frame (a photo's "
                     "pose leaves most pixels empty)");
        app.add_option("--photos", photos,
                       "Keep only this many of the bundle's photos, evenly spread (0: all): the "
                       "image-based method's time at another photo count")
            ->capture_default_str();
        app.add_option("--json", json_out, "Also write the figures as JSON");
        flags.Declare(app);
      },
      [&] {
        if (!(megapixels > 0.001 && megapixels <= 64))
          relume::Fail("--megapixels must be in (0, 64]");
        if (frames < 1 || frames > 100) relume::Fail("--frames must be in [1, 100]");
        if (photos < 0) relume::Fail("--photos must be 0 (all) or a photo count");
        relume::Bundle bundle = relume::ReadBundle(bundle_dir);
        if (photos > 0) relume::KeepPhotoSubset(&bundle, size_t(photos));
        const std::vector<relume::Light> lights = relume::ReadLights(lights_file);
        const relume::Light& light = ChooseLight(lights, light_name);
        relume::CameraSet views = photo.empty() ? relume::PhotoViews(bundle, 1)
                                                : relume::NamedPhotoViews(bundle, {photo});
        const relume::Intrinsics& k = views.cameras[0].intrinsics;
        relume::ResizeViews(&views,
                            int(std::lround(std::sqrt(megapixels * 1e6 * k.width / k.height))));
        if (fill) views.cameras[0] = FillFrame(views.cameras[0], bundle.mesh);
        const relume::Camera& view = views.cameras[0];
        const relume::RenderOptions base = flags.Resolve();
        const unsigned threads = std::thread::hardware_concurrency();
        spdlog::info(
            "bundle {}: {} photos, {} faces, {} texels, {} samples; light \"{}\" ({}); "
            "frame {}x{} ({:.2f} MP) from {}; {} pixel sample(s), {} bounce(s); {} threads",
            bundle_dir, bundle.cameras.cameras.size(), bundle.mesh.FaceCount(),
            bundle.atlas.positions.size(), bundle.ibr_samples.obs.size(), light.name,
            relume::LightTypeName(light.type), view.intrinsics.width, view.intrinsics.height,
            double(view.intrinsics.width) * view.intrinsics.height / 1e6, view.image_name,
            base.pixel_samples, base.bounces, threads);

        const relume::Renderer renderer(bundle);
        relume::Json rows = relume::Json::array();
        for (const std::string& method : methods) {
          for (const bool shadows : {false, true}) {
            if (shadow_rows != "both" && shadows != (shadow_rows == "on")) continue;
            relume::RenderOptions o = base;
            o.method = relume::ParseRenderMethod(method);
            o.shadows = shadows;
            const std::string config = method + (shadows ? ", shadows" : ", no shadows");
            std::vector<double> steady;
            relume::RenderStats first, last;
            for (int f = 0; f < frames; ++f) {
              relume::RenderStats stats;
              renderer.Render(view, light, o, &stats);
              spdlog::info("[{}/{}] {}: {:.3f} s, {:.1f} M rays", f + 1, frames, config,
                           stats.seconds, stats.rays / 1e6);
              (f == 0 ? first : last) = stats;
              if (f > 0 || frames == 1) steady.push_back(stats.seconds);
            }
            if (frames == 1) last = first;
            const double s = Median(steady);
            rows.push_back({{"config", config},
                            {"first_frame_seconds", first.seconds},
                            {"first_frame_rays", first.rays},
                            {"seconds_per_frame", s},
                            {"rays_per_frame", last.rays},
                            {"rays_per_second", s > 0 ? double(last.rays) / s : 0.0},
                            {"camera_rays", last.camera_rays},
                            {"peak_memory_mib", relume::PeakMemoryMiB()}});
          }
        }
        relume::RayScene scene(bundle.mesh);
        rows.push_back(TraceOnly(scene, view, std::max(3, frames)));
        spdlog::info("the object covers {:.0f} % of the frame",
                     100 * rows.back()["hit_fraction"].get<double>());

        // The first frame also fills the per-light caches (the diffuse term's shadowed
        // irradiance, built lazily per texel); later frames reuse them, as relight's views do.
        std::string table = fmt::format("\n{:<26} {:>10} {:>12} {:>12} {:>10}\n", "config",
                                        "s/frame", "first frame", "Mrays/s", "peak MiB");
        for (const relume::Json& row : rows) {
          table += fmt::format(
              "{:<26} {:>10.3f} {:>12.3f} {:>12.2f} {:>10.0f}\n", row["config"].get<std::string>(),
              row["seconds_per_frame"].get<double>(), row.value("first_frame_seconds", 0.0),
              row["rays_per_second"].get<double>() / 1e6, row.value("peak_memory_mib", 0.0));
        }
        std::fputs(table.c_str(), stdout);
        if (!json_out.empty()) {
          relume::WriteJsonFileAtomic(json_out, {{"bundle", bundle_dir},
                                                 {"light", light.name},
                                                 {"width", view.intrinsics.width},
                                                 {"height", view.intrinsics.height},
                                                 {"photos", bundle.cameras.cameras.size()},
                                                 {"threads", threads},
                                                 {"options", flags.ToJson()},
                                                 {"rows", rows},
                                                 {"peak_memory_mib", relume::PeakMemoryMiB()}});
        }
      });
}
