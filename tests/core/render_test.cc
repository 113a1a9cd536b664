// The relighting renderer against closed forms on a large diffuse plane.
#include "relume/render.h"

#include <gtest/gtest.h>

#include <cmath>

#include "quad_mesh.h"
#include "relume/brdf.h"
#include "relume/envmap.h"
#include "relume/error.h"
#include "relume/pixel_filter.h"
#include "relume/separation.h"
#include "wall_bounce.h"

namespace relume {
namespace {

constexpr float kRho = 0.5f;

// A camera 1 m above the origin looking straight down (-Z), 64x64 pixels.
Camera DownCamera() {
  Camera c;
  c.image_name = "view";
  c.intrinsics.width = c.intrinsics.height = 64;
  c.intrinsics.fx = c.intrinsics.fy = 400;
  c.intrinsics.cx = c.intrinsics.cy = 32;
  c.R = glm::dmat3(1.0);
  c.R[1][1] = -1;
  c.R[2][2] = -1;
  c.t = -c.R * glm::dvec3(0, 0, 1);
  return c;
}

// A 2 m x 2 m diffuse plane at z = 0 (and optionally a small occluder above it).
Bundle PlaneBundle(bool occluder, glm::vec3 occluder_center = {}) {
  Bundle b;
  testing::AppendQuad(&b.mesh, testing::SquareCorners(glm::vec3(0.0f), 1.0f), {0.0f, 0.0f},
                      {0.8f, 0.8f});
  if (occluder) {
    testing::AppendQuad(&b.mesh, testing::SquareCorners(occluder_center, 0.02f), {0.85f, 0.85f},
                        {0.95f, 0.95f});
  }
  b.mesh.ComputeNormals();
  b.cameras.cameras = {DownCamera()};
  b.flash.offset_camera = {0.0, -0.06, 0.0};
  b.flash.intensity = 1.5915494309189535;
  b.atlas = RasterizeAtlas(b.mesh, 64);
  const int res = b.atlas.resolution;
  b.maps.diffuse_albedo = Image(res, res, 3, kRho);
  b.maps.specular_f0 = Image(res, res, 3, 0.0f);
  b.maps.ggx_alpha = Image(res, res, 1, 0.3f);
  b.maps.normal = Image(res, res, 3, 0.0f);
  b.maps.fit_error = Image(res, res, 1, 0.0f);
  b.maps.confidence = Image(res, res, 1, 1.0f);
  b.ibr_samples.offsets.assign(b.atlas.Count() + 1, 0);
  return b;
}

RenderOptions Options(RenderMethod method, int env_samples = 16) {
  RenderOptions o;
  o.method = method;
  o.pixel_samples = 1;
  o.environment_samples = env_samples;
  return o;
}

// The camera's own flash, as a light to render with.
Light HeadOnFlash() {
  Light flash;
  flash.name = "flash";
  flash.type = LightType::kFlash;
  return flash;
}

// Where the centre pixel's ray meets the plane z = 0, for the closed form.
glm::dvec3 CentreHit(const Camera& c) {
  const glm::dvec3 d = c.PixelRay({32.5, 32.5});
  const glm::dvec3 o = c.Center();
  return o + d * (-o.z / d.z);
}

double PointLightClosedForm(const glm::dvec3& x, const glm::dvec3& light, double intensity) {
  const glm::dvec3 to = light - x;
  const double r2 = glm::dot(to, to);
  const double cos = to.z / std::sqrt(r2);
  return intensity * cos / r2 * kRho / kPi;
}

// Mean of the central block of pixels (each pixel has its own random stream).
glm::dvec3 CentreMean(const Image& image, int half) {
  glm::dvec3 sum(0.0);
  int n = 0;
  for (int y = 32 - half; y < 32 + half; ++y) {
    for (int x = 32 - half; x < 32 + half; ++x) {
      sum += glm::dvec3(image.Rgb(x, y));
      ++n;
    }
  }
  return sum / double(n);
}

TEST(Render, PointLightOnDiffusePlaneMatchesClosedForm) {
  const Bundle bundle = PlaneBundle(false);
  const Renderer renderer(bundle);
  Light light;
  light.name = "key";
  light.type = LightType::kPoint;
  light.position = {0.3, 0.2, 0.8};
  light.intensity = 3.183098861837907;
  const Camera view = DownCamera();
  const double expected = PointLightClosedForm(CentreHit(view), light.position, light.intensity);
  for (RenderMethod method : {RenderMethod::kFitted, RenderMethod::kIbr}) {
    SCOPED_TRACE(RenderMethodName(method));
    const Image image = renderer.Render(view, light, Options(method));
    ASSERT_EQ(image.width, 64);
    ASSERT_EQ(image.channels, 4);
    const glm::vec3 c = image.Rgb(32, 32);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], expected, 0.01 * expected);
    EXPECT_EQ(image.At(32, 32, 3), 1.0f);
  }
}

