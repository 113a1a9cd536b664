// Per-texel fitting on synthetic observations generated with the exact model the fit assumes:
//   I = E (n.l)/r^2 [rho/pi + F0 D G / (4 (n.l)(n.v))], D = GGX, G = Smith G1(l) G1(v).
#include "relume/fitting_priors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "relume/brdf.h"
#include "relume/error.h"

namespace relume {
namespace {

constexpr double kFlash = 1.5915494309189535;  // the datasets' calibrated intensity

struct Synthetic {
  glm::vec3 x{0.0f};
  glm::vec3 n{0.0f, 0.0f, 1.0f};
  std::vector<PhotoGeometry> photos;
  std::vector<Observation> obs;
};

glm::vec3 ModelRadiance(const glm::vec3& x, const glm::vec3& n, const PhotoGeometry& photo,
                        const Material& m) {
  const glm::vec3 to_flash = photo.flash - x;
  const float r2 = glm::dot(to_flash, to_flash);
  const glm::vec3 l = to_flash / std::sqrt(r2);
  const glm::vec3 v = glm::normalize(photo.center - x);
  const glm::vec3 h = glm::normalize(l + v);
  const float nl = glm::dot(n, l), nv = glm::dot(n, v), nh = glm::dot(n, h);
  const float lobe =
      GgxD(nh, m.alpha) * GgxSmithG1(nl, m.alpha) * GgxSmithG1(nv, m.alpha) / (4.0f * nl * nv);
  return float(kFlash) * nl / r2 * (m.diffuse_albedo / float(kPi) + m.specular_f0 * lobe);
}

// Photos on a tilted spiral around the normal (0.5 .. 0.8 m away, `min_degrees` to
// `max_degrees` off), with the flash 6 cm "above" each lens, as a photographer walking around
// the object would take.
Synthetic MakeTexel(const Material& m, int count, glm::vec3 normal = {0, 0, 1},
                    float min_degrees = 0.0f, float max_degrees = 70.0f) {
  Synthetic s;
  s.x = glm::vec3(0.01f, -0.02f, 0.03f);
  s.n = glm::normalize(normal);
  glm::vec3 t, b;
  OrthonormalBasis(s.n, &t, &b);
  for (int i = 0; i < count; ++i) {
    const float theta =
        glm::radians(min_degrees + (max_degrees - min_degrees) * (float(i) + 0.5f) / float(count));
    const float phi = 2.39996323f * float(i);  // golden angle
    const float dist = 0.5f + 0.3f * float((i * 7) % count) / float(count);
    const glm::vec3 dir =
        std::sin(theta) * (std::cos(phi) * t + std::sin(phi) * b) + std::cos(theta) * s.n;
    PhotoGeometry photo;
    photo.center = s.x + dist * dir;
    // "Up" in the camera frame: perpendicular to the view direction.
    glm::vec3 up = glm::cross(dir, glm::cross(glm::vec3(0.3f, 0.4f, 0.866f), dir));
    if (glm::length(up) < 1e-3f) up = t;
    photo.flash = photo.center + 0.06f * glm::normalize(up);
    s.photos.push_back(photo);
    s.obs.push_back({uint32_t(i), ModelRadiance(s.x, s.n, photo, m)});
  }
  return s;
}

// Deterministic relative noise of +-amplitude on every reading (a render's, a JPEG's).
void AddNoise(Synthetic* s, float amplitude) {
  for (size_t i = 0; i < s->obs.size(); ++i) {
    const float u = float((i * 2654435761u) % 1000u) / 1000.0f - 0.5f;
    s->obs[i].radiance *= 1.0f + 2.0f * amplitude * u;
  }
}

// Degrees between the normal and the halfway vector of observation `o`'s flash and camera.
float HalfwayAngle(const Synthetic& s, const Observation& o) {
  const PhotoGeometry& p = s.photos[o.photo];
  const glm::vec3 h =
      glm::normalize(glm::normalize(p.flash - s.x) + glm::normalize(p.center - s.x));
  return glm::degrees(std::acos(std::min(1.0f, glm::dot(h, s.n))));
}

void ExpectRecovered(const Material& truth, const TexelFit& fit, double rho_tol = 0.02) {
  const Material& m = fit.material;
  for (int c = 0; c < 3; ++c) {
    if (truth.diffuse_albedo[c] > 0) {
      EXPECT_NEAR(m.diffuse_albedo[c], truth.diffuse_albedo[c], rho_tol * truth.diffuse_albedo[c])
          << "rho_d[" << c << "]";
    } else {
      EXPECT_NEAR(m.diffuse_albedo[c], 0.0f, 0.005f) << "rho_d[" << c << "]";
    }
    EXPECT_NEAR(m.specular_f0[c], truth.specular_f0[c], 0.10 * truth.specular_f0[c])
        << "F0[" << c << "]";
  }
  EXPECT_NEAR(m.alpha, truth.alpha, 0.10 * truth.alpha) << "alpha";
  EXPECT_GT(fit.confidence, 0.9f);
  EXPECT_LT(fit.rms_error, 0.02f);
}

TexelFit Fit(const Synthetic& s, const glm::vec3& diffuse_estimate,
             const FitOptions& options = FitOptions()) {
  return FitTexel(s.x, s.n, s.obs.data(), s.obs.size(), s.photos, kFlash, diffuse_estimate,
                  options);
}

class DielectricFit : public ::testing::TestWithParam<float> {};

TEST_P(DielectricFit, RecoversParameters) {
  Material truth;
  truth.diffuse_albedo = {0.6f, 0.35f, 0.15f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = GetParam();
  const Synthetic s = MakeTexel(truth, 64);
  // The separate stage's estimate is biased by the specular tail: start 15 % off.
  const TexelFit fit = Fit(s, truth.diffuse_albedo * 1.15f);
  EXPECT_EQ(fit.samples, 64);
  ExpectRecovered(truth, fit);
}

INSTANTIATE_TEST_SUITE_P(Alphas, DielectricFit, ::testing::Values(0.1f, 0.3f));

TEST(FitTexel, RecoversMetal) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.0f);
  truth.specular_f0 = {0.9f, 0.6f, 0.3f};
  truth.alpha = 0.2f;
  const Synthetic s = MakeTexel(truth, 64, glm::vec3(0.2f, -0.1f, 1.0f));
  const TexelFit fit = Fit(s, glm::vec3(0.03f));
  ExpectRecovered(truth, fit);
}

// The camera clips at `top`: every reading is at most that, and a clipped channel is only a
// lower bound.
Synthetic Clip(Synthetic s, float top = 1.0f) {
  for (Observation& o : s.obs) {
    for (int c = 0; c < 3; ++c) {
      if (o.radiance[c] >= top) {
        o.radiance[c] = top;
        o.saturated |= 1u << c;
      }
    }
  }
  return s;
}

// Polished metal under a flash: the highlight clips in every photo near the normal, so only
// the lobe's tails are measured, where D ~ alpha^2 / sin^4 fixes F0 alpha^2 alone. The
// dielectric prior then picks a dim, wide lobe; the metal hypothesis keeps the hue the data
// show and the reflectance of a metal, and with it alpha.
TEST(FitTexel, ClippedMetalTakesTheMetalHypothesis) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.0f);
  truth.specular_f0 = {0.92f, 0.72f, 0.5f};
  truth.alpha = 0.12f;
  const Synthetic s = Clip(MakeTexel(truth, 64));
  int clipped = 0;
  for (const Observation& o : s.obs) clipped += int(o.saturated != 0);
  ASSERT_GE(clipped, 3);
  const TexelFit metal = Fit(s, glm::vec3(0.0f));
  FitOptions dielectric_only;
  dielectric_only.metal_hypothesis = false;
  const TexelFit dielectric = Fit(s, glm::vec3(0.0f), dielectric_only);
  auto f0_error = [&](const TexelFit& fit) {
    return glm::length(fit.material.specular_f0 - truth.specular_f0) /
           glm::length(truth.specular_f0);
  };
  EXPECT_LT(f0_error(metal), 0.08f);
  EXPECT_GT(f0_error(dielectric), 2 * f0_error(metal));
  EXPECT_NEAR(metal.material.alpha, truth.alpha, 0.1f * truth.alpha);
  EXPECT_LT(glm::length(metal.material.diffuse_albedo), 0.01f);
  // The hue comes from the data, not from the prior.
  EXPECT_NEAR(metal.material.specular_f0.z / metal.material.specular_f0.x,
              truth.specular_f0.z / truth.specular_f0.x, 0.03f);
}

