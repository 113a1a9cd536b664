#include "relume/separation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "relume/brdf.h"
#include "relume/error.h"
#include "relume/exif.h"
#include "relume/raycast.h"
#include "relume/stage.h"

namespace relume {

void SeparationOptions::Check() const {
  if (resolution < 16 || resolution > 8192) Fail("--resolution must be in [16, 8192]");
  if (!(min_cosine >= 0.0f && min_cosine < 1.0f)) Fail("--min-cosine must be in [0, 1)");
  if (!(mask_threshold > 0.0f && mask_threshold < 1.0f)) Fail("mask threshold must be in (0, 1)");
  if (holdout_every < 0 || holdout_every == 1) {
    Fail("--holdout-every must be 0 (none) or at least 2 (got {})", holdout_every);
  }
}

std::vector<std::string> HeldOutPhotos(const CameraSet& cameras, const SeparationOptions& options) {
  std::vector<std::string> out;
  for (size_t p = 0; p < cameras.cameras.size(); ++p) {
    const std::string& name = cameras.cameras[p].image_name;
    const bool named =
        std::find(options.held_out.begin(), options.held_out.end(), name) != options.held_out.end();
    const bool periodic = options.holdout_every > 0 && (p + 1) % options.holdout_every == 0;
    if (named || periodic) out.push_back(name);
  }
  return out;
}

SampleGeometry ObservationGeometry(const glm::vec3& x, const glm::vec3& n,
                                   const PhotoGeometry& photo) {
  SampleGeometry g;
  const glm::vec3 to_flash = photo.flash - x;
  g.r2 = std::max(glm::dot(to_flash, to_flash), 1e-12f);
  g.l = to_flash / std::sqrt(g.r2);
  g.v = glm::normalize(photo.center - x);
  g.h = glm::normalize(g.l + g.v);
  g.n_dot_l = glm::dot(n, g.l);
  g.n_dot_v = glm::dot(n, g.v);
  g.n_dot_h = glm::dot(n, g.h);
  return g;
}

CameraSet MatchCamerasToShoot(const Shoot& shoot, const CameraSet& cameras) {
  CameraSet matched;
  std::vector<std::string> missing;
  for (const std::string& name : shoot.image_names) {
    const Camera* camera = cameras.FindPhoto(name);
    if (!camera) {
      missing.push_back(name);
      continue;
    }
    Camera c = *camera;
    c.image_name = name;
    const glm::ivec2 size = ReadImageSize(shoot.ImagePath(name));
    if (size.x != c.intrinsics.width || size.y != c.intrinsics.height) {
      const double aspect_camera = double(c.intrinsics.width) / c.intrinsics.height;
      const double aspect_photo = double(size.x) / size.y;
      if (std::abs(aspect_camera - aspect_photo) > 0.01 * aspect_camera) {
        Fail("{}: photo is {}x{} but its camera is {}x{} (different aspect ratio)",
             shoot.ImagePath(name).string(), size.x, size.y, c.intrinsics.width,
             c.intrinsics.height);
      }
      c.intrinsics = c.intrinsics.Rescaled(size.x, size.y);
    }
    matched.cameras.push_back(c);
  }
  if (!missing.empty()) {
    spdlog::warn("{} of {} photos have no camera and are left out (first: {})", missing.size(),
                 shoot.image_names.size(), missing.front());
  }
  if (matched.cameras.empty()) {
    Fail("{}: no photo of the shoot has a camera (names do not match)", shoot.images_dir.string());
  }
  return matched;
}

std::vector<PhotoGeometry> PhotoGeometries(const CameraSet& cameras,
                                           const FlashCalibration& flash) {
  std::vector<PhotoGeometry> out;
  for (const Camera& c : cameras.cameras) {
    out.push_back({glm::vec3(c.Center()), glm::vec3(c.FlashPosition(flash.offset_camera))});
  }
  return out;
}

glm::vec3 EstimateDiffuse(const glm::vec3& x, const glm::vec3& n, const Observation* obs,
                          size_t count, const std::vector<PhotoGeometry>& photos,
                          double flash_intensity) {
  if (count == 0) return glm::vec3(0.0f);
  struct Normalised {
    float n_dot_h, n_dot_l;
    glm::vec3 albedo;
  };
  std::vector<Normalised> values;
  values.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const SampleGeometry g = ObservationGeometry(x, n, photos[obs[i].photo]);
    if (g.n_dot_l <= 0 || obs[i].saturated) continue;
    // rho = I pi r^2 / (E n.l): the Lambertian reading of the datasets' flash calibration.
    values.push_back({g.n_dot_h, g.n_dot_l,
                      obs[i].radiance * float(kPi * g.r2 / (flash_intensity * g.n_dot_l))});
  }
  if (values.empty()) return glm::vec3(0.0f);
  // Far from the peak, but not grazing: a grazing sample divides normal and registration
  // errors by a small n.l.
  std::sort(values.begin(), values.end(),
            [](const Normalised& a, const Normalised& b) { return a.n_dot_h < b.n_dot_h; });
  std::vector<Normalised> moderate;
  for (const Normalised& v : values) {
    if (v.n_dot_l >= 0.3f) moderate.push_back(v);
  }
  if (moderate.size() >= 3) values.swap(moderate);
  const size_t keep = std::max<size_t>(1, (values.size() * 3 + 4) / 5);
  glm::vec3 median;
  std::vector<float> channel(keep);
  for (int c = 0; c < 3; ++c) {
    for (size_t i = 0; i < keep; ++i) channel[i] = values[i].albedo[c];
    std::nth_element(channel.begin(), channel.begin() + keep / 2, channel.end());
    median[c] = channel[keep / 2];
  }
  return glm::max(median, glm::vec3(0.0f));
}