TEST(Render, FlashOnDiffusePlaneMatchesClosedForm) {
  const Bundle bundle = PlaneBundle(false);
  const Renderer renderer(bundle);
  const Light flash = HeadOnFlash();
  const Camera view = DownCamera();
  const glm::dvec3 at = view.FlashPosition(bundle.flash.offset_camera);
  EXPECT_NEAR(at.z, 1.0, 1e-12);
  const double expected = PointLightClosedForm(CentreHit(view), at, bundle.flash.intensity);
  const glm::vec3 c = renderer.Render(view, flash, Options(RenderMethod::kFitted)).Rgb(32, 32);
  EXPECT_NEAR(c.y, expected, 0.01 * expected);
}

TEST(Render, OccluderCastsShadow) {
  const glm::dvec3 light_position(0.3, 0.2, 0.8);
  // Half way from the plane's centre to the light, out of the camera's central rays.
  const Bundle bundle = PlaneBundle(true, glm::vec3(light_position * 0.5));
  const Renderer renderer(bundle);
  Light light;
  light.name = "key";
  light.type = LightType::kPoint;
  light.position = light_position;
  light.intensity = 3.0;
  const Camera view = DownCamera();
  for (RenderMethod method : {RenderMethod::kFitted, RenderMethod::kIbr}) {
    SCOPED_TRACE(RenderMethodName(method));
    RenderOptions o = Options(method);
    const Image lit = renderer.Render(view, light, o);
    EXPECT_EQ(lit.Rgb(32, 32), glm::vec3(0.0f));
    // A pixel away from the shadow is lit.
    EXPECT_GT(lit.Rgb(8, 8).x, 0.01f);
    o.shadows = false;
    const double expected = PointLightClosedForm(CentreHit(view), light_position, 3.0);
    EXPECT_NEAR(renderer.Render(view, light, o).Rgb(32, 32).x, expected, 0.01 * expected);
  }
}

TEST(Render, ConstantEnvironmentOnDiffusePlane) {
  const Bundle bundle = PlaneBundle(false);
  const Renderer renderer(bundle);
  const float radiance = 0.7f;
  Light env;
  env.name = "grey";
  env.type = LightType::kEnvironment;
  env.environment = std::make_shared<const EnvironmentMap>(Image(128, 64, 3, radiance));
  const Camera view = DownCamera();
  // Irradiance pi L over the upper hemisphere, times rho / pi.
  const double expected = kRho * radiance;
  const glm::dvec3 fitted =
      CentreMean(renderer.Render(view, env, Options(RenderMethod::kFitted, 256)), 8);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(fitted[k], expected, 0.03 * expected);
  const Image ibr = renderer.Render(view, env, Options(RenderMethod::kIbr));
  const glm::dvec3 ibr_mean = CentreMean(ibr, 4);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ibr_mean[k], expected, 0.05 * expected);
  // Rays that miss see the environment behind the object, with alpha 0.
  Camera away = view;
  away.R = glm::dmat3(1.0);  // looking along +Z, up into the sky
  away.t = -away.R * glm::dvec3(0, 0, 1.0);
  const Image sky = renderer.Render(away, env, Options(RenderMethod::kFitted));
  EXPECT_NEAR(sky.Rgb(32, 32).x, radiance, 1e-4);
  EXPECT_EQ(sky.At(32, 32, 3), 0.0f);
}

