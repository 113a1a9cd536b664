#include "relume/mesh_ply.h"

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "relume/files.h"

namespace relume {

void WriteMeshPly(const std::filesystem::path& path, const Mesh& mesh) {
  // One output vertex per distinct (vertex, uv) pair.
  std::vector<uint32_t> corner_vertex(3 * mesh.faces.size());
  std::vector<std::pair<uint32_t, glm::vec2>> vertices;
  if (mesh.HasUVs()) {
    std::map<std::tuple<uint32_t, float, float>, uint32_t> index;
    for (size_t c = 0; c < corner_vertex.size(); ++c) {
      const uint32_t v = mesh.faces[c / 3][c % 3];
      const glm::vec2 uv = mesh.corner_uvs[c];
      const auto [it, added] = index.try_emplace({v, uv.x, uv.y}, uint32_t(vertices.size()));
      if (added) vertices.push_back({v, uv});
      corner_vertex[c] = it->second;
    }
  } else {
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) vertices.push_back({v, glm::vec2(0)});
    for (size_t c = 0; c < corner_vertex.size(); ++c) corner_vertex[c] = mesh.faces[c / 3][c % 3];
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment relume mesh, metres\n";
  header += "element vertex " + std::to_string(vertices.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (mesh.HasUVs()) header += "property float u\nproperty float v\n";
  header += "element face " + std::to_string(mesh.faces.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  std::vector<char> data(header.begin(), header.end());
  auto put = [&](const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    data.insert(data.end(), c, c + n);
  };
  for (const auto& [v, uv] : vertices) {
    put(&mesh.positions[v], 12);
    if (mesh.HasUVs()) put(&uv, 8);
  }
  const uint8_t three = 3;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    put(&three, 1);
    put(&corner_vertex[3 * f], 12);
  }
  WriteFileAtomic(path, data.data(), data.size());
}

}  // namespace relume
