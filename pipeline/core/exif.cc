#include "relume/exif.h"

#include <cmath>

#include <OpenImageIO/imageio.h>

#include "relume/error.h"

namespace relume {
namespace {

double FloatAttribute(const OIIO::ImageSpec& spec, const char* name) {
  const float v = spec.get_float_attribute(name, 0.0f);
  return std::isfinite(v) && v > 0.0f ? double(v) : 0.0;
}

}  // namespace

PhotoExif ReadPhotoExif(const std::filesystem::path& path) {
  auto input = OIIO::ImageInput::open(path.string());
  if (!input) Fail("{}: cannot read the photo's header: {}", path.string(), OIIO::geterror());
  const OIIO::ImageSpec& spec = input->spec();
  PhotoExif exif;
  exif.width = spec.width;
  exif.height = spec.height;
  exif.make = spec.get_string_attribute("Make");
  exif.model = spec.get_string_attribute("Model");
  exif.lens = spec.get_string_attribute("Exif:LensModel");
  exif.focal_mm = FloatAttribute(spec, "Exif:FocalLength");
  exif.focal_35mm = FloatAttribute(spec, "Exif:FocalLengthIn35mmFilm");
  exif.exposure_s = FloatAttribute(spec, "ExposureTime");
  exif.f_number = FloatAttribute(spec, "FNumber");
  exif.iso = FloatAttribute(spec, "Exif:PhotographicSensitivity");
  if (exif.iso == 0) exif.iso = FloatAttribute(spec, "Exif:RecommendedExposureIndex");
  exif.subject_distance_m = FloatAttribute(spec, "Exif:SubjectDistance");
  input->close();
  return exif;
}

}  // namespace relume