// Polished copper (the torus_metal shoot's): only a photo straight on saw the peak, and it
// clipped. The tail the others saw is dim (1e-3 .. 0.1 here) but measured to a few per cent,
// and its shape, D ~ alpha^2 / (alpha^2 + tan^2)^2, still tells a narrow bright lobe from a
// wide dim one with the same F0 alpha^2. That takes a noise floor near the dark samples' own
// noise: at 0.005 (five times a JPEG's steps there) every tail sample sits inside the floor,
// the priors decide, and the copper comes out a dim dielectric (F0 0.15, alpha 0.13).
TEST(FitTexel, PolishedMetalIsReadFromTheShapeOfItsDimTail) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.0f);
  truth.specular_f0 = {0.95f, 0.64f, 0.54f};
  truth.alpha = 0.046f;
  Synthetic photographed = MakeTexel(truth, 64);
  AddNoise(&photographed, 0.02f);
  // Keep the photos whose halfway vector is 16 degrees or more off the normal, and the one
  // nearest the peak.
  Synthetic s = Clip(photographed);
  auto theta_h = [&](const Observation& o) { return HalfwayAngle(s, o); };
  const auto nearest = std::min_element(
      s.obs.begin(), s.obs.end(),
      [&](const Observation& a, const Observation& b) { return theta_h(a) < theta_h(b); });
  const Observation peak = *nearest;
  std::erase_if(s.obs, [&](const Observation& o) { return theta_h(o) < 16.0f; });
  s.obs.push_back(peak);
  int clipped = 0, dim = 0;
  for (const Observation& o : s.obs) {
    clipped += int(o.saturated != 0);
    dim += int(o.radiance.x < 0.1f);
  }
  ASSERT_GE(clipped, 1);
  ASSERT_GE(dim, 20);
  ASSERT_LT(theta_h(peak), 3.0f);
  const TexelFit fit = Fit(s, glm::vec3(0.0f));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(fit.material.specular_f0[c], truth.specular_f0[c], 0.05f * truth.specular_f0[c]);
  }
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.05f * truth.alpha);
  EXPECT_LT(glm::length(fit.material.diffuse_albedo), 0.01f);
  // With the grazing views weighted down as they were (n.v)^3, the floor alone decides.
  FitOptions wide_floor;
  wide_floor.view_weight_exponent = 3.0f;
  wide_floor.grazing_diffuse_noise = 0.0f;
  wide_floor.noise_floor = 0.005f;
  EXPECT_LT(Fit(s, glm::vec3(0.0f), wide_floor).material.specular_f0.x, 0.5f);
}

