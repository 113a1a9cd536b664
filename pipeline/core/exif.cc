#include "relume/exif.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>

#include "relume/error.h"
#include "relume/oiio_open.h"

namespace relume {
namespace {

double FloatAttribute(const OIIO::ImageSpec& spec, const char* name) {
  const float v = spec.get_float_attribute(name, 0.0f);
  return std::isfinite(v) && v > 0.0f ? double(v) : 0.0;
}

}  // namespace

double FlashExposureGain(const PhotoExif& exif) {
  if (!(exif.iso > 0) || !(exif.f_number > 0)) return 1.0;
  return exif.iso / (exif.f_number * exif.f_number);
}

std::vector<double> ExposureNormalisation(const std::vector<PhotoExif>& exifs) {
  std::vector<double> gains, known;
  for (const PhotoExif& e : exifs) {
    gains.push_back(FlashExposureGain(e));
    if (e.iso > 0 && e.f_number > 0) known.push_back(gains.back());
  }
  std::vector<double> factors(exifs.size(), 1.0);
  if (known.empty()) return factors;
  std::nth_element(known.begin(), known.begin() + long(known.size() / 2), known.end());
  const double reference = known[known.size() / 2];
  for (size_t i = 0; i < exifs.size(); ++i) {
    const PhotoExif& e = exifs[i];
    if (e.iso > 0 && e.f_number > 0) factors[i] = reference / gains[i];
  }
  return factors;
}

PhotoExif ReadPhotoExif(const std::filesystem::path& path) {
  auto input = OpenImageInput(path);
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
