#include "relume/mesh_smoothing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "relume/error.h"

namespace relume {

void TaubinOptions::Check() const {
  if (iterations < 0) Fail("smoothing iterations {}: must be ≥ 0", iterations);
  if (!(lambda > 0 && lambda < 1)) Fail("smoothing λ {}: must lie in (0, 1)", lambda);
  if (!(mu < -lambda && mu > -1)) Fail("smoothing μ {}: must lie in (−1, −λ)", mu);
}

void BilateralNormalOptions::Check() const {
  if (normal_iterations < 0 || vertex_iterations < 0) {
    Fail("bilateral filtering iterations {} / {}: must be ≥ 0", normal_iterations,
         vertex_iterations);
  }
  if (!(sigma_r > 0)) Fail("bilateral filtering σ_r {}: must be > 0", sigma_r);
}

VertexRings BuildVertexRings(const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  // Each edge once, with the number of faces using it.
  std::unordered_map<uint64_t, uint32_t> edge_uses;
  edge_uses.reserve(mesh.faces.size() * 3);
  for (const glm::uvec3& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = std::min(f[k], f[(k + 1) % 3]), b = std::max(f[k], f[(k + 1) % 3]);
      ++edge_uses[(uint64_t(a) << 32) | b];
    }
  }
  VertexRings r;
  r.start.assign(n + 1, 0);
  r.boundary.assign(n, 0);
  for (const auto& [key, uses] : edge_uses) {
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xFFFFFFFFu);
    ++r.start[a + 1];
    ++r.start[b + 1];
    if (uses == 1) r.boundary[a] = r.boundary[b] = 1;
  }
  for (size_t v = 0; v < n; ++v) r.start[v + 1] += r.start[v];
  r.ring.resize(r.start[n]);
  std::vector<uint32_t> fill(r.start.begin(), r.start.end() - 1);
  for (const auto& [key, uses] : edge_uses) {
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xFFFFFFFFu);
    r.ring[fill[a]++] = b;
    r.ring[fill[b]++] = a;
  }
  return r;
}

void SmoothTaubin(Mesh* mesh, const TaubinOptions& options) {
  options.Check();
  if (options.iterations == 0 || mesh->faces.empty()) return;
  const size_t n = mesh->positions.size();
  const VertexRings rings = BuildVertexRings(*mesh);
  const std::vector<uint32_t>& start = rings.start;
  const std::vector<uint32_t>& ring = rings.ring;
  const std::vector<uint8_t>& fixed = rings.boundary;
  std::vector<glm::vec3> next(n);
  auto step = [&](float weight) {
    const std::vector<glm::vec3>& p = mesh->positions;
    tbb::parallel_for(size_t(0), n, [&](size_t v) {
      if (fixed[v] || start[v] == start[v + 1]) {
        next[v] = p[v];
        return;
      }
      glm::vec3 mean(0.0f);
      for (uint32_t i = start[v]; i < start[v + 1]; ++i) mean += p[ring[i]];
      mean /= float(start[v + 1] - start[v]);
      next[v] = p[v] + weight * (mean - p[v]);
    });
    mesh->positions.swap(next);
  };
  for (int i = 0; i < options.iterations; ++i) {
    step(options.lambda);
    step(options.mu);
  }
  mesh->ComputeNormals();
}