// Copper on a torus's underside: no photo came within 45 degrees of its peak, so what tells
// it from a dim dielectric of the same tail is how the tail rises towards grazing (D G/(n.v)
// of a narrow bright lobe against a wide dim one over a dark diffuse). Weighting each residual
// by (n.v)^3, the grazing views counted a hundredth as much and the priors picked the paint.
TEST(FitTexel, MetalSeenOnlyFarFromItsPeakIsReadFromItsGrazingViews) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.0f);
  truth.specular_f0 = {0.95f, 0.64f, 0.54f};
  truth.alpha = 0.12f;
  Synthetic s = MakeTexel(truth, 24, {0, 0, 1}, 45.0f, 82.0f);
  AddNoise(&s, 0.02f);
  for (const Observation& o : s.obs) ASSERT_GT(HalfwayAngle(s, o), 40.0f);
  const TexelFit fit = Fit(s, glm::vec3(0.01f));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(fit.material.specular_f0[c], truth.specular_f0[c], 0.15f * truth.specular_f0[c]);
  }
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.15f * truth.alpha);
  FitOptions steep;  // the weighting before
  steep.view_weight_exponent = 3.0f;
  steep.grazing_diffuse_noise = 0.0f;
  const TexelFit steep_fit = Fit(s, glm::vec3(0.01f), steep);
  EXPECT_LT(steep_fit.material.specular_f0.x, 0.5f);
}

// A rough blue glaze photographed with the highlight over-exposed: near the peak its blue
// channel clips, its red (little diffuse, the same white highlight) does not. Those red
// readings still measure the lobe; were every channel of a clipped sample only a bound, the
// peak would say little and alpha would come out a fifth too narrow (0.31 here).
TEST(FitTexel, AChannelThatDidNotClipStillMeasures) {
  Material truth;
  truth.diffuse_albedo = {0.08f, 0.3f, 0.6f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.4f;
  Synthetic photographed = MakeTexel(truth, 64);
  // Noise, so that the data do not pin alpha without the peak.
  AddNoise(&photographed, 0.04f);
  float peak_blue = 0;
  for (const Observation& o : photographed.obs) peak_blue = std::max(peak_blue, o.radiance.z);
  const Synthetic s = Clip(photographed, 0.4f * peak_blue);
  int blue_only = 0;
  for (const Observation& o : s.obs) blue_only += int(o.saturated == 4u);
  ASSERT_GE(blue_only, 3);
  const TexelFit fit = Fit(s, truth.diffuse_albedo);
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.1f * truth.alpha);
  EXPECT_NEAR(fit.material.specular_f0.x, truth.specular_f0.x, 0.01f);
}

