// The `separate` stage's core (METHOD §1): project every photo onto the texel atlas with
// Embree visibility (of the camera and of the flash), undo the flash's inverse-square falloff, and
// estimate the diffuse albedo from the samples farthest from the specular peak.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "relume/camera.h"
#include "relume/image.h"
#include "relume/mesh.h"
#include "relume/shoot.h"
#include "relume/texel_samples.h"

namespace relume {

struct SeparationOptions {
  int resolution = 1024;              // atlas texels per side
  float min_cosine = 0.1f;            // drop samples more grazing than this (n.v and n.l)
  float mask_threshold = 0.5f;        // mask value above which a pixel is object
  std::vector<std::string> held_out;  // photos left out by name (for validation)
  // Every Nth photo of the shoot's order (the Nth, 2Nth, ...) is also left out, so that the
  // report can predict photos the fit never saw; 0 = none.
  int holdout_every = 10;

  void Check() const;
};

// Per photo: where its camera and flash were (world), what separate and fit need.
struct PhotoGeometry {
  glm::vec3 center{0.0f};
  glm::vec3 flash{0.0f};
};

// l, v, the flash distance and the cosines of one observation of surface point x, normal n.
struct SampleGeometry {
  glm::vec3 l{0.0f}, v{0.0f}, h{0.0f};
  float r2 = 1.0f;  // squared distance to the flash
  float n_dot_l = 0, n_dot_v = 0, n_dot_h = 0;
};
SampleGeometry ObservationGeometry(const glm::vec3& x, const glm::vec3& n,
                                   const PhotoGeometry& photo);
// The halfway vector alone, as ObservationGeometry computes it: the image-based renderer needs
// it for every photo sample of every pixel.
inline glm::vec3 HalfwayVector(const glm::vec3& x, const PhotoGeometry& photo) {
  const glm::vec3 to_flash = photo.flash - x;
  const glm::vec3 l = to_flash / std::sqrt(std::max(glm::dot(to_flash, to_flash), 1e-12f));
  return glm::normalize(l + glm::normalize(photo.center - x));
}

// The cameras in `cameras` that have a photo in the shoot, in the shoot's order, with the
// intrinsics rescaled to the photos' actual size. Photos without a camera are reported.
CameraSet MatchCamerasToShoot(const Shoot& shoot, const CameraSet& cameras);
std::vector<PhotoGeometry> PhotoGeometries(const CameraSet& cameras, const FlashCalibration& flash);

// The photos of `cameras` (in order) that separate leaves out: those named in
// `options.held_out` and every `holdout_every`-th one.
std::vector<std::string> HeldOutPhotos(const CameraSet& cameras, const SeparationOptions& options);

struct SeparationResult {
  TexelAtlas atlas;
  SampleStack samples;     // linear radiance per photo that sees each texel
  Image diffuse_estimate;  // RGB at atlas resolution
  size_t photos_used = 0;
  size_t shadowed_samples = 0;        // seen by the camera in the flash's shadow: left out
  std::vector<std::string> held_out;  // HeldOutPhotos(): no samples from these
};

SeparationResult SeparateShoot(const Shoot& shoot, const CameraSet& cameras, const Mesh& mesh,
                               const SeparationOptions& options);

// Robust diffuse albedo of one texel: the median, per channel, of the flash-normalised
// radiance I pi r^2 / (E n.l) over the half of the samples farthest from the specular peak.
glm::vec3 EstimateDiffuse(const glm::vec3& x, const glm::vec3& n, const Observation* obs,
                          size_t count, const std::vector<PhotoGeometry>& photos,
                          double flash_intensity);

// METHOD §1 and §3: each sample's specular residual S_i = I_i - (rho_d/pi) (E (n.l_i)/r_i^2
// + E_ind,i) - F0 L_refl,i turned into the microfacet sample M_i = 4 S_i r_i^2 (n.v_i) / E,
// with rho_d the fitted albedo (`diffuse` at atlas resolution). `indirect`, when given, holds
// E_ind per observation (FlashInterreflection, with the fit's ray count): the flash light a
// concavity gets off its own walls is diffuse, not specular, and the renderer's bounces add it
// again under any light. `reflected`, when given, holds L_refl (FlashReflection, as the fit
// saw it), the lit walls seen in the mirror direction, times `specular_f0` (the fitted F0 at
// atlas resolution): a reflection of the object under the flash, not the lobe's response to
// it. `normals`, when given, are the texels' shading normals (the fit's refined ones, which the
// renderer shades with); else the atlas'. The IBR renderer blends these.
SampleStack MicrofacetSamples(const TexelAtlas& atlas, const SampleStack& samples,
                              const std::vector<PhotoGeometry>& photos, double flash_intensity,
                              const Image& diffuse,
                              const std::vector<glm::vec3>* indirect = nullptr,
                              const std::vector<glm::vec3>* reflected = nullptr,
                              const Image* specular_f0 = nullptr,
                              const std::vector<glm::vec3>* normals = nullptr);

}  // namespace relume
