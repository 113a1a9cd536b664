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
  std::string properties = "property float x\nproperty float y\nproperty float z\n";
  if (mesh.HasUVs()) properties += "property float u\nproperty float v\n";
  std::vector<char> data;
  data.reserve(vertices.size() * (mesh.HasUVs() ? 20 : 12));
  for (const auto& [v, uv] : vertices) {
    const char* p = reinterpret_cast<const char*>(&mesh.positions[v]);
    data.insert(data.end(), p, p + 12);
    if (mesh.HasUVs()) {
      const char* t = reinterpret_cast<const char*>(&uv);
      data.insert(data.end(), t, t + 8);
    }
  }
  std::vector<glm::uvec3> faces(mesh.faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    faces[f] = {corner_vertex[3 * f], corner_vertex[3 * f + 1], corner_vertex[3 * f + 2]};
  }
  WriteTrianglePly(path, "relume mesh, metres", properties, vertices.size(), data, faces);
}

void WriteTrianglePly(const std::filesystem::path& path, const std::string& comment,
                      const std::string& vertex_properties, size_t vertex_count,
                      const std::vector<char>& vertex_data, const std::vector<glm::uvec3>& faces) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment " + comment + "\n";
  header += "element vertex " + std::to_string(vertex_count) + "\n" + vertex_properties;
  header += "element face " + std::to_string(faces.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  std::vector<char> data(header.begin(), header.end());
  data.reserve(data.size() + vertex_data.size() + 13 * faces.size());
  data.insert(data.end(), vertex_data.begin(), vertex_data.end());
  for (const glm::uvec3& f : faces) {
    data.push_back(3);
    const char* c = reinterpret_cast<const char*>(&f);
    data.insert(data.end(), c, c + 12);
  }
  WriteFileAtomic(path, data.data(), data.size());
}

}  // namespace relume