// Paint beside a darker paint: where a photo grazes the surface its pixel spans the texel and
// the edge beyond it, and reads darker. Those views are the diffuse term's least reliable,
// and their noise grows with the diffuse radiance they carry (`grazing_diffuse_noise`).
TEST(FitTexel, GrazingViewsAcrossAnEdgeDoNotDarkenTheAlbedo) {
  Material truth;
  truth.diffuse_albedo = {0.5f, 0.3f, 0.15f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.3f;
  Synthetic s = MakeTexel(truth, 48, {0, 0, 1}, 0.0f, 84.0f);
  // The further the view grazes, the more of the darker paint its pixel takes in.
  int blurred = 0;
  for (Observation& o : s.obs) {
    const float n_dot_v = glm::dot(s.n, glm::normalize(s.photos[o.photo].center - s.x));
    o.radiance *= 1.0f - 0.4f * (1.0f - n_dot_v) * (1.0f - n_dot_v);
    blurred += int(n_dot_v < 0.4f);
  }
  ASSERT_GE(blurred, 6);
  auto albedo_error = [&](const TexelFit& fit) {
    return glm::length(fit.material.diffuse_albedo - truth.diffuse_albedo) /
           glm::length(truth.diffuse_albedo);
  };
  const float with_term = albedo_error(Fit(s, truth.diffuse_albedo));
  FitOptions without;
  without.grazing_diffuse_noise = 0.0f;
  const float without_term = albedo_error(Fit(s, truth.diffuse_albedo, without));
  EXPECT_LT(with_term, 0.04f);
  EXPECT_GT(without_term, 2.0f * with_term);
}

// A black glossy dielectric has little diffuse too, but its unclipped highlight pins F0 near
// 0.04: the metal hypothesis must not win there.
TEST(FitTexel, DarkDielectricStaysDielectric) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.02f);
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.1f;
  const Synthetic s = Clip(MakeTexel(truth, 64));
  const TexelFit fit = Fit(s, truth.diffuse_albedo);
  EXPECT_NEAR(fit.material.specular_f0.x, 0.04f, 0.006f);
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.1f * truth.alpha);
}

TEST(FitTexel, TiltedNormalDielectric) {
  Material truth;
  truth.diffuse_albedo = {0.2f, 0.5f, 0.8f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.2f;
  const Synthetic s = MakeTexel(truth, 48, glm::vec3(-0.5f, 0.3f, 0.8f));
  ExpectRecovered(truth, Fit(s, truth.diffuse_albedo * 0.9f));
}

// The mesh normal is 6 degrees off the surface the photos saw (a mesh from photogrammetry):
// the fit moves it back, and recovers the material as if the mesh had been right.
TEST(FitTexel, RefinesANormalTheMeshGotWrong) {
  Material truth;
  truth.diffuse_albedo = {0.6f, 0.35f, 0.15f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.2f;
  const Synthetic s = MakeTexel(truth, 64);
  const glm::vec3 wrong = glm::normalize(s.n + std::tan(glm::radians(6.0f)) * glm::vec3(1, 0, 0));
  auto angle_deg = [&](const glm::vec3& n) {
    return glm::degrees(std::acos(std::min(1.0f, glm::dot(glm::normalize(n), s.n))));
  };
  FitOptions options;
  const TexelFit refined = FitTexel(s.x, wrong, s.obs.data(), s.obs.size(), s.photos, kFlash,
                                    truth.diffuse_albedo, options);
  EXPECT_LT(angle_deg(refined.normal), 0.5f);
  ExpectRecovered(truth, refined, 0.03);

  options.refine_normals = false;
  const TexelFit kept = FitTexel(s.x, wrong, s.obs.data(), s.obs.size(), s.photos, kFlash,
                                 truth.diffuse_albedo, options);
  EXPECT_NEAR(angle_deg(kept.normal), 6.0f, 1e-3f);
  EXPECT_GT(kept.rms_error, 2 * refined.rms_error);
}

TEST(FitTexel, TooFewSamplesKeepPrior) {
  Material truth;
  truth.diffuse_albedo = {0.5f, 0.5f, 0.5f};
  truth.specular_f0 = glm::vec3(0.5f);
  truth.alpha = 0.1f;
  Synthetic s = MakeTexel(truth, 64);
  FitOptions options;
  const glm::vec3 estimate(0.4f, 0.3f, 0.2f);
  const TexelFit fit = FitTexel(s.x, s.n, s.obs.data(), 2, s.photos, kFlash, estimate, options);
  EXPECT_EQ(fit.samples, 2);
  EXPECT_EQ(fit.confidence, 0.0f);
  EXPECT_EQ(fit.material.diffuse_albedo, estimate);
  EXPECT_EQ(fit.material.specular_f0, glm::vec3(options.prior_f0));
  EXPECT_EQ(fit.material.alpha, options.prior_alpha);
  // No samples at all.
  const TexelFit none = FitTexel(s.x, s.n, nullptr, 0, s.photos, kFlash, estimate, options);
  EXPECT_EQ(none.samples, 0);
  EXPECT_EQ(none.confidence, 0.0f);
  // Samples from behind the surface do not count.
  Synthetic back = s;
  back.n = -s.n;
  const TexelFit behind = Fit(back, estimate);
  EXPECT_EQ(behind.samples, 0);
  EXPECT_EQ(behind.confidence, 0.0f);
  EXPECT_EQ(behind.material.alpha, options.prior_alpha);
}

TEST(FitTexel, ConfidenceGrowsWithSamples) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.5f);
  const Synthetic s = MakeTexel(truth, 64);
  FitOptions options;
  const TexelFit few =
      FitTexel(s.x, s.n, s.obs.data(), 4, s.photos, kFlash, glm::vec3(0.5f), options);
  const TexelFit many = Fit(s, glm::vec3(0.5f), options);
  EXPECT_GT(few.confidence, 0.0f);
  EXPECT_LT(few.confidence, many.confidence);
  EXPECT_EQ(many.confidence, 1.0f);
}

