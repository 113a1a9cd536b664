#include "relume/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <map>
#include <mutex>

#include "relume/error.h"
#include "relume/irradiance_cache.h"
#include "relume/pixel_filter.h"
#include "relume/sampling.h"
#include "relume/separation.h"
#include "relume/shading_normal.h"
#include "relume/visibility_mask.h"

namespace relume {

namespace {

using Random = SampleSequence;

glm::vec3 Reflect(const glm::vec3& v, const glm::vec3& h) { return 2.0f * glm::dot(v, h) * h - v; }

// The texels whose samples are blended at a surface point, with bilinear weights.
struct TexelFootprint {
  int index[4];
  float weight[4];
  int count = 0;
};

TexelFootprint Footprint(const TexelAtlas& atlas, glm::vec2 texel) {
  TexelFootprint fp;
  const float fx = texel.x - 0.5f, fy = texel.y - 0.5f;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = fx - x0, ty = fy - y0;
  float total = 0;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int t = atlas.Lookup(x0 + dx, y0 + dy);
      const float w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty);
      if (t < 0 || w <= 0) continue;
      fp.index[fp.count] = t;
      fp.weight[fp.count++] = w;
      total += w;
    }
  }
  for (int i = 0; i < fp.count; ++i) fp.weight[i] /= total;
  if (fp.count == 0) {
    const int t = atlas.Lookup(int(texel.x), int(texel.y));
    if (t >= 0) {
      fp.index[0] = t;
      fp.weight[0] = 1;
      fp.count = 1;
    }
  }
  return fp;
}

struct SurfacePoint {
  glm::vec3 x, n, v;
  glm::vec2 texel;
  Material material;
};

}  // namespace

struct Renderer::Impl {
  const Bundle& bundle;
  RayScene scene;
  std::vector<PhotoGeometry> photos;
  VisibilityMask visibility;  // for ibr's reflected directions, filled on first use

  mutable std::mutex cache_mutex;
  mutable std::map<std::string, std::unique_ptr<IrradianceCache>> caches;

  // The fit's refined normal per atlas texel (the atlas' own where the map has none). Both
  // methods shade with them: the fitted model was fitted about them, and the bake computes the
  // photos' microfacet samples about them, which ibr's lobe transport then carries along that
  // fitted lobe (about the mesh's normal a reconstructed surface's bumps moved every reflection).
  std::vector<glm::vec3> fitted_normals;
  bool refined_normals = false;  // false: the map is the mesh's normals; shade with the mesh's

  explicit Impl(const Bundle& b)
      : bundle(b),
        scene(b.mesh),
        photos(PhotoGeometries(b.cameras, b.flash)),
        visibility(b.atlas, scene) {
    fitted_normals = ShadingNormals(b.atlas, b.maps.normal, &refined_normals);
  }

  glm::vec3 FittedNormal(const TexelFootprint& fp, const glm::vec3& fallback) const {
    glm::vec3 n(0.0f);
    for (int k = 0; k < fp.count; ++k) n += fp.weight[k] * fitted_normals[size_t(fp.index[k])];
    const float len = glm::length(n);
    return len > 1e-6f ? n / len : fallback;
  }

  // --- image-based (METHOD §4–5) -------------------------------------------------------

  // Calls fn(bilinear weight, halfway vector h_i, microfacet sample M_i (its observation),
  // texel) for every photo sample of the texels under the footprint.
  template <typename Fn>
  void ForEachSample(const TexelFootprint& fp, const Fn& fn) const {
    for (int k = 0; k < fp.count; ++k) {
      const int t = fp.index[k];
      const glm::vec3& tx = bundle.atlas.positions[t];
      const Observation* obs = bundle.ibr_samples.Begin(t);
      const size_t count = bundle.ibr_samples.CountAt(t);
      for (size_t i = 0; i < count; ++i) {
        fn(fp.weight[k], HalfwayVector(tx, photos[obs[i].photo]), obs[i], t);
      }
    }
  }

