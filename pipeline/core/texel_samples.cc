#include "relume/texel_samples.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "relume/barycentric.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/image.h"
#include "relume/statistics.h"

namespace relume {
namespace {

template <typename T>
void Append(std::vector<uint8_t>* out, const T* data, size_t count) {
  const auto* p = reinterpret_cast<const uint8_t*>(data);
  out->insert(out->end(), p, p + sizeof(T) * count);
}

// Bounds-checked reader over a whole file's bytes.
class ByteReader {
 public:
  ByteReader(std::vector<uint8_t> bytes, std::string file)
      : bytes_(std::move(bytes)), file_(std::move(file)) {}
  template <typename T>
  void Read(T* out, size_t count) {
    const size_t need = sizeof(T) * count;
    if (count > bytes_.size() || need > bytes_.size() - offset_) {
      Fail("{}: truncated (needs {} more bytes at offset {})", file_, need, offset_);
    }
    if (need == 0) return;  // `out` may be an empty vector's null data(): memcpy(null) is UB
    std::memcpy(out, bytes_.data() + offset_, need);
    offset_ += need;
  }
  void ExpectEnd() const {
    if (offset_ != bytes_.size())
      Fail("{}: {} unexpected trailing bytes", file_, bytes_.size() - offset_);
  }
  const std::string& file() const { return file_; }
  size_t Remaining() const { return bytes_.size() - offset_; }