void FilterNormalsBilateral(Mesh* mesh, const BilateralNormalOptions& options) {
  options.Check();
  if (options.normal_iterations == 0 || mesh->faces.empty()) return;
  const size_t nf = mesh->faces.size(), nv = mesh->positions.size();
  // Faces around each vertex (CSR), and each face's neighbours: the faces sharing a vertex.
  std::vector<uint32_t> vstart(nv + 1, 0);
  for (const glm::uvec3& f : mesh->faces) {
    for (int k = 0; k < 3; ++k) ++vstart[f[k] + 1];
  }
  for (size_t v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
  std::vector<uint32_t> vfaces(vstart[nv]);
  {
    std::vector<uint32_t> fill(vstart.begin(), vstart.end() - 1);
    for (size_t f = 0; f < nf; ++f) {
      for (int k = 0; k < 3; ++k) vfaces[fill[mesh->faces[f][k]]++] = uint32_t(f);
    }
  }
  std::vector<uint32_t> fstart(nf + 1, 0), fring;
  {
    std::vector<uint32_t> around;
    for (size_t f = 0; f < nf; ++f) {
      around.clear();
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = mesh->faces[f][k];
        around.insert(around.end(), vfaces.begin() + vstart[v], vfaces.begin() + vstart[v + 1]);
      }
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      fring.insert(fring.end(), around.begin(), around.end());  // includes f itself
      fstart[f + 1] = uint32_t(fring.size());
    }
  }
  std::vector<glm::vec3> centroid(nf), normal(nf), next(nf);
  std::vector<float> area(nf);
  auto update_faces = [&] {
    tbb::parallel_for(size_t(0), nf, [&](size_t f) {
      const glm::uvec3& t = mesh->faces[f];
      const glm::vec3 &a = mesh->positions[t[0]], &b = mesh->positions[t[1]],
                      &c = mesh->positions[t[2]];
      const glm::vec3 cross = glm::cross(b - a, c - a);
      const float length = glm::length(cross);
      centroid[f] = (a + b + c) / 3.0f;
      area[f] = 0.5f * length;
      normal[f] = length > 0 ? cross / length : glm::vec3(0.0f);
    });
  };
  update_faces();
  // σ_s: the mean distance between neighbouring faces' centroids.
  double spacing = 0;
  for (size_t f = 0; f < nf; ++f) {
    for (uint32_t i = fstart[f]; i < fstart[f + 1]; ++i) {
      spacing += glm::length(centroid[f] - centroid[fring[i]]);
    }
  }
  if (fring.size() == nf) return;  // no face has a neighbour: nothing to filter against
  const float sigma_s = float(spacing / double(fring.size() - nf));
  const float inv_s = 1.0f / (2 * sigma_s * sigma_s);
  const float inv_r = 1.0f / (2 * options.sigma_r * options.sigma_r);
  for (int it = 0; it < options.normal_iterations; ++it) {
    tbb::parallel_for(size_t(0), nf, [&](size_t f) {
      glm::vec3 sum(0.0f);
      for (uint32_t i = fstart[f]; i < fstart[f + 1]; ++i) {
        const uint32_t g = fring[i];
        const glm::vec3 dc = centroid[f] - centroid[g], dn = normal[f] - normal[g];
        sum += area[g] * std::exp(-glm::dot(dc, dc) * inv_s - glm::dot(dn, dn) * inv_r) * normal[g];
      }
      const float length = glm::length(sum);
      next[f] = length > 0 ? sum / length : normal[f];
    });
    normal.swap(next);
  }
  // Vertices follow the filtered normals (Sun et al. 2007): each moves towards the planes of
  // its faces, x += 1/|F| Σ n_f (n_f · (c_f − x)), with the centroids updated every step.
  const std::vector<glm::vec3> target = normal;
  std::vector<glm::vec3> moved(nv);
  for (int it = 0; it < options.vertex_iterations; ++it) {
    tbb::parallel_for(size_t(0), nv, [&](size_t v) {
      glm::vec3 step(0.0f);
      for (uint32_t i = vstart[v]; i < vstart[v + 1]; ++i) {
        const uint32_t f = vfaces[i];
        step += target[f] * glm::dot(target[f], centroid[f] - mesh->positions[v]);
      }
      const uint32_t count = vstart[v + 1] - vstart[v];
      moved[v] = mesh->positions[v] + (count > 0 ? step / float(count) : glm::vec3(0.0f));
    });
    mesh->positions.swap(moved);
    update_faces();
  }
  mesh->ComputeNormals();
}

}  // namespace relume
