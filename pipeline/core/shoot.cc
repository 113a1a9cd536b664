#include "relume/shoot.h"

#include <algorithm>

#include "relume/error.h"
#include "relume/json_io.h"

namespace relume {

namespace fs = std::filesystem;

namespace {
bool IsPhotoExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" ||
         ext == ".exr";
}
}  // namespace

fs::path Shoot::ImagePath(const std::string& name) const { return images_dir / name; }

fs::path Shoot::MaskPath(const std::string& name) const {
  if (masks_dir.empty()) return {};
  const fs::path mask = masks_dir / (fs::path(name).stem().string() + ".png");
  return fs::exists(mask) ? mask : fs::path();
}

FlashCalibration ReadFlashCalibration(const fs::path& shoot_json) {
  const Json json = ReadJsonFile(shoot_json);
  const std::string where = shoot_json.string();
  const Json& flash = RequireField(json, "flash", where);
  FlashCalibration calibration;
  calibration.offset_camera = RequireVec3(flash, "offset_m", where + " (flash)");
  calibration.intensity = RequireNumber(flash, "intensity", where + " (flash)");
  if (calibration.intensity <= 0) Fail("{}: flash.intensity must be positive", where);
  if (glm::length(calibration.offset_camera) > 2.0) {
    Fail("{}: flash.offset_m is {:.2f} m from the lens; expected metres, a few cm", where,
         glm::length(calibration.offset_camera));
  }
  return calibration;
}

bool PlausibleSensorWidthMm(double width) { return width >= 1 && width <= 200; }

double ReadSensorWidthMm(const fs::path& shoot_json) {
  std::error_code ec;
  if (!fs::is_regular_file(shoot_json, ec)) return 0;
  const Json json = ReadJsonFile(shoot_json);
  const auto camera = json.find("camera");
  if (camera == json.end() || !camera->is_object() || !camera->contains("sensor_width_mm")) {
    return 0;
  }
  const double width = RequireNumber(*camera, "sensor_width_mm", shoot_json.string() + " (camera)");
  if (!PlausibleSensorWidthMm(width)) {
    Fail(
        "{}: camera.sensor_width_mm is {}; expected the sensor's width in millimetres (36 for "
        "full frame)",
        shoot_json.string(), width);
  }
  return width;
}

Shoot LoadShoot(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) Fail("{}: shoot folder not found", root.string());
  Shoot shoot;
  shoot.root = root;
  shoot.images_dir = root / "images";
  if (!fs::is_directory(shoot.images_dir, ec)) {
    Fail("{}: the shoot has no images/ folder", root.string());
  }
  for (const auto& entry : fs::directory_iterator(shoot.images_dir)) {
    if (entry.is_regular_file() && IsPhotoExtension(entry.path().extension().string())) {
      shoot.image_names.push_back(entry.path().filename().string());
    }
  }
  std::sort(shoot.image_names.begin(), shoot.image_names.end());
  if (shoot.image_names.empty()) {
    Fail("{}: no photos (JPEG, PNG, TIFF or EXR) in the folder", shoot.images_dir.string());
  }
  if (fs::is_directory(root / "masks", ec)) shoot.masks_dir = root / "masks";
  const fs::path shoot_json = root / "shoot.json";
  if (!fs::exists(shoot_json, ec)) {
    Fail("{}: missing; it gives the flash offset and calibrated intensity", shoot_json.string());
  }
  shoot.flash = ReadFlashCalibration(shoot_json);
  shoot.sensor_width_mm = ReadSensorWidthMm(shoot_json);
  return shoot;
}

}  // namespace relume
