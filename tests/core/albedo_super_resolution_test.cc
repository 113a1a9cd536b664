// The albedo fitted to all the samples at once: photos rendered of a square with an edge between
// two paints (each pixel the mean of the surface over its area), sampled as the separate stage
// samples them and fitted texel by texel, give back a sharper edge through every photo's own
// footprint, and leave flat paint as the fit had it.
#include "relume/albedo_super_resolution.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fitting_synthetic.h"
#include "quad_mesh.h"
#include "relume/error.h"

namespace relume {
namespace {

constexpr int kRes = 64;
constexpr float kHalf = 0.01f;    // a 2 cm square: texels of 0.31 mm
constexpr float kEdge = 0.0007f;  // the paints meet at x = 0.7 mm, off the texel grid
constexpr int kImage = 96;        // photos of 96 x 96 pixels ...
constexpr double kFocal = 850.0;  // ... whose pixel spans 1.5 texels at 0.4 m
const glm::vec3 kDark(0.1f, 0.2f, 0.1f), kLight(0.7f, 0.5f, 0.3f);

glm::vec3 Paint(const glm::vec3& x) { return x.x < kEdge ? kDark : kLight; }

// A shoot of the square: cameras 0 to 45 degrees off its normal, 0.35 to 0.45 m away, the flash
// at the lens; each photo the diffuse radiance averaged over its pixels (5 x 5 rays), the
// texels' samples read from them by Catmull-Rom at their projection, as the separate stage does.
struct SquareShoot {
  TexelAtlas atlas;
  CameraSet cameras;
  std::vector<PhotoGeometry> photos;
  SampleStack samples;
};

SquareShoot MakeShoot(int photo_count) {
  SquareShoot shoot;
  shoot.atlas = RasterizeAtlas(testing::SquareMesh({0, 0, 0}, kHalf, {0, 0}, {1, 1}), kRes);
  Intrinsics k;
  k.width = k.height = kImage;
  k.fx = k.fy = kFocal;
  k.cx = k.cy = kImage / 2.0;
  std::vector<Image> images;
  for (int i = 0; i < photo_count; ++i) {
    const double theta = glm::radians(45.0 * (i + 0.5) / photo_count), phi = 2.39996323 * i;
    const double distance = 0.35 + 0.05 * (i % 3);
    const glm::dvec3 center =
        distance * glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
    const Camera camera = LookAt(center, glm::dvec3(0.0), glm::dvec3(0, 1, 0), k);
    Image image(kImage, kImage, 3, 0.0f);
    for (int y = 0; y < kImage; ++y) {
      for (int x = 0; x < kImage; ++x) {
        glm::vec3 sum(0.0f);
        for (int s = 0; s < 25; ++s) {
          const int column = s % 5, row = s / 5;
          const glm::dvec2 pixel(x + (column + 0.5) / 5.0, y + (row + 0.5) / 5.0);
          const glm::dvec3 ray = camera.PixelRay(pixel);
          const glm::vec3 hit(center - center.z / ray.z * ray);
          if (std::abs(hit.x) > kHalf || std::abs(hit.y) > kHalf) continue;
          const glm::vec3 to_flash = glm::vec3(center) - hit;
          const float r2 = glm::dot(to_flash, to_flash);
          const float n_dot_l = to_flash.z / std::sqrt(r2);
          sum += float(testing_fit::kFlash) * n_dot_l / r2 * Paint(hit) / float(kPi);
        }
        image.SetRgb(x, y, sum / 25.0f);
      }
    }
    shoot.cameras.cameras.push_back(camera);
    shoot.photos.push_back({glm::vec3(center), glm::vec3(center)});
    images.push_back(std::move(image));
  }
  shoot.samples.offsets.push_back(0);
  for (size_t t = 0; t < shoot.atlas.Count(); ++t) {
    for (int p = 0; p < photo_count; ++p) {
      glm::dvec2 pixel;
      if (shoot.atlas.inside[t] &&
          shoot.cameras.cameras[size_t(p)].Project(glm::dvec3(shoot.atlas.positions[t]), &pixel)) {
        shoot.samples.obs.push_back(
            {uint32_t(p), images[size_t(p)].CubicRgb(pixel.x, pixel.y), 0u});
      }
    }
    shoot.samples.offsets.push_back(shoot.samples.obs.size());
  }
  return shoot;
}

TEST(AlbedoSuperResolution, SharpensAnEdgeEveryPhotoBlurredAndKeepsFlatPaint) {
  const SquareShoot shoot = MakeShoot(12);
  FitOptions fit_options;
  const MaterialMaps maps =
      FitMaterials(shoot.atlas, shoot.samples, shoot.photos, testing_fit::kFlash,
                   Image(kRes, kRes, 3, 0.3f), fit_options, nullptr);
  AlbedoSuperResolutionOptions options;
  options.sigma_pixels = 0.5f;  // the pixel's box and the Catmull-Rom lookup
  Image sharp = maps.diffuse_albedo;
  SuperResolveAlbedo(shoot.atlas, shoot.samples, shoot.cameras, shoot.photos, testing_fit::kFlash,
                     maps, fit_options, nullptr, nullptr, options, &sharp);
  const float spacing = TexelSpacing(shoot.atlas);
  double fitted_error = 0.0, sharp_error = 0.0;
  int flat = 0;
  for (size_t t = 0; t < shoot.atlas.Count(); ++t) {
    const uint32_t texel = shoot.atlas.texel_of_index[t];
    const int x = int(texel % kRes), y = int(texel / kRes);
    if (x < 8 || x >= kRes - 8 || y < 8 || y >= kRes - 8) continue;  // the square's own edge
    const glm::vec3 position = shoot.atlas.positions[t];
    const float from_edge = std::abs(position.x - kEdge) / spacing;
    if (from_edge > 6.0f) {
      ++flat;
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(sharp.At(x, y, c), maps.diffuse_albedo.At(x, y, c), 0.005f) << x << " " << y;
      }
    } else if (from_edge < 3.0f) {
      const glm::vec3 truth = Paint(position);
      for (int c = 0; c < 3; ++c) {
        fitted_error += std::pow(maps.diffuse_albedo.At(x, y, c) - truth[c], 2);
        sharp_error += std::pow(sharp.At(x, y, c) - truth[c], 2);
      }
    }
  }
  EXPECT_GT(flat, 1000);
  ASSERT_GT(fitted_error, 0.0);
  // 0.64 of the error is left at the edge (the bounds keep it from overshooting further).
  EXPECT_LT(sharp_error, 0.8 * fitted_error) << sharp_error / fitted_error;
}

TEST(AlbedoSuperResolution, RefusesBadOptions) {
  AlbedoSuperResolutionOptions options;
  options.sigma_pixels = 0.0f;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.iterations = 0;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.reach_texels = 20.0f;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  EXPECT_NO_THROW(options.Check());
}

}  // namespace
}  // namespace relume
