#include "relume/interreflection.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <optional>

#include "relume/brdf.h"
#include "relume/raycast.h"
#include "relume/sampling.h"
#include "relume/stage.h"

namespace relume {
namespace {

// The surface a ray from a texel met, as the flash lights it: a diffuse reflector of the
// albedo map's colour there.
struct LitSurface {
  glm::vec3 y, n;
  glm::vec3 reflectance;  // albedo / pi
};

// The front of a surface with a (non-black) albedo along ray (origin, d), if any.
std::optional<LitSurface> FindLitSurface(const RayScene& scene, const Mesh& mesh,
                                         const Image& albedo, int res, const glm::vec3& origin,
                                         const glm::vec3& d) {
  const RayHit hit = scene.Intersect(origin, d);
  if (!hit.hit) return std::nullopt;
  const glm::vec3 ny = mesh.NormalAt(hit.face, hit.u, hit.v);
  if (glm::dot(ny, d) > 0) return std::nullopt;  // the back of a surface: no flash light there
  const glm::vec2 texel = UvToTexel(mesh.UvAt(hit.face, hit.u, hit.v), res);
  const glm::vec3 rho =
      albedo.Rgb(std::clamp(int(texel.x), 0, res - 1), std::clamp(int(texel.y), 0, res - 1));
  if (!(rho.x > 0 || rho.y > 0 || rho.z > 0)) return std::nullopt;  // black, or no texel there
  return LitSurface{mesh.PositionAt(hit.face, hit.u, hit.v), ny, rho / float(kPi)};
}

// The radiance `s` sends back under a point flash at `flash` (0 where the flash cannot see it).
glm::vec3 FlashLitRadiance(const RayScene& scene, const LitSurface& s, const glm::vec3& flash,
                           double flash_intensity) {
  const glm::vec3 to_flash = flash - s.y;
  const float r2 = glm::dot(to_flash, to_flash);
  const float cos_y = glm::dot(s.n, to_flash) / std::sqrt(r2);
  if (cos_y <= 0 || !scene.Visible(s.y, s.n, flash)) return glm::vec3(0.0f);
  return s.reflectance * float(flash_intensity * cos_y / r2);
}

// One value per observation of `samples`, zero where `per_texel(t, scene, origin, out)` writes
// none: it runs, in parallel and with progress, for every texel with observations, `origin`
// being the texel's position lifted off its surface and `out` its first observation's value.
template <typename PerTexel>
std::vector<glm::vec3> PerObservation(const TexelAtlas& atlas, const SampleStack& samples,
                                      const Mesh& mesh, int rays, const char* label,
                                      PerTexel per_texel) {
  std::vector<glm::vec3> values(samples.obs.size(), glm::vec3(0.0f));
  if (rays <= 0) return values;
  const RayScene scene(mesh);
  const float eps = scene.Epsilon() * 4.0f;
  Progress progress(label, atlas.Count());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, atlas.Count(), 256),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t t = range.begin(); t != range.end(); ++t) {
                        if (samples.CountAt(t) == 0) continue;
                        per_texel(t, scene, atlas.positions[t] + atlas.normals[t] * eps,
                                  values.data() + samples.offsets[t]);
                      }
                      progress.Advance(range.size());
                    });
  progress.Done();
  return values;
}

}  // namespace

std::vector<glm::vec3> FlashInterreflection(const TexelAtlas& atlas, const SampleStack& samples,
                                            const Mesh& mesh,
                                            const std::vector<PhotoGeometry>& photos,
                                            double flash_intensity, const Image& albedo, int rays) {
  return PerObservation(
      atlas, samples, mesh, rays, "texels: flash interreflection",
      [&](size_t t, const RayScene& scene, const glm::vec3& origin, glm::vec3* out) {
        const glm::vec3 n = atlas.normals[t];
        SampleSequence rng(0x1f1a5, t);
        Kronecker2D directions(rng.Uniform(), rng.Uniform());
        // The same surroundings serve every photo of the texel; only the flash moves.
        thread_local std::vector<LitSurface> around;
        around.clear();
        for (int k = 0; k < rays; ++k) {
          const glm::vec2 u = directions.Next();
          const std::optional<LitSurface> s = FindLitSurface(
              scene, mesh, albedo, atlas.resolution, origin, SampleCosineHemisphere(n, u.x, u.y));
          if (s) around.push_back(*s);
        }
        if (around.empty()) return;
        const Observation* obs = samples.Begin(t);
        for (size_t i = 0; i < samples.CountAt(t); ++i) {
          glm::vec3 sum(0.0f);
          for (const LitSurface& s : around) {
            sum += FlashLitRadiance(scene, s, photos[obs[i].photo].flash, flash_intensity);
          }
          // Cosine-weighted directions: E = pi / rays * sum of the radiance they met.
          out[i] = sum * float(kPi / rays);
        }
      });
}

std::vector<glm::vec3> FlashReflection(const TexelAtlas& atlas, const SampleStack& samples,
                                       const Mesh& mesh, const std::vector<PhotoGeometry>& photos,
                                       double flash_intensity, const Image& albedo, int rays,
                                       float lobe_alpha) {
  return PerObservation(
      atlas, samples, mesh, rays, "texels: flash light seen in reflection",
      [&](size_t t, const RayScene& scene, const glm::vec3& origin, glm::vec3* out) {
        const glm::vec3 x = atlas.positions[t], n = atlas.normals[t];
        SampleSequence rng(0x5bec, t);
        Kronecker2D halfways(rng.Uniform(), rng.Uniform());
        const Observation* obs = samples.Begin(t);
        for (size_t i = 0; i < samples.CountAt(t); ++i) {
          const PhotoGeometry& photo = photos[obs[i].photo];
          const glm::vec3 v = glm::normalize(photo.center - x);
          if (glm::dot(n, v) <= 0) continue;
          glm::vec3 sum(0.0f);
          for (int k = 0; k < rays; ++k) {
            const glm::vec2 u = halfways.Next();
            const glm::vec3 d =
                glm::reflect(-v, SampleGgxVisibleNormal(n, v, lobe_alpha, u.x, u.y));
            const float n_dot_d = glm::dot(n, d);
            if (n_dot_d <= 0) continue;
            const std::optional<LitSurface> s =
                FindLitSurface(scene, mesh, albedo, atlas.resolution, origin, d);
            // Drawn from the visible normals, D and the pdf cancel and G2 / G1(v) ~ G1(l) is
            // the weight (Heitz 2018, "Sampling the GGX distribution of visible normals").
            if (s) {
              sum += FlashLitRadiance(scene, *s, photo.flash, flash_intensity) *
                     GgxSmithG1(n_dot_d, lobe_alpha);
            }
          }
          out[i] = sum / float(rays);
        }
      });
}

}  // namespace relume
