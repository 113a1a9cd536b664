#include "relume/mvs_patchmatch.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <tbb/parallel_for.h>

namespace relume {
namespace {

constexpr int kMaxViews = 16;
constexpr int kMaxWindow = 64;

// Counter-based random numbers (splitmix64): the same pixel, sweep and trial draw the same
// numbers on any thread count.
struct Rng {
  uint64_t state;
  explicit Rng(uint64_t s) : state(s) {}
  uint64_t Next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float Uniform() { return float(Next() >> 40) * (1.0f / 16777216.0f); }
  float Symmetric() { return 2.0f * Uniform() - 1.0f; }
};

struct Source {
  const MvsView* view;
  glm::mat3 M;  // K_s R_rs K_r^-1
  glm::vec3 a;  // K_s t_rs
};

struct Context {
  const MvsView& ref;
  std::vector<Source> sources;
  std::vector<glm::ivec2> offsets;
  std::vector<float> spatial;  // spatial part of the bilateral weight per offset
  glm::mat3 Kinv;
  const PatchMatchOptions& o;
};

// The reference window around a pixel: values and bilateral weights, shared by all
// hypotheses tried at that pixel.
struct Window {
  int n = 0;
  std::array<float, kMaxWindow> value, weight;
  std::array<glm::vec2, kMaxWindow> pos;
  float mean = 0, var = 0, wsum = 0;
};

void MakeWindow(const Context& c, int x, int y, Window* w) {
  const MvsView& r = c.ref;
  const float centre = r.gray[size_t(y) * r.width + x];
  w->n = 0;
  float sw = 0, s = 0, ss = 0;
  for (size_t i = 0; i < c.offsets.size(); ++i) {
    const int qx = std::clamp(x + c.offsets[i].x, 0, r.width - 1);
    const int qy = std::clamp(y + c.offsets[i].y, 0, r.height - 1);
    const float v = r.gray[size_t(qy) * r.width + qx];
    const float d = v - centre;
    const float wt = c.spatial[i] * std::exp(-d * d / (2 * c.o.sigma_color * c.o.sigma_color));
    w->value[w->n] = v;
    w->weight[w->n] = wt;
    w->pos[w->n] = glm::vec2(qx + 0.5f, qy + 0.5f);
    ++w->n;
    sw += wt;
    s += wt * v;
    ss += wt * v * v;
  }
  w->wsum = sw;
  w->mean = s / sw;
  w->var = std::max(0.0f, ss / sw - w->mean * w->mean);
}

// Aggregated matching cost of the plane (depth, normal) at pixel (x, y).
float Cost(const Context& c, const Window& w, int x, int y, float depth, const glm::vec3& n) {
  if (!(depth > 0) || w.var < 1e-6f) return 2.0f;
  const glm::vec3 ray = c.Kinv * glm::vec3(x + 0.5f, y + 0.5f, 1.0f);
  const glm::vec3 P = ray * depth;
  const float plane = glm::dot(n, P);  // n.X = plane on the surface; < 0 facing the camera
  if (plane > -1e-9f) return 2.0f;
  const glm::vec3 b = glm::transpose(c.Kinv) * n / plane;  // n^T K^-1 / plane
  std::array<float, kMaxViews> costs;
  int m = 0;
  for (const Source& s : c.sources) {
    const glm::mat3 H = s.M + glm::outerProduct(s.a, b);
    float sw = 0, sv = 0, svv = 0, srv = 0;
    bool inside = true;
    for (int i = 0; i < w.n; ++i) {
      const glm::vec3 h = H[0] * w.pos[i].x + H[1] * w.pos[i].y + H[2];
      if (h.z <= 0) {
        inside = false;
        break;
      }
      const float v = s.view->Sample(h.x / h.z, h.y / h.z);
      if (v < 0) {
        inside = false;
        break;
      }
      const float wt = w.weight[i];
      sw += wt;
      sv += wt * v;
      svv += wt * v * v;
      srv += wt * v * w.value[i];
    }
    float cost = 2.0f;
    if (inside) {
      const float mv = sv / sw;
      const float var_s = svv / sw - mv * mv;
      const float cov = srv / sw - mv * w.mean;
      if (var_s > 1e-6f) cost = 1.0f - std::clamp(cov / std::sqrt(w.var * var_s), -1.0f, 1.0f);
    }
    costs[m++] = cost;
  }
  const int k = std::min(c.o.best_k, m);
  std::partial_sort(costs.begin(), costs.begin() + k, costs.begin() + m);
  float sum = 0;
  for (int i = 0; i < k; ++i) sum += costs[i];
  return sum / float(k);
}

glm::vec3 RandomNormal(Rng& rng, const glm::vec3& ray) {
  glm::vec3 n;
  do {
    n = glm::vec3(rng.Symmetric(), rng.Symmetric(), rng.Symmetric());
  } while (glm::dot(n, n) > 1.0f || glm::dot(n, n) < 1e-4f);
  n = glm::normalize(n);
  if (glm::dot(n, ray) > 0) n = -n;
  return n;
}

glm::vec3 PerturbNormal(Rng& rng, const glm::vec3& n, float amount, const glm::vec3& ray) {
  glm::vec3 p =
      glm::normalize(n + amount * glm::vec3(rng.Symmetric(), rng.Symmetric(), rng.Symmetric()));
  // Keep it facing the camera, at most ~84 degrees from the viewing direction.
  if (glm::dot(p, -glm::normalize(ray)) < 0.1f) return n;
  return p;
}

}  // namespace

DepthNormalMap PatchMatchView(const std::vector<MvsView>& views, size_t ref_index,
                              const PatchMatchOptions& o) {
  const MvsView& ref = views[ref_index];
  DepthNormalMap out;
  out.width = ref.width;
  out.height = ref.height;
  const size_t count = size_t(ref.width) * ref.height;
  out.depth.assign(count, 0.0f);
  out.normal.assign(count, glm::vec3(0, 0, -1));
  out.cost.assign(count, 2.0f);
  if (ref.neighbours.empty()) return out;

  const glm::dmat3 Kr(ref.fx, 0, 0, 0, ref.fy, 0, ref.cx, ref.cy, 1);  // column-major
  Context c{ref, {}, {}, {}, glm::mat3(glm::inverse(Kr)), o};
  for (int j : ref.neighbours) {
    if (int(c.sources.size()) == kMaxViews) break;
    const MvsView& s = views[size_t(j)];
    const glm::dmat3 Ks(s.fx, 0, 0, 0, s.fy, 0, s.cx, s.cy, 1);
    const glm::dmat3 Rrs = s.R * glm::transpose(ref.R);
    const glm::dvec3 trs = s.t - Rrs * ref.t;
    c.sources.push_back({&s, glm::mat3(Ks * Rrs * glm::inverse(Kr)), glm::vec3(Ks * trs)});
  }
  const int step = std::max(1, o.window_step);
  for (int dy = -o.window_radius; dy <= o.window_radius; dy += step) {
    for (int dx = -o.window_radius; dx <= o.window_radius; dx += step) {
      if (int(c.offsets.size()) == kMaxWindow) break;
      c.offsets.push_back({dx, dy});
      const float r2 = float(dx * dx + dy * dy);
      const float s = std::max(1.0f, float(o.window_radius));
      c.spatial.push_back(std::exp(-r2 / (2 * s * s)));
    }
  }
  const float inv_min = 1.0f / float(ref.depth_min), inv_max = 1.0f / float(ref.depth_max);
  const uint64_t base = o.seed * 0x100000001B3ull + ref_index * 0x9E3779B1ull;
  auto ray_at = [&](int x, int y) { return c.Kinv * glm::vec3(x + 0.5f, y + 0.5f, 1.0f); };

  // Random initialisation, uniform in inverse depth.
  tbb::parallel_for(0, ref.height, [&](int y) {
    Window w;
    for (int x = 0; x < ref.width; ++x) {
      if (!ref.InMask(x, y)) continue;
      const size_t i = size_t(y) * ref.width + x;
      Rng rng(base ^ (i * 0xD1B54A32D192ED03ull));
      const float inv = inv_max + rng.Uniform() * (inv_min - inv_max);
      out.depth[i] = 1.0f / inv;
      out.normal[i] = RandomNormal(rng, ray_at(x, y));
      MakeWindow(c, x, y, &w);
      out.cost[i] = Cost(c, w, x, y, out.depth[i], out.normal[i]);
    }
  });

  // Gipuma's checkerboard pattern, thinned: the 4 nearest and 4 farther pixels of the other
  // colour.
  static const glm::ivec2 kNeighbours[] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1},
                                           {-5, 0}, {5, 0}, {0, -5}, {0, 5}};
  const float range = float(ref.depth_max - ref.depth_min);
  for (int it = 0; it < o.iterations; ++it) {
    const float scale = std::pow(0.5f, float(it));
    for (int parity = 0; parity < 2; ++parity) {
      tbb::parallel_for(0, ref.height, [&](int y) {
        Window w;
        for (int x = (y + parity) & 1; x < ref.width; x += 2) {
          if (!ref.InMask(x, y)) continue;
          const size_t i = size_t(y) * ref.width + x;
          Rng rng(base ^ ((i + 1) * 0xD1B54A32D192ED03ull) ^ (uint64_t(it * 2 + parity + 1) << 56));
          MakeWindow(c, x, y, &w);
          const glm::vec3 ray = ray_at(x, y);
          float best = out.cost[i], depth = out.depth[i];
          glm::vec3 normal = out.normal[i];
          auto consider = [&](float d, const glm::vec3& n) {
            if (!(d >= ref.depth_min && d <= ref.depth_max)) return;
            const float cost = Cost(c, w, x, y, d, n);
            if (cost < best) {
              best = cost;
              depth = d;
              normal = n;
            }
          };
          // Propagation: the neighbour's plane, intersected with this pixel's ray.
          for (const glm::ivec2& off : kNeighbours) {
            const int nx = x + off.x, ny = y + off.y;
            if (nx < 0 || ny < 0 || nx >= ref.width || ny >= ref.height) continue;
            const size_t j = size_t(ny) * ref.width + nx;
            if (out.depth[j] <= 0 || out.cost[j] >= best + 0.5f) continue;
            const glm::vec3& n = out.normal[j];
            const glm::vec3 P = ray_at(nx, ny) * out.depth[j];
            const float denom = glm::dot(n, ray);
            if (denom > -1e-6f) continue;
            const float d = glm::dot(n, P) / denom;
            // The same plane as the current one (common once converged): nothing to learn.
            if (std::abs(d - depth) < 1e-5f * depth && glm::dot(n, normal) > 0.99999f) continue;
            consider(d, n);
          }
          // Refinement: random perturbations of depth and normal that shrink every sweep.
          const float dd = 0.25f * range * scale * 0.25f;
          const float na = 0.6f * scale;
          consider(depth + rng.Symmetric() * dd, PerturbNormal(rng, normal, na, ray));
          consider(depth, PerturbNormal(rng, normal, na, ray));
          consider(depth + rng.Symmetric() * dd, normal);
          if (it == 0)
            consider(1.0f / (inv_max + rng.Uniform() * (inv_min - inv_max)),
                     RandomNormal(rng, ray));
          out.cost[i] = best;
          out.depth[i] = depth;
          out.normal[i] = normal;
        }
      });
    }
  }
  for (size_t i = 0; i < count; ++i) {
    if (out.depth[i] > 0 && out.cost[i] > o.max_cost) out.depth[i] = 0;
  }
  return out;
}

}  // namespace relume