// Global illumination against a quadrature: a diffuse wall (x = 0.3, facing -x, 1 m tall)
// stands on the plane beside a point light. One bounce adds, at the plane's centre, the light
// the wall reflects: (rho/pi) \int_wall (rho/pi) E(y) cos_x cos_y / d^2 dA.
TEST(Render, OneBounceMatchesQuadrature) {
  Bundle bundle = PlaneBundle(false);
  const float wall_x = 0.3f;
  testing::AppendQuad(&bundle.mesh,
                      {{{wall_x, -1, 0}, {wall_x, -1, 1}, {wall_x, 1, 1}, {wall_x, 1, 0}}},
                      {0.82f, 0.82f}, {0.98f, 0.98f});
  bundle.mesh.ComputeNormals();
  ASSERT_LT(bundle.mesh.NormalAt(uint32_t(bundle.mesh.faces.size() - 1), 0.3f, 0.3f).x, -0.99f);
  bundle.atlas = RasterizeAtlas(bundle.mesh, 64);
  bundle.ibr_samples.offsets.assign(bundle.atlas.Count() + 1, 0);
  const Renderer renderer(bundle);
  Light light;
  light.name = "key";
  light.type = LightType::kPoint;
  light.position = {-0.3, 0.0, 0.8};
  light.intensity = 3.0;
  const Camera view = DownCamera();
  const glm::dvec3 x0 = CentreHit(view);
  const glm::dvec3 q = light.position;
  const double direct = PointLightClosedForm(x0, q, light.intensity);
  const double expected_indirect =
      kRho / kPi * testing::WallBounceIrradiance(x0, q, light.intensity, wall_x, kRho);
  ASSERT_GT(expected_indirect, 0.1 * direct);  // the wall's light is a sizeable part
  RenderOptions o = Options(RenderMethod::kFitted);
  o.pixel_samples = 64;
  o.bounces = 0;
  const double without = CentreMean(renderer.Render(view, light, o), 4).x;
  EXPECT_NEAR(without, direct, 0.01 * direct);
  o.bounces = 1;
  const double with = CentreMean(renderer.Render(view, light, o), 4).x;
  EXPECT_NEAR(with - without, expected_indirect, 0.08 * expected_indirect);
  // The bounces are the fitted model's beside ibr's direct term too.
  o.method = RenderMethod::kIbr;
  const double ibr = CentreMean(renderer.Render(view, light, o), 4).x;
  EXPECT_NEAR(ibr - without, expected_indirect, 0.08 * expected_indirect);
}