// Photos only from 44 degrees off the normal and beyond: the flash's halfway vectors stay
// 22 degrees from it, over three alphas out, so the samples saw the lobe's tail only, and the
// confidence map says so.
TEST(FitTexel, ConfidenceSaysWhenThePeakWasNotSeen) {
  Material truth;
  truth.diffuse_albedo = glm::vec3(0.5f);
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.1f;
  const Synthetic s = MakeTexel(truth, 64);
  const TexelFit all = Fit(s, truth.diffuse_albedo);
  EXPECT_EQ(all.lobe_coverage, 1.0f);
  EXPECT_EQ(all.confidence, 1.0f);
  const TexelFit tail = FitTexel(s.x, s.n, s.obs.data() + 40, s.obs.size() - 40, s.photos, kFlash,
                                 truth.diffuse_albedo, FitOptions());
  EXPECT_EQ(tail.samples, 24);
  EXPECT_LT(tail.lobe_coverage, 0.1f);
  EXPECT_GT(tail.confidence, 0.0f);
  EXPECT_LT(tail.confidence, 0.2f);
}

// A glossy yellow paint (torus_metal's) whose photos all stood 16 degrees and more off its
// specular peak: over two alphas out, so its samples fix neither alpha nor F0, and the fit
// keeps about the prior's wide lobe. Measured against that fitted alpha, the nearest halfway
// vector would lie inside the lobe and the texel would call itself seen (0.9); measured
// against the narrowest alpha the samples allow, it says the peak was missed.
TEST(FitTexel, ConfidenceDoesNotCountAWideFittedLobesTailAsItsPeak) {
  Material truth;
  truth.diffuse_albedo = {0.6f, 0.53f, 0.15f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.073f;
  Synthetic s = MakeTexel(truth, 64);
  std::erase_if(s.obs, [&](const Observation& o) { return HalfwayAngle(s, o) < 16.0f; });
  ASSERT_GE(s.obs.size(), 24u);
  const TexelFit fit = Fit(s, truth.diffuse_albedo);
  EXPECT_GT(fit.material.alpha, 2.0f * truth.alpha);
  EXPECT_LT(fit.confidence, 0.5f);
  // Seen at its peak, the same paint is fitted and trusted.
  const TexelFit seen = Fit(MakeTexel(truth, 64), truth.diffuse_albedo);
  EXPECT_NEAR(seen.material.alpha, truth.alpha, 0.1f * truth.alpha);
  EXPECT_GT(seen.confidence, 0.9f);
}

TEST(FitOptions, Check) {
  FitOptions o;
  o.Check();
  o.max_iterations = 0;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.min_samples = 0;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.min_alpha = 0.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.metal_f0 = 1.5f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.robust_scale = 0.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.noise_floor = 0.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.noise_relative = -0.1f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.grazing_diffuse_noise = -0.1f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.neighbourhood_f0_sigma = 0.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.region_radius = -1;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.region_min_confidence = 1.5f;
  EXPECT_THROW(o.Check(), Error);
}

// A square of side 2 * half in the z = 0 plane, facing +z, its UVs the whole atlas.
Mesh QuadMesh(float half) {
  Mesh mesh;
  mesh.positions = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  const glm::vec2 uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const glm::uvec3& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) mesh.corner_uvs.push_back(uv[f[k]]);
  }
  mesh.ComputeNormals();
  return mesh;
}