  // Halfway-vector blending of a per-sample quantity: Σ w_i q_i / Σ w_i,
  // w_i = 1 / (1 - (h.h_i)^α_w) - 1 (METHOD §4), q_i = quantity(sample, h_i).
  template <typename Quantity>
  glm::vec3 Blend(const TexelFootprint& fp, const glm::vec3& h, float exponent,
                  const Quantity& quantity) const {
    glm::vec3 sum(0.0f);
    float total = 0.0f;
    ForEachSample(fp, [&](float bilinear, const glm::vec3& h_i, const Observation& sample, int) {
      const float c = std::min(std::max(0.0f, glm::dot(h, h_i)), 0.999999f);
      const float w = bilinear * (1.0f / (1.0f - std::pow(c, exponent)) - 1.0f);
      sum += w * quantity(sample, h_i);
      total += w;
    });
    return total > 0 ? sum / total : glm::vec3(0.0f);
  }

  // What one photo's sample says of the texel's specular reflectance along the fitted lobe:
  // M_i / D(h_i), F0 and whatever the model leaves out, as the photo measured it. Carried to
  // a halfway vector where D is `d_target`, a sample far down the lobe's tail (D(h_i) under
  // 1/256 of that) would blow up its noise: there the fitted F0 stands in. A clipped channel
  // is only a lower bound: at least F0.
  static glm::vec3 SampleReflectance(const Observation& sample, const glm::vec3& h_i,
                                     const glm::vec3& n, const Material& lobe, float d_target) {
    constexpr float kMaxLobeRatio = 256.0f;
    const float d_i = GgxD(std::max(glm::dot(n, h_i), 0.0f), lobe.alpha);
    if (!(d_i > 0.0f && d_target < kMaxLobeRatio * d_i)) return lobe.specular_f0;
    const glm::vec3 f = sample.radiance / d_i;
    glm::vec3 bounded = f;
    for (int c = 0; c < 3; ++c) {
      if (((sample.saturated >> c) & 1u) != 0) bounded[c] = std::max(f[c], lobe.specular_f0[c]);
    }
    return bounded;
  }

  // The photos' reflectance near halfway vector h, where the fitted lobe's D is `d_h`, blended
  // as in METHOD §4; the microfacet sample at h is then d_h times it. Carrying each sample along
  // the fitted lobe, M_i D(h) / D(h_i), rather than blending the M_i as they are: a convex blend of
  // samples that sit on a peak's shoulders (photos some 20 degrees apart, a lobe a few degrees
  // wide) can never reach the peak, while the photos' magnitudes, colour and what the model leaves
  // out stay measured.
  glm::vec3 PhotoReflectance(const TexelFootprint& fp, const glm::vec3& h, float d_h,
                             float exponent, const SurfacePoint& s) const {
    return Blend(fp, h, exponent, [&](const Observation& sample, const glm::vec3& h_i) {
      return SampleReflectance(sample, h_i, s.n, s.material, d_h);
    });
  }

  // Σ_i M_i L(l'_i) V(l'_i) / Σ_i D(h_i), l'_i = v reflected across photo i's halfway vector
  // (§5); D(h_i) = M_i / F0, on luminance. V, with shadows, from the texel's visibility mask:
  // a shadowed direction brings no light but its sample still counts in the normalisation.
  template <typename RadianceFn>
  glm::vec3 ReflectedSamples(const SurfacePoint& s, const TexelFootprint& fp, bool shadows,
                             const RadianceFn& radiance) const {
    const float f0 = Luminance(s.material.specular_f0);
    if (f0 <= 1e-4f) return glm::vec3(0.0f);
    glm::vec3 sum(0.0f);
    float d_sum = 0.0f;
    VisibilityMask::Texel mask;
    int mask_texel = -1;
    ForEachSample(fp, [&](float bilinear, const glm::vec3& h_i, const Observation& sample, int t) {
      const glm::vec3 m = glm::max(sample.radiance, glm::vec3(0.0f));
      const float d = Luminance(m) / f0;
      const glm::vec3 l = Reflect(s.v, h_i);
      if (d <= 0 || glm::dot(l, s.n) <= 0) return;
      d_sum += bilinear * d;
      if (shadows) {
        if (t != mask_texel) {  // a texel's samples come together: one lookup for all of them
          mask = visibility.ForTexel(t);
          mask_texel = t;
        }
        if (!mask.Visible(l)) return;
      }
      sum += bilinear * m * radiance(l);
    });
    return d_sum > 0 ? sum / d_sum : glm::vec3(0.0f);
  }