 private:
  std::vector<uint8_t> bytes_;
  std::string file_;
  size_t offset_ = 0;
};

constexpr char kAtlasMagic[8] = {'R', 'L', 'A', 'T', 'L', 'A', 'S', '1'};
constexpr char kStackMagic[8] = {'R', 'L', 'S', 'A', 'M', 'P', 'L', '3'};
// Version 2 flagged a clipped sample with 1, whichever channels clipped.
constexpr char kStackMagicV2[8] = {'R', 'L', 'S', 'A', 'M', 'P', 'L', '2'};
constexpr int kMaxResolution = 16384;

void ReadMagic(ByteReader* reader, const char (&magic)[8], const char* what) {
  char found[8];
  reader->Read(found, 8);
  if (std::memcmp(found, magic, 8) != 0) Fail("{}: not a relume {} file", reader->file(), what);
}

}  // namespace

int TexelAtlas::Lookup(int x, int y) const {
  if (x < 0 || y < 0 || x >= resolution || y >= resolution) return -1;
  return index_of_texel[size_t(y) * resolution + x];
}

TexelAtlas RasterizeAtlas(const Mesh& mesh, int resolution) {
  if (!mesh.HasUVs()) Fail("the mesh has no UV coordinates to build a texel atlas on");
  if (resolution < 8 || resolution > kMaxResolution) {
    Fail("atlas resolution {} is out of range [8, {}]", resolution, kMaxResolution);
  }
  const size_t n = size_t(resolution) * resolution;
  const UvCoverage cover =
      RasterizeUvTriangles(mesh.FaceCount(), resolution, [&](size_t f, int corner) {
        return UvToTexel(mesh.corner_uvs[3 * f + size_t(corner)], resolution);
      });
  const std::vector<int64_t>& face_of = cover.face;
  const std::vector<glm::vec3>& bary = cover.bary;
  const std::vector<uint8_t>& inside = cover.inside;

  TexelAtlas atlas;
  atlas.resolution = resolution;
  atlas.index_of_texel.assign(n, -1);
  for (size_t t = 0; t < n; ++t) {
    if (face_of[t] < 0) continue;
    atlas.index_of_texel[t] = int32_t(atlas.positions.size());
    atlas.texel_of_index.push_back(uint32_t(t));
    const float u = bary[t].y, v = bary[t].z;
    atlas.positions.push_back(mesh.PositionAt(face_of[t], u, v));
    atlas.normals.push_back(mesh.NormalAt(face_of[t], u, v));
    atlas.inside.push_back(inside[t]);
  }
  if (atlas.Count() == 0) Fail("the mesh's UVs cover no texel at resolution {}", resolution);
  return atlas;
}

void WriteAtlas(const std::filesystem::path& path, const TexelAtlas& atlas) {
  std::vector<uint8_t> out;
  Append(&out, kAtlasMagic, 8);
  const uint32_t resolution = uint32_t(atlas.resolution);
  const uint64_t count = atlas.Count();
  Append(&out, &resolution, 1);
  Append(&out, &count, 1);
  Append(&out, atlas.texel_of_index.data(), count);
  Append(&out, atlas.positions.data(), count);
  Append(&out, atlas.normals.data(), count);
  Append(&out, atlas.inside.data(), count);
  WriteFileAtomic(path, out.data(), out.size());
}

TexelAtlas ReadAtlas(const std::filesystem::path& path) {
  ByteReader reader(ReadBinaryFile(path), path.string());
  ReadMagic(&reader, kAtlasMagic, "texel atlas");
  uint32_t resolution = 0;
  uint64_t count = 0;
  reader.Read(&resolution, 1);
  reader.Read(&count, 1);
  if (resolution < 1 || resolution > uint32_t(kMaxResolution) ||
      count > uint64_t(resolution) * resolution) {
    Fail("{}: implausible atlas header (resolution {}, {} texels)", path.string(), resolution,
         count);
  }
  if (count * (sizeof(uint32_t) + 2 * sizeof(glm::vec3) + 1) != reader.Remaining()) {
    Fail("{}: size does not match its header ({} texels)", path.string(), count);
  }
  TexelAtlas atlas;
  atlas.resolution = int(resolution);
  atlas.texel_of_index.resize(count);
  atlas.positions.resize(count);
  atlas.normals.resize(count);
  atlas.inside.resize(count);
  reader.Read(atlas.texel_of_index.data(), count);
  reader.Read(atlas.positions.data(), count);
  reader.Read(atlas.normals.data(), count);
  reader.Read(atlas.inside.data(), count);
  reader.ExpectEnd();
  atlas.index_of_texel.assign(size_t(resolution) * resolution, -1);
  for (size_t i = 0; i < count; ++i) {
    const uint32_t t = atlas.texel_of_index[i];
    if (t >= atlas.index_of_texel.size() || atlas.index_of_texel[t] >= 0) {
      Fail("{}: texel index {} is out of range or repeated", path.string(), t);
    }
    if (!std::isfinite(atlas.positions[i].x + atlas.positions[i].y + atlas.positions[i].z +
                       atlas.normals[i].x + atlas.normals[i].y + atlas.normals[i].z)) {
      Fail("{}: texel {} holds a non-finite position or normal", path.string(), i);
    }
    atlas.index_of_texel[t] = int32_t(i);
  }
  return atlas;
}

void WriteSampleStack(const std::filesystem::path& path, const SampleStack& stack) {
  std::vector<uint8_t> out;
  out.reserve(32 + stack.offsets.size() * 8 + stack.obs.size() * sizeof(Observation));
  Append(&out, kStackMagic, 8);
  const uint64_t texels = stack.TexelCount(), count = stack.obs.size();
  Append(&out, &texels, 1);
  Append(&out, &count, 1);
  Append(&out, stack.offsets.data(), stack.offsets.size());
  Append(&out, stack.obs.data(), count);
  WriteFileAtomic(path, out.data(), out.size());
}

SampleStack ReadSampleStack(const std::filesystem::path& path, size_t expected_texels,
                            uint32_t photo_count) {
  static_assert(sizeof(Observation) == 20, "Observation is stored as 20 bytes");
  ByteReader reader(ReadBinaryFile(path), path.string());
  char magic[8];
  reader.Read(magic, 8);
  const bool version2 = std::memcmp(magic, kStackMagicV2, 8) == 0;
  if (!version2 && std::memcmp(magic, kStackMagic, 8) != 0) {
    Fail("{}: not a relume sample stack file", path.string());
  }
  uint64_t texels = 0, count = 0;
  reader.Read(&texels, 1);
  reader.Read(&count, 1);
  if (texels != expected_texels) {
    Fail("{}: holds {} texels, the atlas has {}", path.string(), texels, expected_texels);
  }
  if (count > reader.Remaining() ||
      (texels + 1) * sizeof(uint64_t) + count * sizeof(Observation) != reader.Remaining()) {
    Fail("{}: size does not match its header ({} texels, {} samples)", path.string(), texels,
         count);
  }
  SampleStack stack;
  stack.offsets.resize(texels + 1);
  reader.Read(stack.offsets.data(), stack.offsets.size());
  if (stack.offsets.front() != 0 || stack.offsets.back() != count) {
    Fail("{}: offsets do not match the sample count", path.string());
  }
  for (size_t i = 1; i < stack.offsets.size(); ++i) {
    if (stack.offsets[i] < stack.offsets[i - 1]) Fail("{}: offsets decrease", path.string());
  }
  stack.obs.resize(count);
  reader.Read(stack.obs.data(), count);
  reader.ExpectEnd();
  const uint32_t max_flag = version2 ? 1 : kAllChannelsClipped;
  for (Observation& o : stack.obs) {
    if (o.photo >= photo_count) Fail("{}: photo index {} out of range", path.string(), o.photo);
    if (o.saturated > max_flag) Fail("{}: bad saturation flag", path.string());
    if (version2 && o.saturated) o.saturated = kAllChannelsClipped;
    if (!std::isfinite(o.radiance.x + o.radiance.y + o.radiance.z)) {
      Fail("{}: non-finite sample", path.string());
    }
  }
  return stack;
}

// The size of a texel on the object: the median 3D distance between the surface points of
// texels side by side in the atlas (charts are packed at one scale; a sample of them suffices).
float TexelSpacing(const TexelAtlas& atlas) {
  const int res = atlas.resolution;
  std::vector<double> spacing;
  for (size_t t = 0; t < atlas.Count(); t += 7) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int k = atlas.Lookup(int(texel % res) + 1, int(texel / res));
    if (k >= 0) spacing.push_back(glm::distance(atlas.positions[t], atlas.positions[size_t(k)]));
  }
  return spacing.empty() ? 0.0f : float(Median(std::move(spacing)));
}

bool SameStretchOfSurface(const TexelAtlas& atlas, size_t t, size_t k, float atlas_distance,
                          float spacing) {
  const float reach = spacing * (1.0f + 2.0f * atlas_distance);
  return glm::distance(atlas.positions[k], atlas.positions[t]) <= reach &&
         glm::dot(atlas.normals[k], atlas.normals[t]) >= 0.5f;
}

}  // namespace relume