// E = π L F for a uniform emitter; F from a point under the centre of a disk of radius R at
// height h is R²/(R²+h²), and of a square of side a four corner rectangles of a/2 (the
// standard form factor to a parallel rectangle from a point under its corner).
TEST(Render, AreaLightsOnDiffusePlaneMatchClosedForms) {
  const Bundle bundle = PlaneBundle(false);
  const Renderer renderer(bundle);
  const Camera view = DownCamera();
  const glm::dvec3 x = CentreHit(view);
  const double h = 0.5, radiance = 10.0;
  Light light;
  light.name = "box";
  light.type = LightType::kArea;
  light.center = x + glm::dvec3(0, 0, h);
  light.normal = {0, 0, -1};
  light.u_axis = {1, 0, 0};
  light.radiance = radiance;
  auto corner = [&](double a, double b) {
    const double X = a / h, Y = b / h;
    return (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
            Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y))) /
           (2 * kPi);
  };
  for (const AreaShape shape : {AreaShape::kRectangle, AreaShape::kDisk}) {
    light.shape = shape;
    light.size = {0.4, 0.4};
    const double form_factor =
        shape == AreaShape::kDisk ? 0.04 / (0.04 + h * h) : 4 * corner(0.2, 0.2);
    const double expected = kPi * radiance * form_factor * kRho / kPi;
    for (RenderMethod method : {RenderMethod::kFitted, RenderMethod::kIbr}) {
      SCOPED_TRACE(std::string(RenderMethodName(method)) +
                   (shape == AreaShape::kDisk ? " disk" : " rectangle"));
      RenderOptions o = Options(method);
      o.irradiance_samples = 4096;
      o.bounces = 0;
      const glm::dvec3 c = CentreMean(renderer.Render(view, light, o), 2);
      EXPECT_NEAR(c.y, expected, 0.01 * expected);
    }
  }
}

// A polished plane (no diffuse) with maps F0 = `map_f0`, photographed by two flash photos
// only 15 degrees either side of the normal, whose microfacet samples are exact for
// F0 = `photo_f0`: M_i = photo_f0 D(h_i). With a `refined_normal` other than the plane's, the
// normal map holds it and the samples are exact about it.
Bundle PolishedPlaneSeenAt15Degrees(float map_f0, float photo_f0, float alpha,
                                    glm::vec3 refined_normal = {0.0f, 0.0f, 1.0f}) {
  Bundle bundle = PlaneBundle(false);
  const int res = bundle.atlas.resolution;
  bundle.maps.diffuse_albedo = Image(res, res, 3, 0.0f);
  bundle.maps.specular_f0 = Image(res, res, 3, map_f0);
  bundle.maps.ggx_alpha = Image(res, res, 1, alpha);
  for (int y = 0; y < res; ++y) {
    for (int x = 0; x < res; ++x) {
      for (int c = 0; c < 3; ++c) bundle.maps.normal.At(x, y, c) = refined_normal[c];
    }
  }
  auto looking_at_origin = [](const glm::dvec3& centre) {
    Camera c = DownCamera();
    const glm::dvec3 z = glm::normalize(-centre);
    const glm::dvec3 x = glm::normalize(glm::cross(glm::dvec3(0, 1, 0), z));
    c.R = glm::transpose(glm::dmat3(x, glm::cross(z, x), z));
    c.t = -c.R * centre;
    return c;
  };
  const double tilt = glm::radians(15.0);
  bundle.cameras.cameras = {looking_at_origin({std::sin(tilt), 0, std::cos(tilt)}),
                            looking_at_origin({-std::sin(tilt), 0, std::cos(tilt)})};
  const std::vector<PhotoGeometry> photos = PhotoGeometries(bundle.cameras, bundle.flash);
  bundle.ibr_samples.obs.clear();
  bundle.ibr_samples.offsets = {0};
  for (size_t t = 0; t < bundle.atlas.Count(); ++t) {
    for (uint32_t i = 0; i < photos.size(); ++i) {
      const glm::vec3 h = HalfwayVector(bundle.atlas.positions[t], photos[i]);
      bundle.ibr_samples.obs.push_back(
          {i, glm::vec3(photo_f0 * GgxD(glm::dot(refined_normal, h), alpha))});
    }
    bundle.ibr_samples.offsets.push_back(bundle.ibr_samples.obs.size());
  }
  return bundle;
}

// The centre pixel of DownCamera under its own flash, for a specular-only lobe about normal n
// whose photos' reflectance is f0: I cos / r^2 f0 D(h) / (4 n.l n.v).
double FlashLobeClosedForm(const Bundle& bundle, const glm::dvec3& n, double f0, double alpha) {
  const Camera view = DownCamera();
  const glm::dvec3 x = CentreHit(view);
  const glm::dvec3 q = view.FlashPosition(bundle.flash.offset_camera);
  const glm::dvec3 l = glm::normalize(q - x), v = glm::normalize(view.Center() - x);
  const double n_dot_l = glm::dot(n, l), n_dot_v = glm::dot(n, v);
  return bundle.flash.intensity * n_dot_l / glm::dot(q - x, q - x) * f0 *
         GgxD(glm::dot(n, glm::normalize(l + v)), alpha) / (4.0 * n_dot_l * n_dot_v);
}

