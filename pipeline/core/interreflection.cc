#include "relume/interreflection.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "relume/brdf.h"
#include "relume/raycast.h"
#include "relume/sampling.h"
#include "relume/stage.h"

namespace relume {

std::vector<glm::vec3> FlashInterreflection(const TexelAtlas& atlas, const SampleStack& samples,
                                            const Mesh& mesh,
                                            const std::vector<PhotoGeometry>& photos,
                                            double flash_intensity, const Image& albedo, int rays) {
  std::vector<glm::vec3> indirect(samples.obs.size(), glm::vec3(0.0f));
  if (rays <= 0) return indirect;
  const RayScene scene(mesh);
  const float eps = scene.Epsilon() * 4.0f;
  const int res = atlas.resolution;
  Progress progress("texels: flash interreflection", atlas.Count());
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, atlas.Count(), 256),
      [&](const tbb::blocked_range<size_t>& range) {
        struct Bounce {
          glm::vec3 y, n;
          glm::vec3 reflectance;  // albedo / pi of the surface the ray met
        };
        std::vector<Bounce> bounces;
        for (size_t t = range.begin(); t != range.end(); ++t) {
          const size_t count = samples.CountAt(t);
          if (count == 0) continue;
          const glm::vec3 x = atlas.positions[t], n = atlas.normals[t];
          SampleSequence rng(0x1f1a5, t);
          Kronecker2D directions(rng.Uniform(), rng.Uniform());
          bounces.clear();
          for (int k = 0; k < rays; ++k) {
            const glm::vec2 u = directions.Next();
            const glm::vec3 d = SampleCosineHemisphere(n, u.x, u.y);
            const RayHit hit = scene.Intersect(x + n * eps, d);
            if (!hit.hit) continue;
            const glm::vec3 ny = mesh.NormalAt(hit.face, hit.u, hit.v);
            if (glm::dot(ny, d) > 0) continue;  // the back of a surface: no flash light there
            const glm::vec2 texel = UvToTexel(mesh.UvAt(hit.face, hit.u, hit.v), res);
            const int tx = std::clamp(int(texel.x), 0, res - 1),
                      ty = std::clamp(int(texel.y), 0, res - 1);
            const glm::vec3 rho = albedo.Rgb(tx, ty);
            if (!(rho.x > 0 || rho.y > 0 || rho.z > 0)) continue;  // black, or no texel there
            bounces.push_back({mesh.PositionAt(hit.face, hit.u, hit.v), ny, rho / float(kPi)});
          }
          if (bounces.empty()) continue;
          const Observation* obs = samples.Begin(t);
          glm::vec3* out = indirect.data() + samples.offsets[t];
          for (size_t i = 0; i < count; ++i) {
            const glm::vec3 flash = photos[obs[i].photo].flash;
            glm::vec3 sum(0.0f);
            for (const Bounce& b : bounces) {
              const glm::vec3 to_flash = flash - b.y;
              const float r2 = glm::dot(to_flash, to_flash);
              const glm::vec3 l = to_flash / std::sqrt(r2);
              const float cos_y = glm::dot(b.n, l);
              if (cos_y <= 0 || !scene.Visible(b.y, b.n, flash)) continue;
              sum += b.reflectance * float(flash_intensity * cos_y / r2);
            }
            // Cosine-weighted directions: E = pi / rays * sum of the radiance they met.
            out[i] = sum * float(kPi / rays);
          }
        }
        progress.Advance(range.size());
      });
  progress.Done();
  return indirect;
}

}  // namespace relume
