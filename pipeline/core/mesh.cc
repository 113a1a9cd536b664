// Triangle meshes: a fast OBJ reader (std::from_chars over the whole file in memory) that keeps
// every face corner's vt/vn, PLY through OpenMesh, and an OBJ writer.
#include "relume/mesh.h"

// OpenMesh requires its IO header before the mesh kernel.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <string>
#include <string_view>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

bool Finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool Finite(const glm::vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// OBJ reader state. Lines are views into the file buffer; errors name the file and line.
class ObjParser {
 public:
  explicit ObjParser(const fs::path& path) : path_(path) {}

  Mesh Parse(std::string_view text) {
    const char* p = text.data();
    const char* const end = p + text.size();
    while (p < end) {
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', end - p));
      if (!eol) eol = end;
      ++line_;
      ParseLine(p, eol);
      p = eol + 1;
    }
    if (mesh_.faces.empty()) Fail("mesh {}: no faces (empty mesh)", path_.string());
    if (!all_faces_have_vn_) mesh_.ComputeNormals();
    return std::move(mesh_);
  }

 private:
  struct Corner {
    uint32_t v;
    int64_t vt = -1, vn = -1;
  };

  [[noreturn]] void LineError(std::string_view what) const {
    Fail("mesh {} line {}: {}", path_.string(), line_, what);
  }

  static const char* SkipSpace(const char* p, const char* eol) {
    while (p < eol && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    return p;
  }

  float ParseFloat(const char*& p, const char* eol) const {
    p = SkipSpace(p, eol);
    if (p < eol && *p == '+') ++p;  // from_chars refuses a leading '+'
    float value;
    const auto [next, ec] = std::from_chars(p, eol, value);
    if (ec != std::errc()) LineError("expected a number");
    if (!std::isfinite(value)) LineError("non-finite (NaN or infinite) value");
    p = next;
    return value;
  }

  // Resolves a 1-based (or negative, relative) OBJ index against `count` defined elements.
  uint32_t ParseIndex(const char*& p, const char* eol, size_t count, const char* kind) const {
    int64_t index;
    const auto [next, ec] = std::from_chars(p, eol, index);
    if (ec != std::errc()) LineError(fmt::format("malformed {} index in face", kind));
    p = next;
    const int64_t resolved = index > 0 ? index - 1 : int64_t(count) + index;
    if (index == 0 || resolved < 0 || resolved >= int64_t(count)) {
      LineError(fmt::format("{} index {} out of range ({} defined)", kind, index, count));
    }
    return uint32_t(resolved);
  }

  void ParseLine(const char* p, const char* eol) {
    p = SkipSpace(p, eol);
    if (p == eol || *p == '#') return;
    const char* key_end = p;
    while (key_end < eol && *key_end != ' ' && *key_end != '\t' && *key_end != '\r') ++key_end;
    const std::string_view key(p, key_end - p);
    p = key_end;
    if (key == "v") {
      const float x = ParseFloat(p, eol), y = ParseFloat(p, eol), z = ParseFloat(p, eol);
      mesh_.positions.emplace_back(x, y, z);  // optional w / vertex colours ignored
    } else if (key == "vt") {
      const float u = ParseFloat(p, eol), v = ParseFloat(p, eol);
      uvs_.emplace_back(u, v);
    } else if (key == "vn") {
      const float x = ParseFloat(p, eol), y = ParseFloat(p, eol), z = ParseFloat(p, eol);
      normals_.emplace_back(x, y, z);
    } else if (key == "f") {
      ParseFace(p, eol);
    }
    // o, g, s, usemtl, mtllib, l, p and unknown statements carry nothing relume needs.
  }

  void ParseFace(const char* p, const char* eol) {
    corners_.clear();
    while (true) {
      p = SkipSpace(p, eol);
      if (p == eol) break;
      Corner corner;
      corner.v = ParseIndex(p, eol, mesh_.positions.size(), "vertex");
      if (p < eol && *p == '/') {
        ++p;
        if (p < eol && *p != '/') corner.vt = ParseIndex(p, eol, uvs_.size(), "texture");
        if (p < eol && *p == '/') {
          ++p;
          corner.vn = ParseIndex(p, eol, normals_.size(), "normal");
        }
      }
      if (p < eol && *p != ' ' && *p != '\t' && *p != '\r') LineError("malformed face corner");
      corners_.push_back(corner);
    }
    if (corners_.size() < 3) LineError("face with fewer than 3 corners");
    const bool has_vt = corners_[0].vt >= 0, has_vn = corners_[0].vn >= 0;
    for (const Corner& c : corners_) {
      if ((c.vt >= 0) != has_vt || (c.vn >= 0) != has_vn) {
        LineError("face mixes corners with and without vt/vn");
      }
    }
    if (mesh_.faces.empty()) {
      faces_have_vt_ = has_vt;
    } else if (has_vt != faces_have_vt_) {
      LineError(has_vt ? "face has texture coordinates but earlier faces have none"
                       : "face has no texture coordinates but earlier faces have them");
    }
    all_faces_have_vn_ = all_faces_have_vn_ && has_vn;
    // Fan triangulation keeps each corner's own vt / vn (UV seams survive).
    for (size_t i = 1; i + 1 < corners_.size(); ++i) {
      const Corner* tri[3] = {&corners_[0], &corners_[i], &corners_[i + 1]};
      mesh_.faces.emplace_back(tri[0]->v, tri[1]->v, tri[2]->v);
      for (const Corner* c : tri) {
        if (has_vt) mesh_.corner_uvs.push_back(uvs_[c->vt]);
        if (has_vn) mesh_.corner_normals.push_back(normals_[c->vn]);
        if (!has_vn) mesh_.corner_normals.emplace_back(0.0f);  // replaced by ComputeNormals
      }
    }
  }

  const fs::path& path_;
  size_t line_ = 0;
  Mesh mesh_;
  std::vector<glm::vec2> uvs_;
  std::vector<glm::vec3> normals_;
  std::vector<Corner> corners_;
  bool faces_have_vt_ = false;
  bool all_faces_have_vn_ = true;
};

Mesh ReadPly(const fs::path& path) {
  using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  OmMesh om;
  om.request_vertex_normals();
  om.request_vertex_texcoords2D();
  om.request_halfedge_texcoords2D();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal |
                                  OpenMesh::IO::Options::VertexTexCoord |
                                  OpenMesh::IO::Options::FaceTexCoord;
  if (!OpenMesh::IO::read_mesh(om, path.string(), options)) {
    Fail("mesh {}: OpenMesh cannot read this PLY file", path.string());
  }
  Mesh mesh;
  mesh.positions.reserve(om.n_vertices());
  for (const auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    mesh.positions.emplace_back(p[0], p[1], p[2]);
  }
  const bool vertex_uvs = options.vertex_has_texcoord();
  const bool corner_uvs = !vertex_uvs && options.face_has_texcoord();
  const bool normals = options.vertex_has_normal();
  mesh.faces.reserve(om.n_faces());
  for (const auto fh : om.faces()) {
    glm::uvec3 face;
    int k = 0;
    for (const auto heh : om.fh_range(fh)) {
      if (k == 3) Fail("mesh {}: OpenMesh returned a non-triangle face", path.string());
      const auto vh = om.to_vertex_handle(heh);
      face[k++] = uint32_t(vh.idx());
      if (vertex_uvs || corner_uvs) {
        const auto& t = vertex_uvs ? om.texcoord2D(vh) : om.texcoord2D(heh);
        mesh.corner_uvs.emplace_back(t[0], t[1]);
      }
      if (normals) {
        const auto& n = om.normal(vh);
        mesh.corner_normals.emplace_back(n[0], n[1], n[2]);
      }
    }
    if (k != 3) Fail("mesh {}: OpenMesh returned a non-triangle face", path.string());
    mesh.faces.push_back(face);
  }
  if (mesh.faces.empty()) Fail("mesh {}: no faces (empty mesh)", path.string());
  if (!normals) mesh.ComputeNormals();
  return mesh;
}

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

void Mesh::ComputeNormals() {
  // Angle weighting makes the result independent of how a surface is triangulated.
  std::vector<glm::vec3> vertex_normals(positions.size(), glm::vec3(0.0f));
  for (const glm::uvec3& f : faces) {
    const glm::vec3 p[3] = {positions[f[0]], positions[f[1]], positions[f[2]]};
    const glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const float length = glm::length(n);
    if (!(length > 0.0f)) continue;  // degenerate: no direction to contribute
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const float la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.0f && lb > 0.0f)) continue;
      const float angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
      vertex_normals[f[k]] += n * (angle / length);
    }
  }
  corner_normals.resize(faces.size() * 3);
  for (size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 n = vertex_normals[faces[i][k]];
      const float length = glm::length(n);
      corner_normals[3 * i + k] = length > 0.0f ? n / length : FaceNormal(i);
    }
  }
}

