// The EXIF a photographer's camera writes that relume uses: lens and exposure for grouping and
// normalising photos, and the focus distance that gives a reconstruction metric scale.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relume {

struct PhotoExif {
  int width = 0, height = 0;
  std::string make, model, lens;
  double focal_mm = 0;            // 0 when absent
  double focal_35mm = 0;          // FocalLengthIn35mmFilm
  double exposure_s = 0;          // ExposureTime
  double f_number = 0;            // FNumber
  double iso = 0;                 // PhotographicSensitivity (or RecommendedExposureIndex)
  double subject_distance_m = 0;  // SubjectDistance: the focus distance; 0 when absent
};

// Flash exposure of a photo relative to the others: a flash fires for less time than the
// shutter stays open, so what reaches the sensor scales with ISO / N² and not with the
// shutter time. 1 when the photo lacks ISO or aperture.
double FlashExposureGain(const PhotoExif& exif);

// Per photo, the factor that brings its pixel values to the shoot's usual flash exposure (the
// median gain over `exifs`, which the flash calibration is taken to have been made at).
std::vector<double> ExposureNormalisation(const std::vector<PhotoExif>& exifs);

// Reads the header only (no pixels). Throws relume::Error naming the file when it is not an
// image OpenImageIO can open.
PhotoExif ReadPhotoExif(const std::filesystem::path& path);

}  // namespace relume
