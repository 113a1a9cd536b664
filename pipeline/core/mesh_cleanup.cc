#include "relume/mesh_cleanup.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include <tbb/parallel_for.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include "relume/error.h"

namespace relume {
namespace {

uint64_t CellKey(const glm::ivec3& c) {
  return (uint64_t(c.x + (1 << 20)) & 0x1FFFFF) | ((uint64_t(c.y + (1 << 20)) & 0x1FFFFF) << 21) |
         ((uint64_t(c.z + (1 << 20)) & 0x1FFFFF) << 42);
}

uint64_t EdgeKey(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

// Keeps the faces flagged in `keep` and the vertices they use.
Mesh SubsetFaces(const Mesh& mesh, const std::vector<uint8_t>& keep) {
  Mesh out;
  std::vector<int64_t> remap(mesh.positions.size(), -1);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!keep[f]) continue;
    glm::uvec3 face;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.faces[f][k];
      if (remap[v] < 0) {
        remap[v] = int64_t(out.positions.size());
        out.positions.push_back(mesh.positions[v]);
      }
      face[k] = uint32_t(remap[v]);
    }
    out.faces.push_back(face);
    if (mesh.HasUVs()) {
      for (int k = 0; k < 3; ++k) out.corner_uvs.push_back(mesh.corner_uvs[3 * f + k]);
    }
  }
  out.ComputeNormals();
  return out;
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t Find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(uint32_t a, uint32_t b) { parent[Find(a)] = Find(b); }
};

}  // namespace

Mesh TrimFarFromPoints(const Mesh& mesh, const std::vector<glm::vec3>& points, double distance,
                       size_t* removed, const FaceTest& keep_unsupported) {
  if (points.empty() || distance <= 0) Fail("trimming needs points and a positive distance");
  const float cell = float(distance);
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  grid.reserve(points.size() / 4);
  for (size_t i = 0; i < points.size(); ++i) {
    grid[CellKey(glm::ivec3(glm::floor(points[i] / cell)))].push_back(uint32_t(i));
  }
  std::vector<uint8_t> keep(mesh.faces.size(), 0);
  const float d2 = cell * cell;
  tbb::parallel_for(size_t(0), mesh.faces.size(), [&](size_t f) {
    const glm::uvec3& t = mesh.faces[f];
    const glm::vec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0f;
    const glm::ivec3 base(glm::floor(c / cell));
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(CellKey(base + glm::ivec3(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (uint32_t i : it->second) {
            const glm::vec3 d = points[i] - c;
            if (glm::dot(d, d) <= d2) {
              keep[f] = 1;
              return;
            }
          }
        }
      }
    }
    if (!keep_unsupported) return;
    const glm::vec3 n = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                   mesh.positions[t[2]] - mesh.positions[t[0]]);
    const float length = glm::length(n);
    if (length > 0 && keep_unsupported(c, n / length)) keep[f] = 1;
  });
  if (removed) *removed = size_t(std::count(keep.begin(), keep.end(), 0));
  return SubsetFaces(mesh, keep);
}

Mesh KeepLargestComponents(const Mesh& mesh, double min_ratio, size_t* removed_faces) {
  UnionFind uf(mesh.positions.size());
  for (const glm::uvec3& f : mesh.faces) {
    uf.Join(f[0], f[1]);
    uf.Join(f[1], f[2]);
  }
  std::unordered_map<uint32_t, double> area;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const glm::uvec3& t = mesh.faces[f];
    area[uf.Find(t[0])] +=
        0.5 * glm::length(glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                     mesh.positions[t[2]] - mesh.positions[t[0]]));
  }
  if (area.empty()) Fail("the reconstructed surface is empty");
  const double largest = std::max_element(area.begin(), area.end(), [](auto& a, auto& b) {
                           return a.second < b.second;
                         })->second;
  std::vector<uint8_t> keep(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    keep[f] = area[uf.Find(mesh.faces[f][0])] >= min_ratio * largest;
  }
  if (removed_faces) *removed_faces = size_t(std::count(keep.begin(), keep.end(), 0));
  return SubsetFaces(mesh, keep);
}