// A polished plane (F0 0.5, alpha 0.1, no diffuse term) photographed only from 15 degrees either
// side of the view that renders it: every photo sample sits on the lobe's shoulder (with the
// flash beside the lens the halfway vector is the view's, and D there is a fiftieth of the
// peak). Carried along the fitted lobe, the blend finds the peak under the
// head-on flash; blended as they are (METHOD §4 as written), the samples cannot exceed their
// own values. Clipped, they still find it.
TEST(Render, IbrCarriesThePhotosSamplesAlongTheLobeToThePeak) {
  constexpr float kF0 = 0.5f, kAlpha = 0.1f;
  Bundle bundle = PolishedPlaneSeenAt15Degrees(kF0, kF0, kAlpha);
  const Renderer renderer(bundle);
  const Light flash = HeadOnFlash();
  const Camera view = DownCamera();
  const double expected = FlashLobeClosedForm(bundle, {0, 0, 1}, kF0, kAlpha);
  RenderOptions o = Options(RenderMethod::kIbr);
  o.bounces = 0;
  const float carried = renderer.Render(view, flash, o).Rgb(32, 32).y;
  EXPECT_NEAR(carried, expected, 0.03 * expected);
  o.ibr_lobe_transport = false;
  const float as_photographed = renderer.Render(view, flash, o).Rgb(32, 32).y;
  EXPECT_LT(as_photographed, 0.2 * expected);

  // The photos clipped at half the true value: a clipped sample is a lower bound, and where the
  // fitted lobe says more, the lobe's value is carried instead.
  for (Observation& sample : bundle.ibr_samples.obs) {
    sample.radiance *= 0.5f;
    sample.saturated = kAllChannelsClipped;
  }
  o.ibr_lobe_transport = true;
  const float clipped = Renderer(bundle).Render(view, flash, o).Rgb(32, 32).y;
  EXPECT_NEAR(clipped, expected, 0.03 * expected);
}

// Where the fit refined the normals, its lobe lies about them, and so does the photos'
// reflectance carried along it: a plane whose map tilts the normal 4 degrees, its photo
// samples exact about that normal, renders under the head-on flash as the tilted lobe says.
// About the plane's own normal the same samples would be carried to the wrong peak.
TEST(Render, IbrCarriesThePhotosSamplesAboutTheRefinedNormal) {
  constexpr float kF0 = 0.5f, kAlpha = 0.1f;
  const float tilt = glm::radians(4.0f);
  const glm::vec3 n(std::sin(tilt), 0.0f, std::cos(tilt));
  Bundle bundle = PolishedPlaneSeenAt15Degrees(kF0, kF0, kAlpha, n);
  const Light flash = HeadOnFlash();
  const Camera view = DownCamera();
  const double expected = FlashLobeClosedForm(bundle, glm::dvec3(n), kF0, kAlpha);
  RenderOptions o = Options(RenderMethod::kIbr);
  o.bounces = 0;
  const float carried = Renderer(bundle).Render(view, flash, o).Rgb(32, 32).y;
  EXPECT_NEAR(carried, expected, 0.03 * expected);

  bundle.maps.normal = Image(bundle.atlas.resolution, bundle.atlas.resolution, 3, 0.0f);
  const float about_the_mesh = Renderer(bundle).Render(view, flash, o).Rgb(32, 32).y;
  EXPECT_GT(std::abs(about_the_mesh - expected), 0.2 * expected);
}

