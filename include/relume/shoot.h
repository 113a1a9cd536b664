// A photographer's shoot folder: images/, optional masks/, and shoot.json (the flash rig).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

struct FlashCalibration {
  glm::dvec3 offset_camera{0.0};  // flash position in the camera frame (OpenCV axes), metres
  double intensity = 0.0;         // linear pixel units at 1 m (see light.h)
};

struct Shoot {
  std::filesystem::path root;
  std::filesystem::path images_dir;
  std::filesystem::path masks_dir;       // empty when the shoot has no masks
  std::vector<std::string> image_names;  // sorted
  FlashCalibration flash;
  double sensor_width_mm = 0;  // shoot.json's camera.sensor_width_mm; 0 when absent

  std::filesystem::path ImagePath(const std::string& name) const;
  // The mask for an image (masks/<stem>.png), or empty when there is none.
  std::filesystem::path MaskPath(const std::string& name) const;
};

// Reads a shoot folder. Refuses a missing folder, an empty images/ and a shoot.json with
// missing or wrong-typed fields, naming the file.
Shoot LoadShoot(const std::filesystem::path& root);
FlashCalibration ReadFlashCalibration(const std::filesystem::path& shoot_json);
// shoot.json's camera.sensor_width_mm (the sensor's long side), which turns the EXIF focal
// length into pixels; 0 when the file or the field is absent. Refuses a value that is not a
// positive number, naming the file.
double ReadSensorWidthMm(const std::filesystem::path& shoot_json);
// A sensor width in millimetres: 1 to 200 (phones are ~5 mm wide, medium format ~54 mm); a
// value far outside is another unit.
bool PlausibleSensorWidthMm(double width);

}  // namespace relume