  // --- shading -----------------------------------------------------------------------------

  glm::vec3 ShadePoint(const SurfacePoint& s, const TexelFootprint& fp, const glm::vec3& q,
                       double intensity, const RenderOptions& o) const {
    const glm::vec3 to_light = q - s.x;
    const float d2 = glm::dot(to_light, to_light);
    const glm::vec3 l = to_light / std::sqrt(d2);
    const float n_dot_l = glm::dot(s.n, l);
    const float n_dot_v = glm::dot(s.n, s.v);
    if (n_dot_l <= 0 || n_dot_v <= 0) return glm::vec3(0.0f);
    if (o.shadows && !scene.Visible(s.x, s.n, q)) return glm::vec3(0.0f);
    const float irradiance = float(intensity) * n_dot_l / d2;
    if (o.method == RenderMethod::kFitted) {
      return irradiance * EvalBrdf(s.material, s.n, l, s.v, o.terms);
    }
    const glm::vec3 h = glm::normalize(l + s.v);
    const float d_h = GgxD(std::max(glm::dot(s.n, h), 0.0f), s.material.alpha);
    const glm::vec3 m =
        o.ibr_lobe_transport
            ? d_h * PhotoReflectance(fp, h, d_h, o.ibr_exponent, s)
            : Blend(fp, h, o.ibr_exponent,
                    [](const Observation& sample, const glm::vec3&) { return sample.radiance; });
    return irradiance * (s.material.diffuse_albedo / float(kPi) +
                         m / (4.0f * n_dot_l * std::max(n_dot_v, 0.05f)));
  }

  // Smooth, bright specular lobes (polished metal) reflect small bright parts of the scene
  // sharply and need many more light samples than rough dielectrics to converge: up to 8x.
  static int SpecularSampleCount(const Material& spec, int samples) {
    const float strength = std::clamp((Luminance(spec.specular_f0) - 0.04f) / 0.5f, 0.0f, 1.0f);
    const float smoothness = std::clamp(1.0f - spec.alpha / 0.5f, 0.0f, 1.0f);
    return int(float(samples) * (1.0f + 7.0f * strength * smoothness));
  }

  // Shadowed irradiance at the surface point, from the per-texel cache (diffuse term).
  static glm::vec3 CachedIrradiance(const IrradianceCache& cache, const TexelFootprint& fp) {
    glm::vec3 e(0.0f);
    for (int k = 0; k < fp.count; ++k) e += fp.weight[k] * cache.At(fp.index[k]);
    return e;
  }

  // A light seen along a direction: its radiance (zero where the direction misses it), the
  // density with which the light's own sampler picks that direction, and how far a shadow ray
  // must stay free.
  struct LightQuery {
    glm::vec3 radiance{0.0f};
    float pdf = 0.0f;
    float t_max = 0.0f;
  };

  // Fitted specular reflection of one light: half the samples from the light
  // (`sample_light`), half from GGX visible normals, combined with the balance heuristic,
  // each with an Embree shadow ray. Polished metal gets more samples (SpecularSampleCount).
  template <typename SampleLight, typename QueryLight>
  glm::vec3 SampledSpecular(const SurfacePoint& s, int samples, LightSamplers* seq,
                            const RenderOptions& o, const SampleLight& sample_light,
                            const QueryLight& query) const {
    Material spec = s.material;
    spec.diffuse_albedo = glm::vec3(0.0f);
    glm::vec3 sum(0.0f);
    const int half = std::max(1, SpecularSampleCount(spec, samples) / 2);
    for (int k = 0; k < 2 * half; ++k) {
      const bool from_light = k < half;
      glm::vec3 l;
      if (from_light) {
        l = sample_light(seq->light.Next());
      } else {
        const glm::vec2 r = seq->brdf.Next();
        l = Reflect(s.v, SampleGgxVisibleNormal(s.n, s.v, spec.alpha, r.x, r.y));
      }
      const float cos_l = glm::dot(s.n, l);
      if (cos_l <= 0) continue;
      const LightQuery light = query(l);
      if (light.pdf <= 0 && light.radiance == glm::vec3(0.0f)) continue;
      const float p_brdf = GgxReflectionPdf(s.n, s.v, l, spec.alpha);
      const float pdf = from_light ? light.pdf : p_brdf;
      if (pdf <= 0) continue;
      if (o.shadows && scene.Occluded(s.x + s.n * scene.Epsilon() * 4.0f, l, 0.0f, light.t_max)) {
        continue;
      }
      sum += EvalBrdf(spec, s.n, l, s.v, o.terms) * light.radiance * cos_l / (light.pdf + p_brdf);
    }
    return sum / float(half);
  }

