// GGX / Cook–Torrance: normalisation, VNDF sampling against its pdf, reciprocity, horizon.
#include "relume/brdf.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace relume {
namespace {

glm::vec3 Reflect(const glm::vec3& v, const glm::vec3& h) { return 2.0f * glm::dot(v, h) * h - v; }

glm::vec3 SphericalDirection(double cos_theta, double phi) {
  const double s = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  return glm::vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(cos_theta));
}

TEST(Brdf, GgxDIntegratesToOne) {
  // Integral of D(h)(n.h) over the hemisphere = 2 pi * integral_0^1 D(mu) mu dmu (midpoint).
  for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
    constexpr int kSteps = 400000;
    double sum = 0.0;
    for (int i = 0; i < kSteps; ++i) {
      const double mu = (i + 0.5) / kSteps;
      sum += GgxD(mu, alpha) * mu;
    }
    EXPECT_NEAR(2.0 * kPi * sum / kSteps, 1.0, 0.01) << "alpha " << alpha;
  }
}

TEST(Brdf, OrthonormalBasisIsOrthonormal) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}};
  for (int i = 0; i < 100; ++i)
    normals.push_back(glm::normalize(glm::vec3(g(rng), g(rng), g(rng))));
  for (const glm::vec3& n : normals) {
    glm::vec3 t, b;
    OrthonormalBasis(n, &t, &b);
    EXPECT_NEAR(glm::length(t), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(b), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(t, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(b, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(t, b), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(glm::cross(t, b), n), 1.0f, 1e-5f);  // right-handed
  }
}

TEST(Brdf, ReflectionPdfIntegratesToOne) {
  // Deterministic quadrature of the pdf of l over the whole sphere (uniform in cos and phi).
  const glm::vec3 n(0, 0, 1);
  for (float alpha : {0.2f, 0.5f, 1.0f}) {
    for (float view_deg : {0.0f, 45.0f, 75.0f}) {
      const float a = glm::radians(view_deg);
      const glm::vec3 v(std::sin(a), 0.0f, std::cos(a));
      constexpr int kZ = 2000, kPhi = 1000;
      double sum = 0.0;
      for (int i = 0; i < kZ; ++i) {
        const double z = -1.0 + 2.0 * (i + 0.5) / kZ;
        for (int j = 0; j < kPhi; ++j) {
          sum += GgxReflectionPdf(n, v, SphericalDirection(z, 2.0 * kPi * (j + 0.5) / kPhi), alpha);
        }
      }
      EXPECT_NEAR(sum * 4.0 * kPi / (double(kZ) * kPhi), 1.0, 0.01)
          << "alpha " << alpha << " view " << view_deg;
    }
  }
}

TEST(Brdf, VisibleNormalSamplingMatchesPdf) {
  // Histogram of reflected directions, in equal-solid-angle bins of a frame around a tilted
  // normal, against the pdf integrated over each bin.
  const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f));
  glm::vec3 t, b;
  OrthonormalBasis(n, &t, &b);
  for (float alpha : {0.2f, 0.6f}) {
    const float a = glm::radians(50.0f);
    const glm::vec3 v = std::sin(a) * t + std::cos(a) * n;
    constexpr int kZBins = 16, kPhiBins = 24, kSamples = 2000000;
    std::vector<double> observed(kZBins * kPhiBins, 0.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (int s = 0; s < kSamples; ++s) {
      const glm::vec3 h = SampleGgxVisibleNormal(n, v, alpha, uni(rng), uni(rng));
      ASSERT_NEAR(glm::length(h), 1.0f, 1e-4f);
      ASSERT_GE(glm::dot(h, n), 0.0f);
      const glm::vec3 l = Reflect(v, h);
      const double z = std::clamp(double(glm::dot(l, n)), -1.0, 1.0);
      double phi = std::atan2(glm::dot(l, b), glm::dot(l, t));
      if (phi < 0) phi += 2.0 * kPi;
      const int zi = std::min(int((z + 1.0) * 0.5 * kZBins), kZBins - 1);
      const int pi = std::min(int(phi / (2.0 * kPi) * kPhiBins), kPhiBins - 1);
      observed[zi * kPhiBins + pi] += 1.0;
    }
    double checked = 0.0;
    for (int zi = 0; zi < kZBins; ++zi) {
      for (int pi = 0; pi < kPhiBins; ++pi) {
        constexpr int kSub = 12;
        double integral = 0.0;
        for (int si = 0; si < kSub; ++si) {
          for (int sj = 0; sj < kSub; ++sj) {
            const double z = -1.0 + 2.0 * (zi + (si + 0.5) / kSub) / kZBins;
            const double phi = 2.0 * kPi * (pi + (sj + 0.5) / kSub) / kPhiBins;
            const glm::vec3 local = SphericalDirection(z, phi);
            const glm::vec3 l = local.x * t + local.y * b + local.z * n;
            integral += GgxReflectionPdf(n, v, l, alpha);
          }
        }
        const double bin_solid_angle = 4.0 * kPi / (kZBins * kPhiBins);
        const double expected = integral / (kSub * kSub) * bin_solid_angle * kSamples;
        const double obs = observed[zi * kPhiBins + pi];
        EXPECT_NEAR(obs, expected, 5.0 * std::sqrt(expected) + 0.03 * expected + 2.0)
            << "alpha " << alpha << " bin " << zi << "," << pi;
        checked += expected;
      }
    }
    EXPECT_NEAR(checked / kSamples, 1.0, 0.01) << "alpha " << alpha;
  }
}