bool Mesh::Bounds(glm::vec3* lo, glm::vec3* hi) const {
  if (positions.empty()) return false;
  *lo = *hi = positions.front();
  for (const glm::vec3& p : positions) {
    *lo = glm::min(*lo, p);
    *hi = glm::max(*hi, p);
  }
  return true;
}

glm::vec3 Mesh::FaceNormal(size_t face) const {
  const glm::uvec3& f = faces[face];
  const glm::vec3 n =
      glm::cross(positions[f[1]] - positions[f[0]], positions[f[2]] - positions[f[0]]);
  const float length = glm::length(n);
  return length > 0.0f ? n / length : glm::vec3(0.0f, 0.0f, 1.0f);  // degenerate: arbitrary
}

glm::vec3 Mesh::PositionAt(size_t face, float u, float v) const {
  const glm::uvec3& f = faces[face];
  return (1.0f - u - v) * positions[f[0]] + u * positions[f[1]] + v * positions[f[2]];
}

glm::vec3 Mesh::NormalAt(size_t face, float u, float v) const {
  if (corner_normals.size() != faces.size() * 3) return FaceNormal(face);
  const glm::vec3* n = &corner_normals[3 * face];
  const glm::vec3 sum = (1.0f - u - v) * n[0] + u * n[1] + v * n[2];
  const float length = glm::length(sum);
  return length > 0.0f ? sum / length : FaceNormal(face);
}

