#include "relume/relight_job.h"

#include <algorithm>
#include <cmath>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {

RenderFlags RenderFlags::ForMeasurement() {
  RenderFlags flags;
  flags.options.environment_samples = 1024;
  flags.options.indirect_samples = 64;
  return flags;
}

void RenderFlags::Declare(CLI::App& app) {
  app.add_option("--method", method, "ibr (the paper's image-based method) or fitted")
      ->capture_default_str();
  app.add_option("--pixel-samples", options.pixel_samples, "Camera rays per pixel")
      ->capture_default_str();
  app.add_option("--pixel-filter-radius", options.pixel_filter_radius,
                 "Radius (px) of the Blackman-Harris pixel filter the camera rays are drawn from")
      ->capture_default_str();
  app.add_option("--edge-samples", options.edge_samples,
                 "Camera rays per pixel where the object's silhouette crosses it, with the "
                 "pixel's light samples and paths spread over them (at most --pixel-samples: "
                 "no more than elsewhere)")
      ->capture_default_str();
  app.add_option("--env-samples", options.environment_samples,
                 "Light samples per pixel for environment and area lights")
      ->capture_default_str();
  app.add_option("--irradiance-samples", options.irradiance_samples,
                 "Visibility rays per texel for the diffuse term of environment and area lights")
      ->capture_default_str();
  app.add_option("--ibr-exponent", options.ibr_exponent, "Halfway-vector blending exponent")
      ->capture_default_str();
  app.add_flag("--no-lobe-transport", no_lobe_transport,
               "ibr: the paper's method as written: the photos' microfacet samples blended "
               "as they are for point lights (METHOD §4) and reflected about their halfway "
               "vectors for environment and area lights (§5-6), without carrying each along "
               "the fitted lobe");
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
  resolved.ibr_lobe_transport = !no_lobe_transport;
  resolved.Check();
  return resolved;
}

Json RenderFlags::ToJson() const {
  const RenderOptions o = Resolve();
  return {{"method", method},
          {"pixel_samples", o.pixel_samples},
          {"edge_samples", o.edge_samples},
          {"pixel_filter_radius", o.pixel_filter_radius},
          {"env_samples", o.environment_samples},
          {"irradiance_samples", o.irradiance_samples},
          {"ibr_exponent", o.ibr_exponent},
          {"ibr_lobe_transport", o.ibr_lobe_transport},
          {"shadows", o.shadows},
          {"fresnel", o.terms.fresnel},
          {"seed", o.seed},
          {"bounces", o.bounces},
          {"indirect_samples", o.indirect_samples}};
}

void DisplayFlags::Declare(CLI::App& app) {
  app.add_option("--exposure", options.exposure,
                 "Exposure in EV (stops): scales the EXR and the PNG by 2^EV")
      ->capture_default_str();
  app.add_option("--tone-map", tone_map,
                 "PNG and video tone curve: srgb (clip, as a camera JPEG) or filmic (ACES)")
      ->capture_default_str();
  app.add_flag("--transparent", options.transparent,
               "Transparent background: no environment behind the object, PNG with alpha");
}

DisplayOptions DisplayFlags::Resolve() const {
  DisplayOptions resolved = options;
  resolved.curve = ParseToneCurve(tone_map);
  resolved.Check();
  return resolved;
}

Json DisplayFlags::ToJson() const {
  const DisplayOptions o = Resolve();
  return {{"exposure", o.exposure}, {"tone_map", tone_map}, {"transparent", o.transparent}};
}

std::vector<LightRig> RenderedRigs(const LightSetup& setup, const std::vector<std::string>& only) {
  std::vector<LightRig> all;
  for (size_t i = 0; i < setup.lights.size(); ++i) {
    all.push_back({setup.lights[i].name, {{i, 1.0}}});
  }
  all.insert(all.end(), setup.rigs.begin(), setup.rigs.end());
  if (only.empty()) return all;
  std::vector<LightRig> chosen;
  for (const std::string& name : only) {
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const LightRig& rig) { return rig.name == name; });
    if (it == all.end()) {
      std::string names;
      for (const LightRig& rig : all) names += (names.empty() ? "" : ", ") + rig.name;
      Fail("--only: no light or rig named \"{}\" (there are: {})", name, names);
    }
    chosen.push_back(*it);
  }
  return chosen;
}

Image RenderRig(const Renderer& renderer, const Camera& view, const LightSetup& setup,
                const LightRig& rig, const RenderOptions& options) {
  Image sum;
  for (const LightRig::Member& member : rig.members) {
    const Image image = renderer.Render(view, setup.lights.at(member.light), options);
    if (sum.Empty()) {
      sum = Image(image.width, image.height, 4);
      for (size_t p = 3; p < image.pixels.size(); p += 4) sum.pixels[p] = image.pixels[p];
    }
    // Light adds: colour sums; the coverage is the object's, the same under every light.
    for (size_t p = 0; p < image.pixels.size(); ++p) {
      if (p % 4 != 3) sum.pixels[p] += float(member.scale) * image.pixels[p];
    }
  }
  return sum;
}

void WriteRendering(const fs::path& dir, const std::string& stem, const Image& rgba,
                    const DisplayOptions& display) {
  if (display.exposure == 0) {
    WriteImage(dir / (stem + ".exr"), rgba);
  } else {
    Image exposed = rgba;
    const float scale = float(std::exp2(display.exposure));
    for (size_t p = 0; p < exposed.pixels.size(); ++p) {
      if (p % 4 != 3) exposed.pixels[p] *= scale;
    }
    WriteImage(dir / (stem + ".exr"), exposed);
  }
  WriteImage(dir / (stem + ".png"), ToDisplay(rgba, display));
}

}  // namespace relume