TEST(FitMaterials, FillsMapsAtAtlasTexels) {
  // A flat 2x2-texel-ish quad whose every texel sees the same synthetic photos.
  const Mesh mesh = QuadMesh(0.01f);
  const TexelAtlas atlas = RasterizeAtlas(mesh, 8);
  ASSERT_EQ(atlas.Count(), 64u);
  Material truth;
  truth.diffuse_albedo = {0.7f, 0.4f, 0.2f};
  truth.specular_f0 = glm::vec3(0.04f);
  truth.alpha = 0.3f;
  const Synthetic base = MakeTexel(truth, 40);
  SampleStack stack;
  stack.offsets.push_back(0);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const size_t count = t == 5 ? 1 : base.photos.size();  // texel 5: too few
    for (size_t i = 0; i < count; ++i) {
      stack.obs.push_back({uint32_t(i), ModelRadiance(atlas.positions[t], atlas.normals[t],
                                                      base.photos[i], truth)});
    }
    stack.offsets.push_back(stack.obs.size());
  }
  const Image estimate(8, 8, 3, 0.5f);
  FitSummary summary;
  const MaterialMaps maps =
      FitMaterials(atlas, stack, base.photos, kFlash, estimate, FitOptions(), &summary);
  EXPECT_EQ(summary.texels, 64u);
  EXPECT_EQ(summary.fitted, 63u);
  EXPECT_EQ(summary.filled, 1u);
  ASSERT_EQ(maps.diffuse_albedo.width, 8);
  ASSERT_EQ(maps.ggx_alpha.channels, 1);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % 8), y = int(atlas.texel_of_index[t] / 8);
    const Material m = maps.At(x, y);
    if (t == 5) {
      EXPECT_EQ(maps.confidence.At(x, y, 0), 0.0f);
      // An under-sampled texel takes its well-fitted neighbours' values, its albedo too (not
      // the separate stage's estimate of 0.5).
      EXPECT_NEAR(m.alpha, truth.alpha, 0.1f * truth.alpha);
      EXPECT_NEAR(m.diffuse_albedo.x, 0.7f, 0.014f);
      continue;
    }
    EXPECT_NEAR(m.diffuse_albedo.x, 0.7f, 0.014f) << t;
    EXPECT_NEAR(m.alpha, 0.3f, 0.03f) << t;
    EXPECT_NEAR(maps.normal.At(x, y, 2), 1.0f, 1e-5f);
  }
}

// The samples of `m` on a quad atlas of side `res` from `base`'s photos: every photo for the
// left half's texels, photos `first_tail_photo` on (those furthest off the normal) for the
// right half's.
SampleStack RightHalfSeesOnlyTheTail(const TexelAtlas& atlas, int res, const Synthetic& base,
                                     const Material& m, size_t first_tail_photo) {
  SampleStack stack;
  stack.offsets.push_back(0);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const bool tail_only = int(atlas.texel_of_index[t] % res) >= res / 2;
    for (size_t i = tail_only ? first_tail_photo : 0; i < base.photos.size(); ++i) {
      stack.obs.push_back(
          {uint32_t(i), ModelRadiance(atlas.positions[t], atlas.normals[t], base.photos[i], m)});
    }
    stack.offsets.push_back(stack.obs.size());
  }
  return stack;
}

// A polished gold quad whose right half the photos saw only from 44 degrees off the normal and
// beyond (the lobe's tail): those texels take their prior from the well-sampled gold around them.
TEST(FitMaterials, TexelsThatMissedThePeakTakeTheirMaterialsPrior) {
  const Mesh mesh = QuadMesh(0.02f);
  const int res = 24;
  const TexelAtlas atlas = RasterizeAtlas(mesh, res);
  Material gold;
  gold.diffuse_albedo = glm::vec3(0.0f);
  gold.specular_f0 = {0.95f, 0.8f, 0.4f};
  gold.alpha = 0.08f;
  const Synthetic base = MakeTexel(gold, 64);
  const SampleStack stack = RightHalfSeesOnlyTheTail(atlas, res, base, gold, 40);
  const Image estimate(res, res, 3, 0.02f);
  FitOptions options;
  options.refine_normals = false;
  FitSummary summary;
  const MaterialMaps maps =
      FitMaterials(atlas, stack, base.photos, kFlash, estimate, options, &summary);
  int tail_texels = 0;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % res), y = int(atlas.texel_of_index[t] / res);
    const Material m = maps.At(x, y);
    if (x < res / 2) {
      EXPECT_GT(maps.confidence.At(x, y, 0), 0.5f);
      continue;
    }
    ++tail_texels;
    EXPECT_LT(maps.confidence.At(x, y, 0), 0.5f) << x << "," << y;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(m.specular_f0[c], gold.specular_f0[c], 0.1f * gold.specular_f0[c])
          << x << "," << y << " F0[" << c << "]";
    }
    EXPECT_NEAR(m.alpha, gold.alpha, 0.2f * gold.alpha) << x << "," << y;
  }
  EXPECT_EQ(tail_texels, res * res / 2);
}

