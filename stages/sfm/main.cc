// relume_sfm: the cameras of a shoot, imported (relume/datasets JSON, COLMAP model folder,
// Metashape XML) or computed by running COLMAP. Writes WS/sfm/cameras.json.
#include <algorithm>
#include <map>
#include <unordered_map>

#include <spdlog/spdlog.h>

#include "relume/colmap_model.h"
#include "relume/colmap_sfm.h"
#include "relume/error.h"
#include "relume/exif.h"
#include "relume/files.h"
#include "relume/metric_scale.h"
#include "relume/separation.h"
#include "relume/shoot.h"
#include "relume/stage.h"

namespace {

struct ScaleOptions {
  std::string source = "auto";  // auto | subject-distance | camera-distance | reference | none
  double camera_distance_m = 0;
  std::string reference;

  void Check() const {
    if (source != "auto" && source != "subject-distance" && source != "camera-distance" &&
        source != "reference" && source != "none") {
      relume::Fail("--scale '{}' is not auto, subject-distance, camera-distance, reference or none",
                   source);
    }
    if (source == "camera-distance" && !(camera_distance_m > 0)) {
      relume::Fail("--scale camera-distance needs --camera-distance METRES (> 0)");
    }
    if (source == "reference" && reference.empty()) {
      relume::Fail("--scale reference needs --scale-reference FILE (cameras in metres)");
    }
  }
};

// Gives COLMAP's model (arbitrary units) metres, from the source the user chose; "auto" takes
// reference cameras or a known distance when given, else the photos' EXIF focus distances.
relume::MetricScale ChooseScale(const ScaleOptions& o, const relume::ColmapModel& model,
                                const std::map<std::string, relume::PhotoExif>& exif) {
  const auto& cameras = model.cameras.cameras;
  if (o.source == "reference" || (o.source == "auto" && !o.reference.empty())) {
    return relume::ScaleFromReference(model, relume::ReadCameras(o.reference));
  }
  if (o.source == "camera-distance" || (o.source == "auto" && o.camera_distance_m > 0)) {
    return relume::ScaleFromFocusDistances(
        model, std::vector<double>(cameras.size(), o.camera_distance_m), "camera_distance");
  }
  if (o.source == "none") return {"none", {}, 0, 0};
  std::vector<double> focus;
  focus.reserve(cameras.size());
  for (const relume::Camera& c : cameras) {
    const auto it = exif.find(c.image_name);
    focus.push_back(it != exif.end() ? it->second.subject_distance_m : 0.0);
  }
  try {
    return relume::ScaleFromFocusDistances(model, focus, "subject_distance");
  } catch (const relume::Error& e) {
    if (o.source != "auto") throw;
    spdlog::warn(
        "no metric scale: {}; the flash falloff will be wrong. Give --camera-distance "
        "or --scale-reference",
        e.what());
    return {"none", {}, 0, 0};
  }
}

// Per photo: registered or not, and for COLMAP's model the observations and the mean
// reprojection error of the points it sees (COLMAP keeps one error per point: the mean over
// its track, so this is the mean of those means).
relume::Json Registration(const relume::Shoot& shoot, const relume::CameraSet& cameras,
                          const relume::ColmapModel* model,
                          const std::vector<std::string>& stray = {}) {
  std::map<std::string, std::pair<int, double>> seen;  // name -> (observations, error sum)
  if (model != nullptr && model->image_ids.size() == model->cameras.cameras.size()) {
    std::unordered_map<uint32_t, std::string> name_of;
    for (size_t i = 0; i < model->image_ids.size(); ++i) {
      name_of[model->image_ids[i]] = model->cameras.cameras[i].image_name;
    }
    for (const relume::SparsePoint& p : model->points) {
      for (uint32_t id : p.track_images) {
        auto& [n, sum] = seen[name_of[id]];
        ++n;
        sum += p.error;
      }
    }
  }
  relume::Json photos = relume::Json::array();
  for (const std::string& name : shoot.image_names) {
    relume::Json photo = {{"image", name}, {"registered", cameras.Find(name) != nullptr}};
    if (std::find(stray.begin(), stray.end(), name) != stray.end()) photo["stray"] = true;
    const auto it = seen.find(name);
    if (it != seen.end() && it->second.first > 0) {
      photo["observations"] = it->second.first;
      photo["mean_reprojection_error_px"] = it->second.second / it->second.first;
    }
    photos.push_back(photo);
  }
  return {{"source", model != nullptr ? "colmap" : "import"}, {"photos", photos}};
}

// Opens every photo's header before COLMAP sees it, so a corrupt or mislabelled file is named
// here, and either stops the stage or is left out with a warning. Returns the readable
// photos' EXIF, by name.
std::map<std::string, relume::PhotoExif> ReadablePhotos(const relume::Shoot& shoot, bool skip) {
  std::map<std::string, relume::PhotoExif> readable;
  for (const std::string& name : shoot.image_names) {
    try {
      readable.emplace(name, relume::ReadPhotoExif(shoot.ImagePath(name)));
    } catch (const relume::Error& e) {
      if (!skip) {
        throw relume::Error(std::string(e.what()) + " (pass --unreadable skip to leave it out)");
      }
      spdlog::warn("skipping an unreadable photo: {}", e.what());
    }
  }
  if (readable.size() < 2) {
    relume::Fail("{}: {} readable photo(s); structure from motion needs at least 2",
                 shoot.images_dir.string(), readable.size());
  }
  return readable;
}

}  // namespace