namespace {

struct PendingSample {
  uint32_t texel;
  Observation obs;
};

// Whether every pixel of the 3x3 neighbourhood of (x, y) is object: bilinear samples at a
// silhouette would otherwise blend in the background.
bool InsideMask(const Image& mask, int x, int y, float threshold) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int px = std::clamp(x + dx, 0, mask.width - 1);
      const int py = std::clamp(y + dy, 0, mask.height - 1);
      if (mask.At(px, py, 0) < threshold) return false;
    }
  }
  return true;
}

// The channels clipped anywhere in the bicubic footprint whose corner is (x, y).
uint32_t SaturatedChannels(const Photo& photo, int x, int y) {
  const int w = photo.linear.width, h = photo.linear.height;
  uint32_t channels = 0;
  for (int dy = -1; dy <= 2; ++dy) {
    for (int dx = -1; dx <= 2; ++dx) {
      const int px = std::clamp(x + dx, 0, w - 1), py = std::clamp(y + dy, 0, h - 1);
      channels |= photo.saturated[size_t(py) * w + px];
    }
  }
  return channels;
}

}  // namespace

SeparationResult SeparateShoot(const Shoot& shoot, const CameraSet& cameras, const Mesh& mesh,
                               const SeparationOptions& options) {
  options.Check();
  SeparationResult result;
  result.atlas = RasterizeAtlas(mesh, options.resolution);
  const TexelAtlas& atlas = result.atlas;
  spdlog::info("Atlas {}x{}: {} surface texels", atlas.resolution, atlas.resolution, atlas.Count());
  const RayScene scene(mesh);
  const std::vector<PhotoGeometry> photos = PhotoGeometries(cameras, shoot.flash);
  result.held_out = HeldOutPhotos(cameras, options);
  if (!result.held_out.empty()) {
    spdlog::info("{} of {} photos held out for validation (no samples from them)",
                 result.held_out.size(), cameras.cameras.size());
  }

  std::vector<PhotoExif> exifs;
  for (const Camera& camera : cameras.cameras) {
    exifs.push_back(ReadPhotoExif(shoot.ImagePath(camera.image_name)));
  }
  const std::vector<double> exposure = ExposureNormalisation(exifs);
  for (size_t p = 0; p < exposure.size(); ++p) {
    if (std::abs(exposure[p] - 1.0) > 1e-3) {
      spdlog::info(
          "{}: flash exposure (ISO {}, f/{}) differs from the shoot's; pixel values "
          "scaled by {:.3f}",
          cameras.cameras[p].image_name, exifs[p].iso, exifs[p].f_number, exposure[p]);
    }
  }

  std::vector<PendingSample> pending;
  Progress progress("photos projected onto the atlas", cameras.cameras.size());
  for (size_t p = 0; p < cameras.cameras.size(); ++p) {
    const Camera& camera = cameras.cameras[p];
    progress.Advance();
    if (std::find(result.held_out.begin(), result.held_out.end(), camera.image_name) !=
        result.held_out.end()) {
      continue;
    }
    const Photo photo = ReadPhoto(shoot.ImagePath(camera.image_name));
    Image mask;
    const std::filesystem::path mask_path = shoot.MaskPath(camera.image_name);
    if (!mask_path.empty()) {
      mask = ReadImage(mask_path, true);
      if (mask.width != photo.linear.width || mask.height != photo.linear.height) {
        Fail("{}: mask is {}x{} but its photo is {}x{}", mask_path.string(), mask.width,
             mask.height, photo.linear.width, photo.linear.height);
      }
    }
    ++result.photos_used;
    std::atomic<size_t> shadowed_samples{0};
    std::mutex merge;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, atlas.Count(), 4096),
        [&](const tbb::blocked_range<size_t>& range) {
          std::vector<PendingSample> local;
          for (size_t t = range.begin(); t != range.end(); ++t) {
            const glm::vec3& x = atlas.positions[t];
            const glm::vec3& n = atlas.normals[t];
            const SampleGeometry g = ObservationGeometry(x, n, photos[p]);
            if (g.n_dot_v < options.min_cosine || g.n_dot_l < options.min_cosine) continue;
            glm::dvec2 pixel;
            if (!camera.Project(glm::dvec3(x), &pixel)) continue;
            const int px = int(pixel.x), py = int(pixel.y);
            if (!mask.Empty() && !InsideMask(mask, px, py, options.mask_threshold)) continue;
            // Bicubic footprint: pixels floor(p - 0.5) - 1 .. + 2.
            const int bx = int(std::floor(pixel.x - 0.5)), by = int(std::floor(pixel.y - 0.5));
            if (!scene.Visible(x, n, photos[p].center)) continue;
            // In the flash's shadow the pixel records only light bounced off the rest of the
            // object: no measurement of the flash's reflection, which is all METHOD §1 models.
            if (!scene.Visible(x, n, photos[p].flash)) {
              ++shadowed_samples;
              continue;
            }
            const uint32_t clipped = SaturatedChannels(photo, bx, by);
            const glm::vec3 radiance =
                float(exposure[p]) *
                glm::max(photo.linear.CubicRgb(pixel.x, pixel.y), glm::vec3(0.0f));
            local.push_back({uint32_t(t), {uint32_t(p), radiance, clipped}});
          }
          std::lock_guard<std::mutex> lock(merge);
          pending.insert(pending.end(), local.begin(), local.end());
        });
    result.shadowed_samples += shadowed_samples;
  }
  progress.Done();

  // Compressed rows, ordered by photo within each texel for determinism.
  std::stable_sort(pending.begin(), pending.end(),
                   [](const PendingSample& a, const PendingSample& b) {
                     return a.texel != b.texel ? a.texel < b.texel : a.obs.photo < b.obs.photo;
                   });
  SampleStack& stack = result.samples;
  stack.offsets.assign(atlas.Count() + 1, 0);
  for (const PendingSample& s : pending) ++stack.offsets[s.texel + 1];
  for (size_t t = 0; t < atlas.Count(); ++t) stack.offsets[t + 1] += stack.offsets[t];
  stack.obs.resize(pending.size());
  for (size_t i = 0; i < pending.size(); ++i) stack.obs[i] = pending[i].obs;
  pending.clear();
  pending.shrink_to_fit();

  result.diffuse_estimate = Image(atlas.resolution, atlas.resolution, 3);
  tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
    const glm::vec3 rho = EstimateDiffuse(atlas.positions[t], atlas.normals[t], stack.Begin(t),
                                          stack.CountAt(t), photos, shoot.flash.intensity);
    const uint32_t texel = atlas.texel_of_index[t];
    result.diffuse_estimate.SetRgb(int(texel % atlas.resolution), int(texel / atlas.resolution),
                                   rho);
  });
  spdlog::info("{} samples from {} photos ({:.1f} per texel)", stack.obs.size(), result.photos_used,
               double(stack.obs.size()) / double(atlas.Count()));
  spdlog::info("{} samples left out: the camera saw them in the flash's shadow",
               result.shadowed_samples);
  return result;
}