// Under an environment the photos' reflectance scales the whole fitted lobe: a bright cap
// around the mirror direction, which neither photo's reflected direction (30 degrees off)
// reaches, against a quadrature of the lobe over the cap with the photos' F0.
TEST(Render, IbrLightsTheFittedLobeWithThePhotosReflectanceUnderAnEnvironment) {
  constexpr float kMapF0 = 0.5f, kPhotoF0 = 0.6f, kAlpha = 0.1f, kRadiance = 2.0f;
  const Bundle bundle = PolishedPlaneSeenAt15Degrees(kMapF0, kPhotoF0, kAlpha);
  const double cap = glm::radians(15.0);
  Image sky(512, 256, 3, 0.0f);
  for (int y = 0; y < sky.height; ++y) {
    for (int x = 0; x < sky.width; ++x) {
      const glm::vec3 d = EnvironmentMap::UvToDirection(
          {(float(x) + 0.5f) / float(sky.width), (float(y) + 0.5f) / float(sky.height)});
      if (d.z > std::cos(cap)) {
        for (int c = 0; c < 3; ++c) sky.At(x, y, c) = kRadiance;
      }
    }
  }
  Light env;
  env.name = "cap";
  env.type = LightType::kEnvironment;
  env.environment = std::make_shared<const EnvironmentMap>(std::move(sky));
  RenderOptions o = Options(RenderMethod::kIbr, 256);
  o.bounces = 0;
  // Seen straight down (v = n = +Z): the lobe reflected over the cap, h halfway to l.
  const BrdfTerms terms = o.terms;
  double integral = 0;
  constexpr int kSteps = 2000;
  for (int k = 0; k < kSteps; ++k) {
    const double theta = (k + 0.5) / kSteps * cap;
    integral +=
        SpecularLobe(float(std::cos(theta)), 1.0f, float(std::cos(theta / 2)), kAlpha, terms) *
        std::cos(theta) * std::sin(theta) * (cap / kSteps);
  }
  const double expected = kPhotoF0 * kRadiance * 2 * kPi * integral;
  ASSERT_GT(expected, 0.2 * kPhotoF0 * kRadiance);  // most of the lobe is on the cap
  const Renderer renderer(bundle);
  const glm::dvec3 carried = CentreMean(renderer.Render(DownCamera(), env, o), 8);
  EXPECT_NEAR(carried.y, expected, 0.03 * expected);
  o.ibr_lobe_transport = false;  // METHOD §5: reflected about the photos' halfway vectors
  const glm::dvec3 reflected = CentreMean(renderer.Render(DownCamera(), env, o), 8);
  EXPECT_LT(reflected.y, 0.2 * expected);
}

// A straight edge's coverage: a pixel's alpha is the share of its filter's window on the object
// side, the window's CDF at the edge's offset from the pixel centre (0 and 1 beyond the radius).
// A 2 m diffuse square ending at x = 0.3 / 400 m: seen by DownCamera (fx 400, 1 m away), its
// edge is the image column 32.3, and a sample position covers it below that.
Bundle EdgeBundle() {
  Bundle bundle;
  testing::AppendQuad(&bundle.mesh,
                      testing::SquareCorners(glm::vec3(0.3f / 400.0f - 1.0f, 0.0f, 0.0f), 1.0f),
                      {0.0f, 0.0f}, {0.8f, 0.8f});
  const Bundle plane = PlaneBundle(false);
  bundle.mesh.ComputeNormals();
  bundle.cameras = plane.cameras;
  bundle.flash = plane.flash;
  bundle.atlas = RasterizeAtlas(bundle.mesh, 64);
  bundle.maps = plane.maps;
  bundle.ibr_samples.offsets.assign(bundle.atlas.Count() + 1, 0);
  return bundle;
}

Light OverheadPoint() {
  Light point;
  point.type = LightType::kPoint;
  point.position = {0.0, 0.0, 2.0};
  point.intensity = 1.0;
  return point;
}