int main(int argc, char** argv) {
  std::string shoot_dir, workspace, import_cameras,
      colmap = "colmap", matcher = "auto", camera_grouping = "lens",
      descriptor_matching = relume::ColmapSfmOptions().descriptor_matching,
      camera_model = relume::ColmapSfmOptions().camera_model,
      refine_principal_point = relume::ColmapSfmOptions().refine_principal_point,
      refine_focal = relume::ColmapSfmOptions().refine_focal;
  double sensor_width_mm = -1;  // -1: shoot.json's
  ScaleOptions scale_options;
  int keyframe_every = 0;
  relume::StrayCameraOptions stray_cameras;
  std::string unreadable = "refuse";
  bool force = false;
  return relume::StageMain(
      "sfm", argc, argv,
      [&](CLI::App& app) {
        app.add_option("shoot", shoot_dir, "Shoot folder (images/, masks/, shoot.json)")
            ->required();
        app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
        app.add_option(
               "--import-cameras", import_cameras,
               "Cameras made elsewhere: cameras.json, a COLMAP model folder or a Metashape XML")
            ->type_name("PATH");
        app.add_option("--colmap", colmap, "The colmap program");
        app.add_option("--matcher", matcher, "COLMAP matching: auto, exhaustive, sequential");
        app.add_option("--descriptor-matching", descriptor_matching,
                       "Who compares the SIFT descriptors: relume (exact, fast on the CPU; "
                       "COLMAP verifies) or colmap (its own matchers)")
            ->capture_default_str()
            ->check(CLI::IsMember({"relume", "colmap"}));
        app.add_option("--camera-grouping", camera_grouping,
                       "Photos sharing intrinsics in COLMAP: lens (EXIF body+lens+focal), folder, "
                       "photo")
            ->capture_default_str();
        app.add_option("--camera-model", camera_model,
                       "COLMAP camera model refined per lens: RADIAL (k1, k2), OPENCV (and p1, "
                       "p2), FULL_OPENCV (and k3), SIMPLE_RADIAL, PINHOLE, SIMPLE_PINHOLE")
            ->capture_default_str();
        app.add_option("--refine-principal-point", refine_principal_point,
                       "Principal points in the last bundle adjustment: auto (refined where the "
                       "sparse points cover a third of the frame), always, never")
            ->capture_default_str()
            ->check(CLI::IsMember({"auto", "always", "never"}));
        app.add_option("--sensor-width", sensor_width_mm,
                       "Sensor width in mm (its long side), which with the EXIF focal length "
                       "gives the focal length in pixels (-1: shoot.json's "
                       "camera.sensor_width_mm; 0: COLMAP's guess from the EXIF)")
            ->capture_default_str();
        app.add_option("--refine-focal", refine_focal,
                       "Focal lengths in the bundle adjustments after mapping: auto (held at "
                       "the sensor width's unless refining lowers the reprojection error by "
                       "0.5 %), always, never")
            ->capture_default_str()
            ->check(CLI::IsMember({"auto", "always", "never"}));
        app.add_option(
               "--keyframe-every", keyframe_every,
               "Sequential matching's loop-closing pass against every k-th photo (0 = auto, "
               "-1 = off)")
            ->capture_default_str();
        app.add_option("--stray-distance", stray_cameras.max_distance_ratio,
                       "Leave out registered photos farther from the sparse points' centre "
                       "than this many times the median photo's distance, or facing away "
                       "from it (0: keep far ones)")
            ->capture_default_str();
        app.add_option("--stray-turn", stray_cameras.max_sequence_turn_deg,
                       "Leave out a registered photo turned more than this many degrees from "
                       "both its neighbours in name order, while they agree (0: off)")
            ->capture_default_str();
        app.add_option(
               "--unreadable", unreadable,
               "A photo that cannot be read: refuse (stop, naming it) or skip (leave it out)")
            ->capture_default_str()
            ->check(CLI::IsMember({"refuse", "skip"}));
        app.add_option("--scale", scale_options.source,
                       "Metric scale of a COLMAP model: auto, subject-distance (EXIF focus "
                       "distance), camera-distance, reference, none")
            ->capture_default_str();
        app.add_option("--camera-distance", scale_options.camera_distance_m,
                       "Known camera-to-object distance in metres (for --scale camera-distance)");
        app.add_option("--scale-reference", scale_options.reference,
                       "Cameras in metres to align the model to (for --scale reference)")
            ->type_name("PATH");
        app.add_flag("--force", force, "Rerun even when up to date");
      },
      [&] {
        scale_options.Check();
        stray_cameras.Check();
        const relume::Shoot shoot = relume::LoadShoot(shoot_dir);
        if (sensor_width_mm < 0) {
          sensor_width_mm = shoot.sensor_width_mm;
        } else if (sensor_width_mm > 0 && !relume::PlausibleSensorWidthMm(sensor_width_mm)) {
          relume::Fail(
              "--sensor-width {}: expected the sensor's width in millimetres (36 for "
              "full frame)",
              sensor_width_mm);
        }
        std::vector<relume::fs::path> inputs = {shoot.images_dir, shoot.root / "shoot.json"};
        if (!import_cameras.empty()) inputs.push_back(import_cameras);
        if (!scale_options.reference.empty()) inputs.push_back(scale_options.reference);
        relume::Json params = {{"import_cameras", !import_cameras.empty()},
                               {"matcher", matcher},
                               {"descriptor_matching", descriptor_matching},
                               {"camera_grouping", camera_grouping},
                               {"camera_model", camera_model},
                               {"refine_principal_point", refine_principal_point},
                               {"refine_focal", refine_focal},
                               {"sensor_width_mm", sensor_width_mm},
                               {"keyframe_every", keyframe_every},
                               {"stray_distance", stray_cameras.max_distance_ratio},
                               {"stray_turn", stray_cameras.max_sequence_turn_deg},
                               {"unreadable", unreadable},
                               {"scale", scale_options.source},
                               {"camera_distance_m", scale_options.camera_distance_m}};
        relume::StageRun run(workspace, "sfm", params, inputs);
        if (!force && run.UpToDate()) {
          spdlog::info("sfm is up to date; skipping (use --force to rerun)");
          return;
        }
        relume::fs::create_directories(run.Output());
        relume::CameraSet cameras;
        relume::Json summary, registration;
        if (!import_cameras.empty()) {
          spdlog::info("[1/1] importing cameras from {}", import_cameras);
          cameras = relume::MatchCamerasToShoot(shoot, relume::ReadCameras(import_cameras));
          summary["source"] = "import";
          registration = Registration(shoot, cameras, nullptr);
        } else {
          const std::map<std::string, relume::PhotoExif> readable =
              ReadablePhotos(shoot, unreadable == "skip");
          if (readable.size() < shoot.image_names.size()) {
            summary["unreadable"] = shoot.image_names.size() - readable.size();
          }
          relume::ColmapSfmOptions options;
          options.images_dir = shoot.images_dir;
          for (const auto& [name, exif] : readable) options.image_names.push_back(name);
          options.work_dir = run.Output() / "colmap";
          options.colmap = colmap;
          options.matcher = matcher;
          options.descriptor_matching = descriptor_matching;
          options.camera_grouping = camera_grouping;
          options.camera_model = camera_model;
          options.refine_principal_point = refine_principal_point;
          options.refine_focal = refine_focal;
          options.sensor_width_mm = sensor_width_mm;
          options.keyframe_every = keyframe_every;
          options.stray_cameras = stray_cameras;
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
              throw relume::Error(std::string(e.what()) +
                                  "\n(COLMAP's whole log: " + kept.string() + ")");
            }
            throw;
          }
          const relume::MetricScale scale = ChooseScale(scale_options, result.model, readable);
          if (scale.method != "none") {
            spdlog::info(
                "metric scale from {}: {:.6g} m per model unit ({} photos, spread {:.1f} %)",
                scale.method, scale.transform.scale, scale.photos_used,
                100 * scale.relative_spread);
          }
          const relume::ColmapModel metric = relume::TransformModel(result.model, scale.transform);
          relume::WriteColmapTextModel(run.Output() / "sparse", metric);
          cameras = relume::MatchCamerasToShoot(shoot, metric.cameras);
          summary["source"] = "colmap";
          summary["colmap_version"] = result.colmap_version;
          summary["dropped"] = result.dropped;
          summary["stray"] = result.stray;
          summary["camera_groups"] = result.camera_groups;
          summary["focal_length"] = {
              {"source", result.focal_from_sensor_width ? "sensor width" : "COLMAP (EXIF)"},
              {"sensor_width_mm", sensor_width_mm},
              {"refined", result.focal_refined}};
          summary["scale"] = scale.ToJson();
          registration = Registration(shoot, cameras, &metric, result.stray);
        }
        summary["registered"] = cameras.cameras.size();
        summary["photos"] = shoot.image_names.size();
        spdlog::info("{} of {} photos have cameras", cameras.cameras.size(),
                     shoot.image_names.size());
        relume::WriteCamerasJson(run.Output() / "cameras.json", cameras);
        relume::WriteJsonFileAtomic(run.Output() / "registration.json", registration);
        run.Commit(summary);
      });
}