// A rough dielectric quad whose right half the photos saw only from 57 degrees off the normal
// and beyond, where its faint lobe leaves alpha loose: those texels take the alpha the left half
// measured, although it lies nearer the base prior's 0.25 than the neighbourhood prior's width.
TEST(FitMaterials, TexelsThatMissedThePeakTakeTheRegionsAlphaEvenNearTheirOwn) {
  const Mesh mesh = QuadMesh(0.02f);
  const int res = 24;
  const TexelAtlas atlas = RasterizeAtlas(mesh, res);
  Material paint;
  paint.diffuse_albedo = glm::vec3(0.5f);
  paint.specular_f0 = glm::vec3(0.04f);
  paint.alpha = 0.18f;
  const Synthetic base = MakeTexel(paint, 64);
  const SampleStack stack = RightHalfSeesOnlyTheTail(atlas, res, base, paint, 52);
  const Image estimate(res, res, 3, 0.5f);
  FitOptions options;
  options.refine_normals = false;
  ASSERT_LT(std::abs(std::log(options.prior_alpha / paint.alpha)),
            options.neighbourhood_log_alpha_sigma);
  const MaterialMaps maps =
      FitMaterials(atlas, stack, base.photos, kFlash, estimate, options, nullptr);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const int x = int(atlas.texel_of_index[t] % res), y = int(atlas.texel_of_index[t] / res);
    EXPECT_EQ(maps.confidence.At(x, y, 0) > 0.5f, x < res / 2) << x << "," << y;
    EXPECT_NEAR(maps.ggx_alpha.At(x, y, 0), paint.alpha, 0.1f * paint.alpha) << x << "," << y;
  }
}

// Two charts packed side by side in a 1024 atlas, at 0.5 mm a texel: chart A a cylinder of
// radius 2 cm about the y axis (x = 0..7, its normal turning 1.4 degrees a texel), chart B
// (x = 9..15) a flat patch 30 cm away facing +y. A's texels at its edge must take their
// normal prior from A alone, and not lean towards where the window reaches further.
TEST(NeighbourhoodPrior, StaysOnItsChartAndFollowsItsCurvature) {
  constexpr int kRes = 1024, kRows = 16;
  constexpr float kTexel = 0.0005f, kRadius = 0.02f;
  TexelAtlas atlas;
  atlas.resolution = kRes;
  atlas.index_of_texel.assign(size_t(kRes) * kRes, -1);
  std::vector<TexelFit> fits;
  auto add = [&](int x, int y, const glm::vec3& p, const glm::vec3& n, float f0) {
    atlas.index_of_texel[size_t(y) * kRes + x] = int32_t(atlas.Count());
    atlas.texel_of_index.push_back(uint32_t(y * kRes + x));
    atlas.positions.push_back(p);
    atlas.normals.push_back(n);
    atlas.inside.push_back(1);
    TexelFit fit;
    fit.normal = n;
    fit.material.specular_f0 = glm::vec3(f0);
    fit.material.alpha = 0.2f;
    fit.confidence = 1.0f;
    fits.push_back(fit);
  };
  auto cylinder_normal = [&](int x) {
    const float theta = float(x - 4) * kTexel / kRadius;
    return glm::vec3(std::sin(theta), 0.0f, std::cos(theta));
  };
  for (int y = 0; y < kRows; ++y) {
    for (int x = 0; x < 8; ++x) {
      const glm::vec3 n = cylinder_normal(x);
      add(x, y, kRadius * n + glm::vec3(0, float(y) * kTexel, 0), n, 0.04f);
    }
    for (int x = 9; x < 16; ++x) {
      add(x, y, glm::vec3(0.3f + float(x) * kTexel, 0.1f, float(y) * kTexel), {0, 1, 0}, 0.9f);
    }
  }
  const float spacing = TexelSpacing(atlas);
  EXPECT_NEAR(spacing, kTexel, 0.05f * kTexel);

  FitOptions options;
  const TexelPrior base = DielectricPrior(glm::vec3(0.5f), options);
  auto angle_deg = [](const glm::vec3& a, const glm::vec3& b) {
    return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), b), -1.0f, 1.0f)));
  };
  for (int x : {0, 4, 7}) {
    const size_t t = size_t(atlas.Lookup(x, kRows / 2));
    const TexelPrior prior = NeighbourhoodPrior(atlas, fits, t, spacing, options, base);
    // A plane through the normals (the window reaches 6 texels, 8.6 degrees of turn, one way
    // at the edges): within a few tenths of a degree, where their plain mean leans by degrees.
    EXPECT_LT(angle_deg(prior.normal, cylinder_normal(x)), 0.3f) << "x = " << x;
    EXPECT_FLOAT_EQ(prior.normal_sigma, options.neighbourhood_normal_sigma);
    EXPECT_NEAR(prior.f0.x, 0.04f, 1e-6f) << "x = " << x;
  }
  // Without refinement the prior has no normal of its own (the mesh's is used).
  options.refine_normals = false;
  const size_t edge = size_t(atlas.Lookup(7, kRows / 2));
  EXPECT_EQ(glm::length(NeighbourhoodPrior(atlas, fits, edge, spacing, options, base).normal),
            0.0f);
}

