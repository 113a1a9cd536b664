// Writes a triangle mesh as binary PLY with per-vertex `u v` (what OpenMesh's PLY reader, and
// so relume::ReadMesh, understands; OpenMesh 9 reads no per-face texcoords). A vertex used by
// several UV charts is written once per chart, so seams keep their own UVs; the geometry is
// unchanged, and mesh.obj beside it keeps the shared vertices.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "relume/mesh.h"

namespace relume {

void WriteMeshPly(const std::filesystem::path& path, const Mesh& mesh);

// Binary little-endian PLY of triangles, written atomically: `vertex_properties` are the
// header's property lines of a vertex ("property float x\n..."), `vertex_data` the packed
// vertices in that layout, `faces` indices into them.
void WriteTrianglePly(const std::filesystem::path& path, const std::string& comment,
                      const std::string& vertex_properties, size_t vertex_count,
                      const std::vector<char>& vertex_data, const std::vector<glm::uvec3>& faces);

}  // namespace relume