TEST(Brdf, SymmetricAndZeroBelowHorizon) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  const Material m{{0.5f, 0.3f, 0.2f}, {0.04f, 0.5f, 0.9f}, 0.3f};
  for (bool fresnel : {false, true}) {
    for (bool smith : {false, true}) {
      const BrdfTerms terms{smith, fresnel};
      for (int i = 0; i < 1000; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
        const glm::vec3 l = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
        const glm::vec3 v = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
        const glm::vec3 f_lv = EvalBrdf(m, n, l, v, terms);
        const glm::vec3 f_vl = EvalBrdf(m, n, v, l, terms);
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(f_lv[c], f_vl[c], 1e-4f * std::max(1.0f, f_lv[c]));
          EXPECT_GE(f_lv[c], 0.0f);
        }
        if (glm::dot(n, l) <= 0.0f || glm::dot(n, v) <= 0.0f) {
          EXPECT_EQ(f_lv, glm::vec3(0.0f));
        } else {
          EXPECT_GT(f_lv.x, 0.0f);
        }
      }
    }
  }
  EXPECT_EQ(SpecularLobe(-0.1f, 0.5f, 0.9f, 0.3f, {}), 0.0f);
  EXPECT_EQ(SpecularLobe(0.5f, 0.0f, 0.9f, 0.3f, {}), 0.0f);
}

TEST(Brdf, MatchesTheModelFormula) {
  // Diffuse ρ/π plus F0·D·G/(4 n.l n.v) at a hand-computed configuration (METHOD.md §2).
  const glm::vec3 n(0, 0, 1);
  const glm::vec3 l = glm::normalize(glm::vec3(0.3f, 0.1f, 1.0f));
  const glm::vec3 v = glm::normalize(glm::vec3(-0.2f, 0.2f, 1.0f));
  const glm::vec3 h = glm::normalize(l + v);
  const Material m{{0.6f, 0.6f, 0.6f}, {0.04f, 0.04f, 0.04f}, 0.25f};
  const double d = GgxD(double(h.z), 0.25);
  const double g = GgxSmithG1(double(l.z), 0.25) * GgxSmithG1(double(v.z), 0.25);
  const double expected = 0.6 / kPi + 0.04 * d * g / (4.0 * l.z * v.z);
  EXPECT_NEAR(EvalBrdf(m, n, l, v, {}).y, expected, 1e-5 * expected);
  const double no_g = 0.6 / kPi + 0.04 * d / (4.0 * l.z * v.z);
  EXPECT_NEAR(EvalBrdf(m, n, l, v, {false, false}).y, no_g, 1e-5 * no_g);
  // Schlick at normal incidence is F0; at grazing it tends to 1.
  const glm::vec3 f = EvalBrdf({{0, 0, 0}, {0.04f, 0.04f, 0.04f}, 0.25f}, n, n, n, {true, true});
  EXPECT_NEAR(f.x, 0.04 * GgxD(1.0, 0.25) * std::pow(GgxSmithG1(1.0, 0.25), 2) / 4.0, 1e-4);
}

}  // namespace
}  // namespace relume