SampleStack MicrofacetSamples(const TexelAtlas& atlas, const SampleStack& samples,
                              const std::vector<PhotoGeometry>& photos, double flash_intensity,
                              const Image& diffuse, const std::vector<glm::vec3>* indirect,
                              const std::vector<glm::vec3>* reflected, const Image* specular_f0,
                              const std::vector<glm::vec3>* normals) {
  if (indirect && indirect->size() != samples.obs.size()) {
    Fail("{} interreflection values for {} samples", indirect->size(), samples.obs.size());
  }
  if (reflected && reflected->size() != samples.obs.size()) {
    Fail("{} reflection values for {} samples", reflected->size(), samples.obs.size());
  }
  if (reflected && !specular_f0) Fail("the light seen in reflection needs an F0 map to scale it");
  if (normals && normals->size() != atlas.Count()) {
    Fail("{} shading normals for {} texels", normals->size(), atlas.Count());
  }
  SampleStack out = samples;
  const float e = float(flash_intensity);
  tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % atlas.resolution), y = int(texel / atlas.resolution);
    const glm::vec3 rho = diffuse.Rgb(x, y);
    const glm::vec3 f0 = reflected ? specular_f0->Rgb(x, y) : glm::vec3(0.0f);
    const glm::vec3& n = normals ? (*normals)[t] : atlas.normals[t];
    for (uint64_t k = out.offsets[t]; k < out.offsets[t + 1]; ++k) {
      Observation& o = out.obs[k];
      const SampleGeometry g = ObservationGeometry(atlas.positions[t], n, photos[o.photo]);
      const glm::vec3 irradiance = glm::vec3(e * std::max(g.n_dot_l, 0.0f) / g.r2) +
                                   (indirect ? (*indirect)[k] : glm::vec3(0.0f));
      const glm::vec3 residual = o.radiance - rho / float(kPi) * irradiance -
                                 (reflected ? f0 * (*reflected)[k] : glm::vec3(0.0f));
      o.radiance = 4.0f * residual * g.r2 * std::max(g.n_dot_v, 0.0f) / e;
    }
  });
  return out;
}

}  // namespace relume