  // The surface point whose specular lobe reflects a sampled area or environment light: the
  // fitted material, or for ibr with lobe transport the fitted lobe carrying the photos'
  // reflectance at its centre (h = n). Each photo then lights the whole lobe, not one
  // reflected direction (METHOD §5): where photos are some 20 degrees apart and a polished
  // lobe a few degrees wide, §5 reflects each view about halfway vectors far from the
  // normal and needs a map blurred to the photos' density (8x4 texels for 80 photos).
  SurfacePoint SpecularPoint(const SurfacePoint& s, const TexelFootprint& fp,
                             const RenderOptions& o) const {
    if (o.method != RenderMethod::kIbr) return s;
    SurfacePoint p = s;
    p.material.specular_f0 =
        glm::max(PhotoReflectance(fp, s.n, GgxD(1.0f, s.material.alpha), o.ibr_exponent, s),
                 glm::vec3(0.0f));
    return p;
  }

  glm::vec3 ShadeArea(const SurfacePoint& s, const TexelFootprint& fp, const Light& light,
                      const IrradianceCache& cache, int samples, LightSamplers* seq,
                      const RenderOptions& o) const {
    const glm::vec3 diffuse = s.material.diffuse_albedo / float(kPi) * CachedIrradiance(cache, fp);
    if (o.method == RenderMethod::kIbr && !o.ibr_lobe_transport) {
      // METHOD §6: the light as a radiance function of direction, weight 1 on the light and a
      // smooth fall-off just outside its edges so photos do not switch off abruptly.
      return diffuse + ReflectedSamples(s, fp, o.shadows, [&](const glm::vec3& l) {
               float t, edge;
               if (!light.HitArea(s.x, l, &t, &edge)) return glm::vec3(0.0f);
               const float outside = std::max(0.0f, edge - 1.0f);
               return glm::vec3(float(light.radiance) * std::exp(-outside * outside * 8.0f));
             });
    }
    // Sampled specular: the light's radiance where a sampled direction meets it.
    const glm::vec3 ln(light.normal);
    const float area = float(light.Area());
    return diffuse + SampledSpecular(
                         SpecularPoint(s, fp, o), samples, seq, o,
                         [&](glm::vec2 r) { return glm::normalize(light.AreaPoint(r) - s.x); },
                         [&](const glm::vec3& l) {
                           float t, edge;
                           if (!light.HitArea(s.x, l, &t, &edge) || edge > 1.0f)
                             return LightQuery{};
                           // Area density t^2 / (A cos) converted to solid angle.
                           return LightQuery{glm::vec3(float(light.radiance)),
                                             t * t / (area * -glm::dot(ln, l)), t * 0.999f};
                         });
  }