glm::vec2 Mesh::UvAt(size_t face, float u, float v) const {
  if (!HasUVs()) return glm::vec2(0.0f);
  const glm::vec2* t = &corner_uvs[3 * face];
  return (1.0f - u - v) * t[0] + u * t[1] + v * t[2];
}

void Mesh::Check(const std::string& what) const {
  const size_t corners = faces.size() * 3;
  if (!corner_uvs.empty() && corner_uvs.size() != corners) {
    Fail("mesh {}: {} corner UVs for {} faces (need 3 per face)", what, corner_uvs.size(),
         faces.size());
  }
  if (!corner_normals.empty() && corner_normals.size() != corners) {
    Fail("mesh {}: {} corner normals for {} faces (need 3 per face)", what, corner_normals.size(),
         faces.size());
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!Finite(positions[i])) Fail("mesh {}: vertex {} is not finite", what, i);
  }
  for (size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (faces[i][k] >= positions.size()) {
        Fail("mesh {}: face {} uses vertex {} but there are {} vertices", what, i, faces[i][k],
             positions.size());
      }
    }
  }
  for (size_t i = 0; i < corner_uvs.size(); ++i) {
    if (!Finite(corner_uvs[i])) Fail("mesh {}: UV of corner {} is not finite", what, i);
  }
  for (size_t i = 0; i < corner_normals.size(); ++i) {
    if (!Finite(corner_normals[i])) Fail("mesh {}: normal of corner {} is not finite", what, i);
  }
}

