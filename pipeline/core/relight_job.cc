#include "relume/relight_job.h"

namespace relume {

void RenderFlags::Declare(CLI::App& app) {
  app.add_option("--method", method, "ibr (the paper's image-based method) or fitted")
      ->capture_default_str();
  app.add_option("--pixel-samples", options.pixel_samples, "Camera rays per pixel")
      ->capture_default_str();
  app.add_option("--env-samples", options.environment_samples,
                 "Light samples per pixel for environment and area lights")
      ->capture_default_str();
  app.add_option("--irradiance-samples", options.irradiance_samples,
                 "Visibility rays per texel for the diffuse term of environment and area lights")
      ->capture_default_str();
  app.add_option("--ibr-exponent", options.ibr_exponent, "Halfway-vector blending exponent")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "Random seed")->capture_default_str();
  app.add_option("--bounces", options.bounces,
                 "Global illumination: reflections off the object path traced with the fitted "
                 "materials (0: direct light only)")
      ->capture_default_str();
  app.add_option("--indirect-samples", options.indirect_samples,
                 "Paths per camera ray for the indirect light (with --bounces)")
      ->capture_default_str();
  app.add_flag("--no-shadows", no_shadows, "Leave out shadow rays");
  app.add_flag("--fresnel", options.terms.fresnel, "Schlick Fresnel in the fitted model");
}

RenderOptions RenderFlags::Resolve() const {
  RenderOptions resolved = options;
  resolved.method = ParseRenderMethod(method);
  resolved.shadows = !no_shadows;
  resolved.Check();
  return resolved;
}

Json RenderFlags::ToJson() const {
  const RenderOptions o = Resolve();
  return {{"method", method},
          {"pixel_samples", o.pixel_samples},
          {"env_samples", o.environment_samples},
          {"irradiance_samples", o.irradiance_samples},
          {"ibr_exponent", o.ibr_exponent},
          {"shadows", o.shadows},
          {"fresnel", o.terms.fresnel},
          {"seed", o.seed},
          {"bounces", o.bounces},
          {"indirect_samples", o.indirect_samples}};
}

void WriteRendering(const std::filesystem::path& dir, const std::string& stem, const Image& rgba) {
  WriteImage(dir / (stem + ".exr"), rgba);
  // The PNG is for looking at: opaque, so an environment stays visible behind the object.
  Image rgb(rgba.width, rgba.height, 3);
  for (int y = 0; y < rgba.height; ++y) {
    for (int x = 0; x < rgba.width; ++x) rgb.SetRgb(x, y, rgba.Rgb(x, y));
  }
  WriteImage(dir / (stem + ".png"), rgb);
}

}  // namespace relume