  glm::vec3 ShadeEnvironment(const SurfacePoint& s, const TexelFootprint& fp,
                             const EnvironmentMap& env, const IrradianceCache& cache, int samples,
                             LightSamplers* seq, const RenderOptions& o) const {
    const glm::vec3 diffuse = s.material.diffuse_albedo / float(kPi) * CachedIrradiance(cache, fp);
    if (o.method == RenderMethod::kIbr && !o.ibr_lobe_transport) {
      // The paper's mip-level rule: filter to about the photos' angular density.
      const float level =
          std::ceil(0.5f * std::log2(float(env.Width()) * env.Height() / float(photos.size())));
      return diffuse + ReflectedSamples(s, fp, o.shadows,
                                        [&](const glm::vec3& l) { return env.Lookup(l, level); });
    }
    // Sampled specular: the map's luminance as the light's sampling density.
    const SurfacePoint spec = SpecularPoint(s, fp, o);
    if (Luminance(spec.material.specular_f0) <= 0) return diffuse;
    return diffuse + SampledSpecular(
                         spec, samples, seq, o,
                         [&](glm::vec2 r) {
                           float pdf;
                           return env.Sample(r.x, r.y, &pdf);
                         },
                         [&](const glm::vec3& l) {
                           return LightQuery{env.Lookup(l, 0.0f), env.Pdf(l), 1e30f};
                         });
  }

  const IrradianceCache& CacheFor(const Light& light, const RenderOptions& o) const {
    // Everything the cached irradiance depends on: two lights of one name (a file edited
    // between renders, or a test) must not share a cache. Not the method: both shade about
    // the same normals, so ibr's frame and its fitted bounces share one cache.
    const std::string key =
        fmt::format("{}/{}/{}/{}/{}/{},{},{}/{},{},{}/{},{},{}/{},{}/{}/{}/{}", light.name,
                    LightTypeName(light.type), o.shadows, o.irradiance_samples, int(light.shape),
                    light.center.x, light.center.y, light.center.z, light.normal.x, light.normal.y,
                    light.normal.z, light.u_axis.x, light.u_axis.y, light.u_axis.z, light.size.x,
                    light.size.y, light.radiance, light.file.string(), light.strength);
    std::lock_guard<std::mutex> lock(cache_mutex);
    auto& cache = caches[key];
    if (!cache) {
      cache =
          std::make_unique<IrradianceCache>(bundle.atlas, scene, light, o.irradiance_samples,
                                            o.shadows, refined_normals ? &fitted_normals : nullptr);
    }
    return *cache;
  }

  // The shading point where a ray of direction `dir` met the mesh.
  SurfacePoint SurfaceAt(const RayHit& hit, const glm::vec3& dir, TexelFootprint* fp) const {
    const Mesh& mesh = bundle.mesh;
    SurfacePoint s;
    s.x = mesh.PositionAt(hit.face, hit.u, hit.v);
    s.n = mesh.NormalAt(hit.face, hit.u, hit.v);
    s.v = -dir;
    s.texel = UvToTexel(mesh.UvAt(hit.face, hit.u, hit.v), bundle.atlas.resolution);
    *fp = Footprint(bundle.atlas, s.texel);
    if (refined_normals) s.n = FittedNormal(*fp, s.n);
    // Along silhouettes the smooth normal reflects the view below the flat triangle: lift it.
    s.n = ValidReflectionNormal(mesh.FaceNormal(hit.face), s.v, s.n);
    s.material = bundle.maps.Sample(bundle.atlas, s.texel);
    return s;
  }

  // Light arriving straight from `light` and leaving s towards s.v.
  glm::vec3 ShadeDirect(const SurfacePoint& s, const TexelFootprint& fp, const Camera& view,
                        const Light& light, const IrradianceCache* cache, int samples,
                        LightSamplers* seq, const RenderOptions& o) const {
    switch (light.type) {
      case LightType::kFlash:
        return ShadePoint(s, fp, glm::vec3(view.FlashPosition(bundle.flash.offset_camera)),
                          bundle.flash.intensity, o);
      case LightType::kPoint:
        return ShadePoint(s, fp, glm::vec3(light.position), light.intensity, o);
      case LightType::kArea:
        return ShadeArea(s, fp, light, *cache, samples, seq, o);
      case LightType::kEnvironment:
        return ShadeEnvironment(s, fp, *light.environment, *cache, samples, seq, o);
    }
    return glm::vec3(0.0f);
  }

