#include "relume/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <tbb/parallel_for.h>

#include "relume/error.h"

namespace relume {
namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
glm::vec3 ClosestOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                            const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Barycentrics (u, v) of a point q of triangle abc, q = (1-u-v) a + u b + v c (Ericson 3.4).
glm::vec2 BarycentricOf(const glm::vec3& q, const glm::vec3& a, const glm::vec3& b,
                        const glm::vec3& c) {
  const glm::vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const float d00 = glm::dot(v0, v0), d01 = glm::dot(v0, v1), d11 = glm::dot(v1, v1);
  const float d20 = glm::dot(v2, v0), d21 = glm::dot(v2, v1);
  const float denom = d00 * d11 - d01 * d01;
  if (!(std::abs(denom) > 0)) return glm::vec2(0.0f);
  return {(d11 * d20 - d01 * d21) / denom, (d00 * d21 - d01 * d20) / denom};
}

}  // namespace

std::vector<glm::vec3> SampleSurface(const Mesh& mesh, size_t count, uint64_t seed,
                                     std::vector<uint32_t>* faces) {
  std::vector<double> cdf(mesh.faces.size());
  double total = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const glm::uvec3& t = mesh.faces[f];
    total += 0.5 * glm::length(glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                          mesh.positions[t[2]] - mesh.positions[t[0]]));
    cdf[f] = total;
  }
  if (!(total > 0)) Fail("cannot sample a surface of zero area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<glm::vec3> points(count);
  if (faces != nullptr) faces->resize(count);
  for (size_t i = 0; i < count; ++i) {
    const size_t f = std::min(
        size_t(std::lower_bound(cdf.begin(), cdf.end(), uniform(rng) * total) - cdf.begin()),
        cdf.size() - 1);
    double u = uniform(rng), v = uniform(rng);
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    points[i] = mesh.PositionAt(f, float(u), float(v));
    if (faces != nullptr) (*faces)[i] = uint32_t(f);
  }
  return points;
}

TriangleGrid::TriangleGrid(const Mesh& mesh) : mesh_(mesh) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 size = glm::max(hi - lo, glm::vec3(1e-6f));
  // About as many cells along the largest side as fit a few triangles per occupied cell.
  const float longest = std::max({size.x, size.y, size.z});
  const int n = std::clamp(int(std::sqrt(double(mesh.faces.size())) / 2), 8, 256);
  cell_ = longest / float(n);
  origin_ = lo - glm::vec3(0.5f * cell_);
  dims_ = glm::ivec3(glm::floor(size / cell_)) + 2;
  const size_t cells = size_t(dims_.x) * dims_.y * dims_.z;
  std::vector<std::pair<uint32_t, uint32_t>> entries;  // (cell, triangle)
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const glm::uvec3& t = mesh.faces[f];
    const glm::vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const glm::ivec3 c0 =
        glm::clamp(glm::ivec3(glm::floor((glm::min(a, glm::min(b, c)) - origin_) / cell_)),
                   glm::ivec3(0), dims_ - 1);
    const glm::ivec3 c1 =
        glm::clamp(glm::ivec3(glm::floor((glm::max(a, glm::max(b, c)) - origin_) / cell_)),
                   glm::ivec3(0), dims_ - 1);
    for (int z = c0.z; z <= c1.z; ++z) {
      for (int y = c0.y; y <= c1.y; ++y) {
        for (int x = c0.x; x <= c1.x; ++x) {
          entries.push_back({uint32_t((size_t(z) * dims_.y + y) * dims_.x + x), uint32_t(f)});
        }
      }
    }
  }
  std::sort(entries.begin(), entries.end());
  start_.assign(cells + 1, 0);
  for (const auto& e : entries) ++start_[e.first + 1];
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  ids_.resize(entries.size());
  for (size_t i = 0; i < entries.size(); ++i) ids_[i] = entries[i].second;
}

float TriangleGrid::Distance(const glm::vec3& p) const {
  uint32_t face = 0;
  glm::vec2 uv;
  return Closest(p, &face, &uv);
}

