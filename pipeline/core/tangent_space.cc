#include "relume/tangent_space.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relume/barycentric.h"
#include "relume/error.h"

namespace relume {
namespace {

bool Finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Any unit vector perpendicular to n (n unit).
glm::vec3 Perpendicular(const glm::vec3& n) {
  const glm::vec3 axis = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(axis, n));
}

struct Frame {
  glm::vec3 t, b, n;
};

// Orthonormal (T, B, N) with B = cross(N, T) * w, as glTF defines the bitangent.
Frame MakeFrame(glm::vec3 n, const glm::vec4& tangent) {
  const float len = glm::length(n);
  n = (std::isfinite(len) && len > 1e-8f) ? n / len : glm::vec3(0, 0, 1);
  glm::vec3 t = glm::vec3(tangent) - n * glm::dot(n, glm::vec3(tangent));
  const float tl = glm::length(t);
  t = (std::isfinite(tl) && tl > 1e-8f) ? t / tl : Perpendicular(n);
  const float w = tangent.w < 0.0f ? -1.0f : 1.0f;
  return {t, glm::cross(n, t) * w, n};
}

}  // namespace

std::vector<glm::vec4> ComputeTangents(const IndexedMesh& mesh) {
  const size_t n = mesh.positions.size();
  if (mesh.normals.size() != n || mesh.uvs.size() != n || mesh.indices.size() % 3) {
    Fail("tangents: the mesh's positions, normals, UVs and indices do not match");
  }
  std::vector<glm::vec3> t_sum(n, glm::vec3(0.0f)), b_sum(n, glm::vec3(0.0f));
  for (size_t i = 0; i < mesh.indices.size(); i += 3) {
    const uint32_t v[3] = {mesh.indices[i], mesh.indices[i + 1], mesh.indices[i + 2]};
    for (uint32_t k : v) {
      if (k >= n) Fail("tangents: index {} out of range ({} vertices)", k, n);
    }
    const glm::vec3 e1 = mesh.positions[v[1]] - mesh.positions[v[0]];
    const glm::vec3 e2 = mesh.positions[v[2]] - mesh.positions[v[0]];
    const glm::vec2 d1 = mesh.uvs[v[1]] - mesh.uvs[v[0]];
    const glm::vec2 d2 = mesh.uvs[v[2]] - mesh.uvs[v[0]];
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::abs(det) > 1e-20f)) continue;  // no UV area: no direction to give
    // dP/du and dP/dv of the triangle's affine UV parameterisation.
    const glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
    const glm::vec3 dpdv = (e2 * d1.x - e1 * d2.x) / det;
    if (!Finite(dpdu) || !Finite(dpdv)) continue;
    // Corner angles weight each triangle's share, as MikkTSpace does, so that tessellation
    // does not bias a vertex's tangent.
    for (int c = 0; c < 3; ++c) {
      const glm::vec3 a = mesh.positions[v[(c + 1) % 3]] - mesh.positions[v[c]];
      const glm::vec3 b = mesh.positions[v[(c + 2) % 3]] - mesh.positions[v[c]];
      const float la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.0f && lb > 0.0f)) continue;
      const float angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
      const float lu = glm::length(dpdu), lv = glm::length(dpdv);
      if (lu > 0.0f) t_sum[v[c]] += angle * dpdu / lu;
      if (lv > 0.0f) b_sum[v[c]] += angle * dpdv / lv;
    }
  }
  std::vector<glm::vec4> tangents(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3 normal = mesh.normals[i];
    glm::vec3 t = t_sum[i] - normal * glm::dot(normal, t_sum[i]);
    const float len = glm::length(t);
    if (!(std::isfinite(len) && len > 1e-12f)) {
      tangents[i] = glm::vec4(Perpendicular(normal), 1.0f);
      continue;
    }
    t /= len;
    const float w = glm::dot(glm::cross(normal, t), b_sum[i]) < 0.0f ? -1.0f : 1.0f;
    tangents[i] = glm::vec4(t, w);
  }
  return tangents;
}

Image TangentSpaceNormals(const Image& world, const TexelAtlas& atlas, const IndexedMesh& mesh,
                          const std::vector<glm::vec4>& tangents) {
  const int r = atlas.resolution;
  if (world.width != r || world.height != r || world.channels < 3) {
    Fail("bundle map normal is {}x{}x{}, the atlas is {}x{}", world.width, world.height,
         world.channels, r, r);
  }
  if (tangents.size() != mesh.positions.size()) Fail("tangents: one per vertex expected");
  // The same coverage as RasterizeAtlas, over the export's indexed triangles.
  const UvCoverage cover =
      RasterizeUvTriangles(mesh.indices.size() / 3, r, [&](size_t f, int corner) {
        return UvToTexel(mesh.uvs[mesh.indices[3 * f + size_t(corner)]], r);
      });
  const std::vector<glm::vec3>& bary = cover.bary;
  Image out(r, r, 3);
  for (int y = 0; y < r; ++y) {
    for (int x = 0; x < r; ++x) {
      const size_t t = size_t(y) * r + x;
      glm::vec3 value(0.0f, 0.0f, 1.0f);
      const glm::vec3 n_world = world.Rgb(x, y);
      const float len = glm::length(n_world);
      if (atlas.Lookup(x, y) >= 0 && cover.face[t] >= 0 && std::isfinite(len) && len > 1e-6f) {
        glm::vec3 normal(0.0f);
        glm::vec4 tangent(0.0f);
        for (int c = 0; c < 3; ++c) {
          const uint32_t v = mesh.indices[3 * size_t(cover.face[t]) + size_t(c)];
          normal += bary[t][c] * mesh.normals[v];
          tangent += bary[t][c] * tangents[v];
        }
        const Frame f = MakeFrame(normal, tangent);
        const glm::vec3 n = n_world / len;
        value = {glm::dot(n, f.t), glm::dot(n, f.b), glm::dot(n, f.n)};
        // A normal facing away from the surface cannot be shaded; keep it just above.
        if (value.z < 0.01f) {
          value.z = 0.01f;
          value = glm::normalize(value);
        }
      }
      out.SetRgb(x, y, value * 0.5f + 0.5f);
    }
  }
  return out;
}

glm::vec3 TangentToWorld(const glm::vec3& rgb, const glm::vec3& normal, const glm::vec4& tangent) {
  const Frame f = MakeFrame(normal, tangent);
  const glm::vec3 v = rgb * 2.0f - 1.0f;
  return glm::normalize(v.x * f.t + v.y * f.b + v.z * f.n);
}

}  // namespace relume