namespace {

Mesh ReadMeshUnchecked(const fs::path& path) {
  const std::string ext = LowerExtension(path);
  if (ext != ".obj" && ext != ".ply") {
    Fail("mesh {}: unsupported format '{}' (use .obj or .ply)", path.string(), ext);
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) Fail("mesh {}: file does not exist", path.string());
  Mesh mesh;
  if (ext == ".obj") {
    const std::vector<uint8_t> bytes = ReadBinaryFile(path);
    mesh = ObjParser(path).Parse(
        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } else {
    mesh = ReadPly(path);
  }
  return mesh;
}

}  // namespace

Mesh ReadMesh(const fs::path& path) {
  Mesh mesh = ReadMeshUnchecked(path);
  mesh.Check(path.string());
  return mesh;
}

Mesh ReadMeshDroppingNonFinite(const fs::path& path, size_t* dropped) {
  Mesh mesh = ReadMeshUnchecked(path);
  constexpr uint32_t kGone = ~0u;
  std::vector<uint32_t> remap(mesh.positions.size(), kGone);
  std::vector<glm::vec3> kept;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!Finite(mesh.positions[i])) continue;
    remap[i] = uint32_t(kept.size());
    kept.push_back(mesh.positions[i]);
  }
  const size_t removed = mesh.positions.size() - kept.size();
  if (dropped != nullptr) *dropped = removed;
  if (removed == 0) {
    mesh.Check(path.string());
    return mesh;
  }
  Mesh out;
  out.positions = std::move(kept);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    glm::uvec3 face;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.faces[f][k];
      if (v >= remap.size()) {
        Fail("mesh {}: face {} uses vertex {} but there are {} vertices", path.string(), f, v,
             remap.size());
      }
      face[k] = remap[v];
    }
    if (face[0] == kGone || face[1] == kGone || face[2] == kGone) continue;
    out.faces.push_back(face);
    if (mesh.HasUVs()) {
      for (int k = 0; k < 3; ++k) out.corner_uvs.push_back(mesh.corner_uvs[3 * f + k]);
    }
  }
  // The normals beside a removed vertex were averaged with its faces: computed again.
  out.ComputeNormals();
  out.Check(path.string());
  return out;
}

void WriteMeshObj(const fs::path& path, const Mesh& mesh) {
  mesh.Check(path.string());
  const bool uvs = mesh.HasUVs();
  const bool normals = mesh.corner_normals.size() == mesh.faces.size() * 3;
  fmt::memory_buffer out;
  auto it = std::back_inserter(out);
  fmt::format_to(it, "# relume mesh: {} vertices, {} faces\n", mesh.positions.size(),
                 mesh.faces.size());
  for (const glm::vec3& p : mesh.positions) {
    fmt::format_to(it, "v {:.7g} {:.7g} {:.7g}\n", p.x, p.y, p.z);
  }
  for (const glm::vec2& t : mesh.corner_uvs) fmt::format_to(it, "vt {:.7g} {:.7g}\n", t.x, t.y);
  if (normals) {
    for (const glm::vec3& n : mesh.corner_normals) {
      fmt::format_to(it, "vn {:.7g} {:.7g} {:.7g}\n", n.x, n.y, n.z);
    }
  }
  // Corner c of the file (1-based) owns vt c and vn c, so seams and creases are kept.
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    fmt::format_to(it, "f");
    for (int k = 0; k < 3; ++k) {
      const size_t v = mesh.faces[i][k] + 1, c = 3 * i + k + 1;
      if (uvs && normals) {
        fmt::format_to(it, " {}/{}/{}", v, c, c);
      } else if (uvs) {
        fmt::format_to(it, " {}/{}", v, c);
      } else if (normals) {
        fmt::format_to(it, " {}//{}", v, c);
      } else {
        fmt::format_to(it, " {}", v);
      }
    }
    fmt::format_to(it, "\n");
  }
  WriteFileAtomic(path, out.data(), out.size());
}

}  // namespace relume