  // A direction from the fitted BRDF at s: cosine-weighted for the diffuse lobe, GGX visible
  // normals for the specular one, chosen by their share of the reflectance; returns f cos / pdf.
  glm::vec3 SampleBounce(const SurfacePoint& s, SampleSequence* rng, const BrdfTerms& terms,
                         glm::vec3* l) const {
    const float kd = Luminance(s.material.diffuse_albedo);
    const float ks = Luminance(s.material.specular_f0);
    const float p_spec = kd + ks > 0 ? std::clamp(ks / (kd + ks), 0.05f, 0.95f) : 0.5f;
    const float u1 = rng->Uniform(), u2 = rng->Uniform();
    *l = rng->Uniform() < p_spec
             ? Reflect(s.v, SampleGgxVisibleNormal(s.n, s.v, s.material.alpha, u1, u2))
             : SampleCosineHemisphere(s.n, u1, u2);
    const float cos_l = glm::dot(s.n, *l);
    if (cos_l <= 0) return glm::vec3(0.0f);
    const float pdf = (1 - p_spec) * cos_l / float(kPi) +
                      p_spec * GgxReflectionPdf(s.n, s.v, *l, s.material.alpha);
    if (!(pdf > 0)) return glm::vec3(0.0f);
    return EvalBrdf(s.material, s.n, *l, s.v, terms) * cos_l / pdf;
  }

  // What stays the same over one rendered frame.
  struct Frame {
    const Camera& view;
    const Light& light;
    const RenderOptions& options;
    RenderOptions fitted;          // the options with the fitted method: the bounces' shading
    // Environment and area lights' diffuse irradiance; the bounces' too, since both methods
    // shade the diffuse term alike.
    const IrradianceCache* cache;
    int light_samples;  // per camera ray
  };

  // Global illumination: light that reached s after `bounces` reflections off the object, by
  // path tracing the fitted materials with next-event estimation at every vertex (a path that
  // leaves the object adds nothing: the direct term at its last vertex counted the light it
  // would meet). Beside `ibr`'s direct term, the bounces are the fitted model's.
  glm::vec3 Indirect(SurfacePoint s, const Frame& f, LightSamplers* seq,
                     SampleSequence* rng) const {
    const RenderOptions& o = f.fitted;
    // The camera ray's light samples are shared among its paths: more paths cost more rays, not
    // more light samples per pixel.
    const int samples = std::max(1, f.light_samples / o.indirect_samples);
    glm::vec3 sum(0.0f), throughput(1.0f);
    for (int bounce = 0; bounce < o.bounces; ++bounce) {
      glm::vec3 l;
      throughput *= SampleBounce(s, rng, o.terms, &l);
      if (glm::dot(throughput, throughput) <= 0) break;
      const RayHit hit = scene.Intersect(s.x + s.n * scene.Epsilon() * 4.0f, l);
      if (!hit.hit) break;
      TexelFootprint fp;
      s = SurfaceAt(hit, l, &fp);
      sum += throughput * ShadeDirect(s, fp, f.view, f.light, f.cache, samples, seq, o);
    }
    return sum;
  }

  // Radiance along one camera ray; `alpha` receives 1 on a hit.
  glm::vec3 Trace(const glm::vec3& origin, const glm::vec3& dir, const Frame& f, LightSamplers* seq,
                  SampleSequence* rng, float* alpha) const {
    const RenderOptions& o = f.options;
    const RayHit hit = scene.Intersect(origin, dir);
    if (!hit.hit) {
      *alpha = 0;
      if (f.light.type == LightType::kEnvironment && o.background) {
        return f.light.environment->Lookup(dir, 0.0f);
      }
      return glm::vec3(0.0f);
    }
    *alpha = 1;
    TexelFootprint fp;
    const SurfacePoint s = SurfaceAt(hit, dir, &fp);
    glm::vec3 radiance = ShadeDirect(s, fp, f.view, f.light, f.cache, f.light_samples, seq, o);
    if (o.bounces > 0) {
      glm::vec3 indirect(0.0f);
      for (int k = 0; k < o.indirect_samples; ++k) indirect += Indirect(s, f, seq, rng);
      radiance += indirect / float(o.indirect_samples);
    }
    return radiance;
  }
};

Renderer::Renderer(const Bundle& bundle) : impl_(std::make_unique<Impl>(bundle)) {}
Renderer::~Renderer() = default;