// A strip of 40 x 8 texels: a polished copper seen near its peak at x < 20, seen only off it
// (confidence 0.2, fitted as black paint) beyond, with a bright dielectric's texels among
// the well-seen ones. The unconfident dark texels take the copper's lobe as a metal prior;
// a bright unconfident texel finds no material like its own; a confident one keeps its own.
TEST(RegionPrior, ADarkTexelTakesTheLobeOfTheMetalSeenBetterBesideIt) {
  constexpr int kRes = 64, kColumns = 40, kRows = 8;
  TexelAtlas atlas;
  atlas.resolution = kRes;
  atlas.index_of_texel.assign(size_t(kRes) * kRes, -1);
  std::vector<TexelFit> fits;
  const glm::vec3 copper(0.95f, 0.64f, 0.54f);
  for (int y = 0; y < kRows; ++y) {
    for (int x = 0; x < kColumns; ++x) {
      atlas.index_of_texel[size_t(y) * kRes + x] = int32_t(atlas.Count());
      atlas.texel_of_index.push_back(uint32_t(y * kRes + x));
      atlas.positions.push_back(glm::vec3(float(x), float(y), 0.0f) * 0.001f);
      atlas.normals.push_back({0, 0, 1});
      atlas.inside.push_back(1);
      TexelFit fit;
      fit.samples = 20;
      if (x < 20 && (x + y) % 5 != 0) {  // the copper, seen near its peak
        fit.material = {glm::vec3(0.0f), copper, 0.05f};
        fit.confidence = 0.9f;
      } else if (x < 20) {  // a bright dielectric among it, also well seen
        fit.material = {glm::vec3(0.6f), glm::vec3(0.04f), 0.3f};
        fit.confidence = 0.9f;
      } else {  // the copper seen off its peak: black paint to its own samples
        fit.material = {glm::vec3(0.01f), glm::vec3(0.04f), 0.25f};
        fit.confidence = 0.2f;
      }
      fits.push_back(fit);
    }
  }
  FitOptions options;
  const size_t dark = size_t(atlas.Lookup(30, 4));
  const TexelPrior local = DielectricPrior(fits[dark].material.diffuse_albedo, options);
  TexelPrior region;
  ASSERT_TRUE(RegionPrior(atlas, fits, dark, options, local, &region));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(region.f0[c], copper[c], 1e-6f) << "channel " << c;
  EXPECT_NEAR(region.log_alpha, std::log(0.05f), 1e-5f);
  EXPECT_EQ(region.diffuse, glm::vec3(0.0f));  // as a metal: no diffuse term, held there
  EXPECT_FLOAT_EQ(region.diffuse_sigma, options.metal_diffuse_sigma);
  EXPECT_FLOAT_EQ(region.f0_sigma, options.metal_f0_sigma);

  // An unconfident bright texel: no well-seen texel of its albedo (the dielectric's 0.6 is
  // more than the tolerance away).
  TexelFit& bright = fits[size_t(atlas.Lookup(35, 4))];
  bright.material.diffuse_albedo = glm::vec3(0.3f);
  EXPECT_FALSE(RegionPrior(atlas, fits, size_t(atlas.Lookup(35, 4)), options, local, &region));
  // A confident texel keeps its own fit; and with the region prior off, none has one.
  EXPECT_FALSE(RegionPrior(atlas, fits, size_t(atlas.Lookup(3, 4)), options, local, &region));
  options.region_radius = 0;
  EXPECT_FALSE(RegionPrior(atlas, fits, dark, options, local, &region));
}

}  // namespace
}  // namespace relume
