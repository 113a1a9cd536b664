// Per-texel fitting (FitTexel) on synthetic observations generated with the exact model the
// fit assumes (fitting_synthetic.h); the maps and the second pass's priors are in
// fitting_priors_test.cc.
#include "relume/fitting.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fitting_synthetic.h"
#include "relume/brdf.h"
#include "relume/error.h"

namespace relume {
namespace {

using testing_fit::kFlash;
using testing_fit::MakeTexel;
using testing_fit::Synthetic;

// The width of the dielectric prior's F0 before it narrowed to 0.02: the "before" controls
// that show what a free F0 let the priors decide.
constexpr float kLooseF0Sigma = 0.2f;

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

// A metal in a concavity also shows, in its reflection, the walls the flash lit around it: a
// glow that changes slowly from photo to photo. Told what its reflection holds, the fit keeps
// the metal free of diffuse; not told, it takes the glow for a diffuse albedo.
TEST(FitTexel, MetalReflectingLitWallsTakesNoDiffuse) {
  const Material truth{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.9f, 0.6f, 0.3f}, .alpha = 0.2f};
  Synthetic s = MakeTexel(truth, 64);
  std::vector<glm::vec3> reflected;
  for (size_t i = 0; i < s.obs.size(); ++i) {
    reflected.push_back(glm::vec3(0.05f, 0.04f, 0.03f) * (1.0f + 0.3f * std::sin(float(i))));
    s.obs[i].radiance += truth.specular_f0 * reflected.back();
  }
  const FitOptions options;
  const TexelPrior prior = DielectricPrior(glm::vec3(0.03f), options);
  const TexelFit told = FitTexel(s.x, s.n, s.obs.data(), s.obs.size(), s.photos, kFlash, prior,
                                 options, nullptr, reflected.data());
  ExpectRecovered(truth, told);
  const TexelFit not_told =
      FitTexel(s.x, s.n, s.obs.data(), s.obs.size(), s.photos, kFlash, prior, options);
  EXPECT_GT(not_told.material.diffuse_albedo.x, 0.02f);
}

// A dielectric also reflects the lit walls, dimly (F0 4 %). The estimate of what it reflects
// may be wrong where a neighbour is metal, so it adds noise; but only as much as the texel's
// F0 lets it into the reading. Scaled by the first pass's F0, a bright estimate leaves the
// samples their weight and the fit its albedo; scaled by 1, the prior's albedo wins.
TEST(FitTexel, ReflectionNoiseScalesWithTheFirstPassF0) {
  const Material truth{
      .diffuse_albedo = {0.5f, 0.4f, 0.3f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.3f};
  Synthetic s = MakeTexel(truth, 64);
  double mean = 0;
  for (const Observation& o : s.obs) mean += Luminance(o.radiance) / double(s.obs.size());
  std::vector<glm::vec3> reflected;
  for (size_t i = 0; i < s.obs.size(); ++i) {
    reflected.push_back(glm::vec3(float(mean) * (1.0f + 0.3f * std::sin(float(i)))));
    s.obs[i].radiance += truth.specular_f0 * reflected.back();
  }
  // F0 as loosely held as before the dielectric prior narrowed, so the albedo is all that can
  // give way.
  FitOptions options;
  options.prior_f0_sigma = kLooseF0Sigma;
  TexelPrior prior = DielectricPrior(truth.diffuse_albedo * 1.3f, options);
  auto fit = [&](float reflection_f0) {
    prior.reflection_f0 = reflection_f0;
    return FitTexel(s.x, s.n, s.obs.data(), s.obs.size(), s.photos, kFlash, prior, options, nullptr,
                    reflected.data());
  };
  ExpectRecovered(truth, fit(0.04f));
  EXPECT_GT(fit(1.0f).material.diffuse_albedo.x, 1.05f * truth.diffuse_albedo.x);
}

class DielectricFit : public ::testing::TestWithParam<float> {};

TEST_P(DielectricFit, RecoversParameters) {
  const Material truth{
      .diffuse_albedo = {0.6f, 0.35f, 0.15f}, .specular_f0 = glm::vec3(0.04f), .alpha = GetParam()};
  const Synthetic s = MakeTexel(truth, 64);
  // The separate stage's estimate is biased by the specular tail: start 15 % off.
  const TexelFit fit = Fit(s, truth.diffuse_albedo * 1.15f);
  EXPECT_EQ(fit.samples, 64);
  ExpectRecovered(truth, fit);
}

INSTANTIATE_TEST_SUITE_P(Alphas, DielectricFit, ::testing::Values(0.1f, 0.3f));

TEST(FitTexel, RecoversMetal) {
  const Material truth{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.9f, 0.6f, 0.3f}, .alpha = 0.2f};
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
  const Material truth{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.92f, 0.72f, 0.5f}, .alpha = 0.12f};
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
  const Material truth{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.95f, 0.64f, 0.54f}, .alpha = 0.046f};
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
  // With the grazing views weighted down as they were (n.v)^3 and a dielectric's F0 as loosely
  // held as it was, the floor alone decides.
  FitOptions wide_floor;
  wide_floor.prior_f0_sigma = kLooseF0Sigma;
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
  const Material truth{
      .diffuse_albedo = glm::vec3(0.0f), .specular_f0 = {0.95f, 0.64f, 0.54f}, .alpha = 0.12f};
  Synthetic s = MakeTexel(truth, 24, {0, 0, 1}, 45.0f, 82.0f);
  AddNoise(&s, 0.02f);
  for (const Observation& o : s.obs) ASSERT_GT(HalfwayAngle(s, o), 40.0f);
  const TexelFit fit = Fit(s, glm::vec3(0.01f));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(fit.material.specular_f0[c], truth.specular_f0[c], 0.15f * truth.specular_f0[c]);
  }
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.15f * truth.alpha);
  FitOptions steep;  // the weighting before, and the dielectric F0 prior as wide as it was
  steep.prior_f0_sigma = kLooseF0Sigma;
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
  const Material truth{
      .diffuse_albedo = {0.08f, 0.3f, 0.6f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.4f};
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
  const Material truth{
      .diffuse_albedo = {0.5f, 0.3f, 0.15f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.3f};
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
  const Material truth{
      .diffuse_albedo = glm::vec3(0.02f), .specular_f0 = glm::vec3(0.04f), .alpha = 0.1f};
  const Synthetic s = Clip(MakeTexel(truth, 64));
  const TexelFit fit = Fit(s, truth.diffuse_albedo);
  EXPECT_NEAR(fit.material.specular_f0.x, 0.04f, 0.006f);
  EXPECT_NEAR(fit.material.alpha, truth.alpha, 0.1f * truth.alpha);
}

TEST(FitTexel, TiltedNormalDielectric) {
  const Material truth{
      .diffuse_albedo = {0.2f, 0.5f, 0.8f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.2f};
  const Synthetic s = MakeTexel(truth, 48, glm::vec3(-0.5f, 0.3f, 0.8f));
  ExpectRecovered(truth, Fit(s, truth.diffuse_albedo * 0.9f));
}

// The mesh normal is 6 degrees off the surface the photos saw (a mesh from photogrammetry):
// the fit moves it back, and recovers the material as if the mesh had been right.
TEST(FitTexel, RefinesANormalTheMeshGotWrong) {
  const Material truth{
      .diffuse_albedo = {0.6f, 0.35f, 0.15f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.2f};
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
  const Material truth{
      .diffuse_albedo = {0.5f, 0.5f, 0.5f}, .specular_f0 = glm::vec3(0.5f), .alpha = 0.1f};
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
  const Material truth{.diffuse_albedo = glm::vec3(0.5f)};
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
  const Material truth{
      .diffuse_albedo = glm::vec3(0.5f), .specular_f0 = glm::vec3(0.04f), .alpha = 0.1f};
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
// specular peak: over two alphas out, so with F0 held loosely its samples fix neither alpha
// nor F0, and the fit keeps about the prior's wide lobe. Measured against that fitted alpha, the
// nearest halfway vector would lie inside the lobe and the texel would call itself seen (0.9);
// measured against the narrowest alpha the samples allow, it says the peak was missed.
TEST(FitTexel, ConfidenceDoesNotCountAWideFittedLobesTailAsItsPeak) {
  const Material truth{
      .diffuse_albedo = {0.6f, 0.53f, 0.15f}, .specular_f0 = glm::vec3(0.04f), .alpha = 0.073f};
  Synthetic s = MakeTexel(truth, 64);
  std::erase_if(s.obs, [&](const Observation& o) { return HalfwayAngle(s, o) < 16.0f; });
  ASSERT_GE(s.obs.size(), 24u);
  FitOptions loose_f0;
  loose_f0.prior_f0_sigma = kLooseF0Sigma;
  const TexelFit fit = Fit(s, truth.diffuse_albedo, loose_f0);
  EXPECT_GT(fit.material.alpha, 2.0f * truth.alpha);
  EXPECT_LT(fit.confidence, 0.5f);
  // Seen at its peak, the same paint is fitted and trusted.
  const TexelFit seen = Fit(MakeTexel(truth, 64), truth.diffuse_albedo);
  EXPECT_NEAR(seen.material.alpha, truth.alpha, 0.1f * truth.alpha);
  EXPECT_GT(seen.confidence, 0.9f);
}

// Photos 2.5 alphas and more off a dielectric's peak leave the level of its tail, F0 D:
// with F0 free a wide dim lobe fits it and the prior's wide one stays; held near a
// dielectric's 4 % (the prior's 0.02), the tail's level says how narrow the lobe is.
// Suzanne's texels whose peak no photo saw are mostly narrower than the prior's 0.25.
TEST(FitTexel, HeldNearFourPercentADielectricsTailBoundsItsAlpha) {
  for (const float alpha : {0.073f, 0.15f}) {
    const Material truth{
        .diffuse_albedo = {0.5f, 0.4f, 0.3f}, .specular_f0 = glm::vec3(0.04f), .alpha = alpha};
    Synthetic s = MakeTexel(truth, 64);
    AddNoise(&s, 0.01f);
    std::erase_if(s.obs, [&](const Observation& o) {
      return HalfwayAngle(s, o) < 2.5f * glm::degrees(alpha);
    });
    ASSERT_GE(s.obs.size(), 20u);
    FitOptions loose_f0;
    loose_f0.prior_f0_sigma = kLooseF0Sigma;
    const TexelFit held = Fit(s, truth.diffuse_albedo);
    const TexelFit loose = Fit(s, truth.diffuse_albedo, loose_f0);
    // (held 0.073 and 0.194, loose 0.172 and 0.234 when written)
    EXPECT_LT(std::abs(held.material.alpha - alpha), 0.7f * std::abs(loose.material.alpha - alpha))
        << "alpha " << alpha;
    EXPECT_NEAR(held.material.specular_f0.x, 0.04f, 0.01f);
  }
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
  o.prior_f0_sigma = 0.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.prior_log_alpha_sigma = -1.0f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.noise_relative = -0.1f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.grazing_diffuse_noise = -0.1f;
  EXPECT_THROW(o.Check(), Error);
  o = FitOptions();
  o.reflection_noise = -0.1f;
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

}  // namespace
}  // namespace relume
