// The EXIF a photographer's camera writes that relume uses: lens and exposure for grouping and
// normalising photos, and the focus distance that gives a reconstruction metric scale.
#pragma once

#include <filesystem>
#include <string>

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

// Reads the header only (no pixels). Throws relume::Error naming the file when it is not an
// image OpenImageIO can open.
PhotoExif ReadPhotoExif(const std::filesystem::path& path);

}  // namespace relume
