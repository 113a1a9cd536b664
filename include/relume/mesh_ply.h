// Writes a triangle mesh as binary PLY with per-vertex `u v` (what OpenMesh's PLY reader, and
// so relume::ReadMesh, understands; OpenMesh 9 reads no per-face texcoords). A vertex used by
// several UV charts is written once per chart, so seams keep their own UVs; the geometry is
// unchanged, and mesh.obj beside it keeps the shared vertices.
#pragma once

#include <filesystem>

#include "relume/mesh.h"

namespace relume {

void WriteMeshPly(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace relume
