// relume_evaluate_cameras: how far a set of cameras (e.g. WS/sfm/cameras.json from COLMAP) is
// from reference cameras (a dataset's truth, a Metashape alignment) after the best similarity:
// registration, median and worst rotation and camera-centre errors, per photo as JSON.
#include <spdlog/spdlog.h>

#include "relume/camera.h"
#include "relume/files.h"
#include "relume/json_io.h"
#include "relume/similarity.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string cameras_path, reference_path, out;
  return relume::StageMain(
      "evaluate-cameras", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--cameras", cameras_path,
                       "Cameras to measure: JSON, COLMAP model folder or Metashape XML")
            ->required();
        app.add_option("--reference", reference_path, "Reference cameras, any supported format")
            ->required();
        app.add_option("--out", out, "Write the measurements (per photo) to this JSON file");
      },
      [&] {
        const relume::CameraSet cameras = relume::ReadCameras(cameras_path);
        const relume::CameraSet reference = relume::ReadCameras(reference_path);
        const relume::CameraAlignment a = relume::AlignCameras(cameras, reference);
        const size_t total = reference.cameras.size();
        spdlog::info("registered: {} of {} reference photos ({:.1f} %)", a.photos.size(), total,
                     100.0 * double(a.photos.size()) / double(total));
        spdlog::info("similarity: scale {:.6g}, fitted on {} photos", a.similarity.scale,
                     a.photos.size() - a.outliers.size());
        if (!a.outliers.empty()) {
          spdlog::warn(
              "{} photo(s) left out of the fit, their centres more than 5 median errors off, "
              "e.g. {}",
              a.outliers.size(), a.outliers.front());
        }
        spdlog::info("rotation error: median {:.4f} deg, max {:.4f} deg", a.median_rotation_deg,
                     a.max_rotation_deg);
        spdlog::info("centre error: median {:.4f} mm, max {:.4f} mm (reference units x 1000)",
                     1000 * a.median_center_m, 1000 * a.max_center_m);
        if (!a.missing.empty()) {
          spdlog::warn("{} reference photo(s) have no camera, e.g. {}", a.missing.size(),
                       a.missing.front());
        }
        if (out.empty()) return;
        relume::Json per_photo = relume::Json::array();
        for (const auto& p : a.photos) {
          per_photo.push_back({{"image", p.image_name},
                               {"rotation_deg", p.rotation_deg},
                               {"center_m", p.center_m}});
        }
        const relume::Json result = {{"cameras", cameras_path},
                                     {"reference", reference_path},
                                     {"reference_photos", total},
                                     {"registered", a.photos.size()},
                                     {"missing", a.missing},
                                     {"outliers", a.outliers},
                                     {"similarity_scale", a.similarity.scale},
                                     {"median_rotation_deg", a.median_rotation_deg},
                                     {"max_rotation_deg", a.max_rotation_deg},
                                     {"median_center_m", a.median_center_m},
                                     {"max_center_m", a.max_center_m},
                                     {"photos", per_photo}};
        relume::WriteJsonFileAtomic(out, result);
      });
}