size_t CountBoundaryEdges(const Mesh& mesh) {
  std::unordered_set<uint64_t> directed;
  directed.reserve(mesh.faces.size() * 3);
  for (const glm::uvec3& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) directed.insert(EdgeKey(f[k], f[(k + 1) % 3]));
  }
  size_t boundary = 0;
  for (uint64_t e : directed) {
    if (!directed.count(EdgeKey(uint32_t(e & 0xFFFFFFFF), uint32_t(e >> 32)))) ++boundary;
  }
  return boundary;
}

size_t FillSmallHoles(Mesh* mesh, size_t max_edges, size_t* left) {
  std::unordered_set<uint64_t> directed;
  for (const glm::uvec3& f : mesh->faces) {
    for (int k = 0; k < 3; ++k) directed.insert(EdgeKey(f[k], f[(k + 1) % 3]));
  }
  // Boundary half-edges a->b (their twin b->a is missing), indexed by their start vertex.
  std::unordered_map<uint32_t, std::vector<uint32_t>> next;
  for (uint64_t e : directed) {
    const uint32_t a = uint32_t(e >> 32), b = uint32_t(e & 0xFFFFFFFF);
    if (!directed.count(EdgeKey(b, a))) next[a].push_back(b);
  }
  std::unordered_set<uint64_t> used;
  size_t filled = 0, open = 0;
  for (auto& [start, outs] : next) {
    for (uint32_t first : outs) {
      if (used.count(EdgeKey(start, first))) continue;
      std::vector<uint32_t> loop = {start};
      uint32_t a = start, b = first;
      bool closed = false, ambiguous = false;
      // Walk the whole loop (marking its edges) even when it is too large to fill.
      while (loop.size() <= next.size() + 1) {
        if (!used.insert(EdgeKey(a, b)).second) break;
        if (b == start) {
          closed = true;
          break;
        }
        loop.push_back(b);
        const auto it = next.find(b);
        if (it == next.end()) break;
        if (it->second.size() != 1) ambiguous = true;  // a non-manifold vertex on the loop
        a = b;
        b = it->second[0];
      }
      if (!closed || ambiguous || loop.size() > max_edges || loop.size() < 3) {
        ++open;
        continue;
      }
      // Fan around the centroid; the hole's half-edges a->b become faces (b, a, centre).
      glm::vec3 centre(0.0f);
      for (uint32_t v : loop) centre += mesh->positions[v];
      centre /= float(loop.size());
      const uint32_t c = uint32_t(mesh->positions.size());
      mesh->positions.push_back(centre);
      for (size_t i = 0; i < loop.size(); ++i) {
        const uint32_t va = loop[i], vb = loop[(i + 1) % loop.size()];
        mesh->faces.push_back({vb, va, c});
        if (mesh->HasUVs()) mesh->corner_uvs.insert(mesh->corner_uvs.end(), 3, glm::vec2(0.0f));
      }
      ++filled;
    }
  }
  mesh->ComputeNormals();
  if (left) *left = open;
  return filled;
}

Mesh DecimateMesh(const Mesh& mesh, size_t target_faces) {
  using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  OmMesh om;
  std::vector<OmMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (const glm::vec3& p : mesh.positions) handles.push_back(om.add_vertex({p.x, p.y, p.z}));
  for (const glm::uvec3& f : mesh.faces) {
    om.add_face(handles[f[0]], handles[f[1]], handles[f[2]]);  // non-manifold faces are refused
  }
  om.request_face_normals();
  om.update_face_normals();
  using Decimater = OpenMesh::Decimater::DecimaterT<OmMesh>;
  Decimater decimater(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  decimater.add(quadric);
  decimater.add(flipping);
  decimater.module(quadric).unset_max_err();
  decimater.module(flipping).set_max_normal_deviation(60.0);
  if (!decimater.initialize()) Fail("OpenMesh's decimater did not initialise");
  decimater.decimate_to_faces(0, target_faces);
  om.garbage_collection();
  Mesh out;
  out.positions.reserve(om.n_vertices());
  for (const auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    out.positions.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto fh : om.faces()) {
    glm::uvec3 face;
    int k = 0;
    for (const auto vh : om.fv_range(fh)) face[k++] = uint32_t(vh.idx());
    out.faces.push_back(face);
  }
  out.ComputeNormals();
  return out;
}

}  // namespace relume