float TriangleGrid::Closest(const glm::vec3& p, uint32_t* face, glm::vec2* uv) const {
  glm::vec3 best_point(0.0f);
  uint32_t best_face = 0;
  const glm::ivec3 q = glm::ivec3(glm::floor((p - origin_) / cell_));
  float best2 = 1e30f;
  const int max_ring = std::max({dims_.x, dims_.y, dims_.z}) +
                       std::max({std::abs(q.x), std::abs(q.y), std::abs(q.z)});
  for (int r = 0; r <= max_ring; ++r) {
    for (int z = q.z - r; z <= q.z + r; ++z) {
      if (z < 0 || z >= dims_.z) continue;
      for (int y = q.y - r; y <= q.y + r; ++y) {
        if (y < 0 || y >= dims_.y) continue;
        const bool face = std::abs(z - q.z) == r || std::abs(y - q.y) == r;
        for (int x = q.x - r; x <= q.x + r; x += (face || r == 0) ? 1 : 2 * r) {
          if (x < 0 || x >= dims_.x) continue;
          const size_t c = (size_t(z) * dims_.y + y) * dims_.x + x;
          for (uint32_t i = start_[c]; i < start_[c + 1]; ++i) {
            const glm::uvec3& t = mesh_.faces[ids_[i]];
            const glm::vec3 on = ClosestOnTriangle(p, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                                   mesh_.positions[t[2]]);
            const float d2 = glm::dot(p - on, p - on);
            if (d2 < best2) {
              best2 = d2;
              best_point = on;
              best_face = ids_[i];
            }
          }
        }
      }
    }
    // Cells beyond ring r are at least r cells away from p's cell.
    if (best2 < 1e30f && std::sqrt(best2) <= float(r) * cell_) break;
  }
  *face = best_face;
  *uv = glm::vec2(0.0f);
  if (mesh_.faces.empty()) return std::sqrt(best2);
  const glm::uvec3& t = mesh_.faces[best_face];
  *uv = BarycentricOf(best_point, mesh_.positions[t[0]], mesh_.positions[t[1]],
                      mesh_.positions[t[2]]);
  return std::sqrt(best2);
}

DistanceStats Summarise(std::vector<float> d) {
  DistanceStats s;
  s.samples = d.size();
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  double sum = 0;
  for (float v : d) sum += v;
  s.mean = sum / double(d.size());
  s.median = d[d.size() / 2];
  s.p95 = d[std::min(d.size() - 1, size_t(0.95 * double(d.size())))];
  s.max = d.back();
  return s;
}

ChamferResult MeasureChamfer(const Mesh& a, const Mesh& b, size_t samples, uint64_t seed) {
  // Each sample's distance to the other surface, and the angle between the two surfaces'
  // (interpolated) normals there: a surface close in position can still turn a highlight.
  auto one_way = [&](const Mesh& from, const Mesh& to, DistanceStats* angles) {
    std::vector<uint32_t> faces;
    const std::vector<glm::vec3> points = SampleSurface(from, samples, seed, &faces);
    const TriangleGrid grid(to);
    std::vector<float> d(points.size()), angle(points.size());
    tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
      uint32_t face = 0;
      glm::vec2 uv;
      d[i] = grid.Closest(points[i], &face, &uv);
      const glm::uvec3& t = from.faces[faces[i]];
      const glm::vec2 own = BarycentricOf(points[i], from.positions[t[0]], from.positions[t[1]],
                                          from.positions[t[2]]);
      const float cosine =
          glm::dot(from.NormalAt(faces[i], own.x, own.y), to.NormalAt(face, uv.x, uv.y));
      angle[i] = glm::degrees(std::acos(std::clamp(cosine, -1.0f, 1.0f)));
    });
    *angles = Summarise(std::move(angle));
    return Summarise(std::move(d));
  };
  ChamferResult r;
  r.a_to_b = one_way(a, b, &r.normal_deg_a_to_b);
  r.b_to_a = one_way(b, a, &r.normal_deg_b_to_a);
  r.chamfer = 0.5 * (r.a_to_b.mean + r.b_to_a.mean);
  return r;
}

}  // namespace relume