constexpr double kEdgeColumn = 32.3;

TEST(Render, AnEdgesAlphaRampFollowsThePixelFilter) {
  const Bundle bundle = EdgeBundle();
  const Renderer renderer(bundle);
  RenderOptions o = Options(RenderMethod::kFitted);
  o.pixel_samples = 256;
  o.bounces = 0;
  const Image image = renderer.Render(DownCamera(), OverheadPoint(), o);
  const PixelFilter filter(o.pixel_filter_radius);
  for (int x = 29; x <= 35; ++x) {
    double alpha = 0.0;
    for (int y = 8; y < 56; ++y) alpha += image.At(x, y, 3) / 48.0;
    EXPECT_NEAR(alpha, filter.Cdf(kEdgeColumn - (x + 0.5)), 0.01) << "column " << x;
  }
}

TEST(Render, PixelsTheSilhouetteCrossesTakeMoreRays) {
  // How much of a pixel the object covers, which against a bright background is most of the
  // pixel's value: 16 rays leave it noisy from pixel to pixel, the edge's 256 much less so.
  const Bundle bundle = EdgeBundle();
  const Renderer renderer(bundle);
  RenderOptions o = Options(RenderMethod::kFitted);
  o.pixel_samples = 16;
  o.bounces = 0;
  const PixelFilter filter(o.pixel_filter_radius);
  auto alpha_rms = [&](int edge_samples, RenderStats* stats) {
    o.edge_samples = edge_samples;
    const Image image = renderer.Render(DownCamera(), OverheadPoint(), o, stats);
    double squared = 0;
    int n = 0;
    for (int x = 31; x <= 33; ++x) {
      const double expected = filter.Cdf(kEdgeColumn - (x + 0.5));
      for (int y = 0; y < 64; ++y, ++n) squared += std::pow(image.At(x, y, 3) - expected, 2);
    }
    return std::sqrt(squared / n);
  };
  RenderStats plain, refined;
  const double without = alpha_rms(0, &plain), with = alpha_rms(256, &refined);
  EXPECT_LT(with, 0.5 * without) << "16 rays " << without << ", 256 at the edge " << with;
  EXPECT_LT(with, 0.01);
  // Only pixels the edge crosses took the extra rays: all of column 32, few of its neighbours
  // (whose filter reaches little across the edge).
  EXPECT_EQ(plain.camera_rays, 64u * 64u * 16u);
  EXPECT_GE(refined.camera_rays, plain.camera_rays + 64u * 256u);
  EXPECT_LE(refined.camera_rays, plain.camera_rays + 3u * 64u * 256u);
}

TEST(Render, RejectsBadOptions) {
  const Bundle bundle = PlaneBundle(false);
  const Renderer renderer(bundle);
  Light env;
  env.name = "unloaded";
  env.type = LightType::kEnvironment;
  EXPECT_THROW(renderer.Render(DownCamera(), env, Options(RenderMethod::kFitted)), Error);
  RenderOptions o = Options(RenderMethod::kFitted);
  o.pixel_samples = 0;
  Light point;
  point.type = LightType::kPoint;
  EXPECT_THROW(renderer.Render(DownCamera(), point, o), Error);
  o = Options(RenderMethod::kFitted);
  o.bounces = -1;
  EXPECT_THROW(renderer.Render(DownCamera(), point, o), Error);
  o = Options(RenderMethod::kFitted);
  o.pixel_filter_radius = 0.0f;
  EXPECT_THROW(renderer.Render(DownCamera(), point, o), Error);
  o = Options(RenderMethod::kFitted);
  o.edge_samples = -1;
  EXPECT_THROW(renderer.Render(DownCamera(), point, o), Error);
  EXPECT_THROW(ParseRenderMethod("raytrace"), Error);
  EXPECT_EQ(ParseRenderMethod("ibr"), RenderMethod::kIbr);
}

}  // namespace
}  // namespace relume