Image Renderer::Render(const Camera& view, const Light& light, const RenderOptions& o,
                       RenderStats* stats) const {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  if (light.type == LightType::kEnvironment && !light.environment) {
    Fail("light \"{}\": environment map not loaded", light.name);
  }
  const int width = view.intrinsics.width, height = view.intrinsics.height;
  Image image(width, height, 4);
  const int grid = std::max(1, int(std::lround(std::sqrt(double(o.pixel_samples)))));
  const PixelFilter filter(o.pixel_filter_radius);
  const glm::vec3 origin(view.Center());
  const bool cached = light.type == LightType::kEnvironment || light.type == LightType::kArea;
  RenderOptions fitted = o;
  fitted.method = RenderMethod::kFitted;
  const IrradianceCache* cache = cached ? &impl_->CacheFor(light, o) : nullptr;
  std::atomic<uint64_t> rays{0};
  const int rays_per_pixel = grid * grid;
  const Impl::Frame frame{view,   light, o,
                          fitted, cache, std::max(1, o.environment_samples / rays_per_pixel)};
  // Pixels the silhouette crosses take edge_samples rays, each with as much fewer light
  // samples and paths as keeps the pixel's budget: against a bright background the pixel hangs
  // on how much of it the object covers, which 16 rays leave visibly noisy (on torus_metal's
  // view 1 under interior.exr, the 1 % of the mask partly covered held half the difference
  // between two seeds' renders).
  const int edge_grid = std::max(grid, int(std::lround(std::sqrt(double(o.edge_samples)))));
  const int edge_rays = edge_grid * edge_grid;
  RenderOptions edge = o, edge_fitted = fitted;
  edge.indirect_samples = edge_fitted.indirect_samples =
      std::max(1, int(std::lround(double(o.indirect_samples) * rays_per_pixel / edge_rays)));
  const Impl::Frame edge_frame{view,        light, edge,
                               edge_fitted, cache, std::max(1, o.environment_samples / edge_rays)};
  std::atomic<uint64_t> edge_pixels{0};
  // One pixel from g x g stratified sub-pixel positions drawn from the pixel filter (each ray
  // weighs alike): the mean radiance, and in *coverage the share of rays that met the object.
  auto sample_pixel = [&](int x, int y, int g, const Impl::Frame& f, Random* rng,
                          LightSamplers* seq, float* coverage) {
    glm::vec3 color(0.0f);
    float hits = 0;
    for (int sy = 0; sy < g; ++sy) {
      for (int sx = 0; sx < g; ++sx) {
        const float dx = filter.Offset((sx + rng->Uniform()) / g);
        const float dy = filter.Offset((sy + rng->Uniform()) / g);
        const glm::vec3 dir(view.PixelRay({x + 0.5 + dx, y + 0.5 + dy}));
        float a;
        color += impl_->Trace(origin, dir, f, seq, rng, &a);
        hits += a;
      }
    }
    *coverage = hits / float(g * g);
    return color / float(g * g);
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    const uint64_t rays_before = ThreadRayCount();
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < width; ++x) {
        Random rng(o.seed, uint64_t(y) * width + x);
        LightSamplers seq(&rng);
        float coverage;
        glm::vec3 color = sample_pixel(x, y, grid, frame, &rng, &seq, &coverage);
        if (edge_rays > rays_per_pixel && coverage > 0 && coverage < 1) {
          color = sample_pixel(x, y, edge_grid, edge_frame, &rng, &seq, &coverage);
          ++edge_pixels;
        }
        image.SetRgb(x, y, color);
        image.At(x, y, 3) = coverage;
      }
    }
    rays += ThreadRayCount() - rays_before;
  });
  if (stats != nullptr) {
    const auto end = std::chrono::steady_clock::now();
    stats->seconds = std::chrono::duration<double>(end - start).count();
    stats->camera_rays = uint64_t(width) * uint64_t(height) * uint64_t(rays_per_pixel) +
                         edge_pixels * uint64_t(edge_rays);
    stats->rays = rays;
  }
  return image;
}

}  // namespace relume
