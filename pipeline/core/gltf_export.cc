#include "relume/gltf_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "relume/tangent_space.h"

namespace relume {

namespace fs = std::filesystem;

namespace {

constexpr float kDielectricF0 = 0.04f;  // glTF's F0 for ior 1.5

float Finite(float v) { return std::isfinite(v) ? v : 0.0f; }
glm::vec3 Finite(const glm::vec3& v) { return {Finite(v.x), Finite(v.y), Finite(v.z)}; }

float Smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

bool Covered(const TexelAtlas& atlas, int x, int y) { return atlas.Lookup(x, y) >= 0; }

void CheckMapSize(const Image& image, const TexelAtlas& atlas, const char* what, int channels) {
  if (image.width != atlas.resolution || image.height != atlas.resolution ||
      image.channels < channels) {
    Fail("bundle map {} is {}x{}x{}, the atlas is {}x{}", what, image.width, image.height,
         image.channels, atlas.resolution, atlas.resolution);
  }
}

// Appends little-endian values and keeps bufferViews 4-byte aligned.
class BinWriter {
 public:
  size_t Align() {
    while (data_.size() % 4) data_.push_back(0);
    return data_.size();
  }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) data_.push_back(uint8_t(v >> (8 * i)));
  }
  void F32(float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    U32(v);
  }
  void Bytes(const std::vector<uint8_t>& b) { data_.insert(data_.end(), b.begin(), b.end()); }
  size_t Size() const { return data_.size(); }
  std::vector<uint8_t>& Data() { return data_; }

 private:
  std::vector<uint8_t> data_;
};

// A mesh with one vertex per distinct (position, uv, normal) corner.
using CornerMesh = IndexedMesh;

CornerMesh DedupeCorners(const Mesh& input) {
  if (!input.HasUVs()) Fail("the bundle's mesh has no UVs");
  Mesh mesh = input;
  if (mesh.corner_normals.size() != mesh.faces.size() * 3) mesh.ComputeNormals();
  CornerMesh out;
  std::map<std::array<uint32_t, 6>, uint32_t> index_of;
  auto bits = [](float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    return v;
  };
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    glm::vec3 face_normal = mesh.FaceNormal(f);
    if (!(glm::length(face_normal) > 0.0f) || !std::isfinite(face_normal.x)) {
      face_normal = {0.0f, 0.0f, 1.0f};
    }
    for (int c = 0; c < 3; ++c) {
      const uint32_t vertex = mesh.faces[f][c];
      const glm::vec2 uv = mesh.corner_uvs[3 * f + c];
      glm::vec3 n = mesh.corner_normals[3 * f + c];
      const float len = glm::length(n);
      n = (std::isfinite(len) && len > 1e-8f) ? n / len : glm::normalize(face_normal);
      const std::array<uint32_t, 6> key = {vertex,    bits(uv.x), bits(uv.y),
                                           bits(n.x), bits(n.y),  bits(n.z)};
      auto [it, inserted] = index_of.emplace(key, uint32_t(out.positions.size()));
      if (inserted) {
        out.positions.push_back(mesh.positions[vertex]);
        out.normals.push_back(n);
        out.uvs.push_back(uv);
      }
      out.indices.push_back(it->second);
    }
  }
  return out;
}

// Covered texels that hold a fitted material: not those the fit left at its prior (confidence 0
// and a black diffuse albedo: no photo saw them), which are filled from their neighbours
// instead of being exported black.
std::vector<uint8_t> FittedTexels(const MaterialMaps& maps, const TexelAtlas& atlas) {
  const int r = atlas.resolution;
  const bool has_confidence = maps.confidence.width == r && maps.confidence.height == r;
  std::vector<uint8_t> known(size_t(r) * r, 0);
  for (int y = 0; y < r; ++y) {
    for (int x = 0; x < r; ++x) {
      if (!Covered(atlas, x, y)) continue;
      const float kd = glm::dot(Finite(maps.diffuse_albedo.Rgb(x, y)), glm::vec3(1.0f));
      const bool unseen = has_confidence && !(maps.confidence.At(x, y, 0) > 0.0f) && !(kd > 1e-6f);
      known[size_t(y) * r + x] = !unseen;
    }
  }
  return known;
}

std::string Stem(const fs::path& p) { return p.stem().string(); }

}  // namespace

void DilateAtlasImage(Image& image, const TexelAtlas& atlas, int passes) {
  std::vector<uint8_t> known(size_t(image.width) * image.height, 0);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) known[size_t(y) * image.width + x] = Covered(atlas, x, y);
  }
  DilateImage(image, known, passes);
}

void DilateImage(Image& image, const std::vector<uint8_t>& known, int passes) {
  const int w = image.width, h = image.height, ch = image.channels;
  if (known.size() != size_t(w) * h) Fail("dilation: mask size does not match the image");
  std::vector<uint8_t> filled = known;
  std::vector<double> mean(ch, 0.0);
  size_t count = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!filled[size_t(y) * w + x]) continue;
      for (int c = 0; c < ch; ++c) mean[c] += image.At(x, y, c);
      ++count;
    }
  }
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<std::pair<size_t, std::vector<float>>> updates;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (filled[size_t(y) * w + x]) continue;
        std::vector<float> sum(ch, 0.0f);
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h || !filled[size_t(ny) * w + nx]) continue;
            for (int c = 0; c < ch; ++c) sum[c] += image.At(nx, ny, c);
            ++n;
          }
        }
        if (n == 0) continue;
        for (float& s : sum) s /= float(n);
        updates.emplace_back(size_t(y) * w + x, std::move(sum));
      }
    }
    if (updates.empty()) break;
    for (auto& [i, value] : updates) {
      filled[i] = 1;
      for (int c = 0; c < ch; ++c) image.pixels[i * ch + c] = value[c];
    }
  }
  for (int c = 0; c < ch; ++c) mean[c] = count ? mean[c] / double(count) : 0.0;
  for (size_t i = 0; i < filled.size(); ++i) {
    if (filled[i]) continue;
    for (int c = 0; c < ch; ++c) image.pixels[i * ch + c] = float(mean[c]);
  }
}

PbrMaps ConvertToPbr(const MaterialMaps& maps, const TexelAtlas& atlas, int dilation_passes) {
  const int r = atlas.resolution;
  CheckMapSize(maps.diffuse_albedo, atlas, "diffuse_albedo", 3);
  CheckMapSize(maps.specular_f0, atlas, "specular_f0", 3);
  CheckMapSize(maps.ggx_alpha, atlas, "ggx_alpha", 1);
  PbrMaps out;
  out.base_color = Image(r, r, 3);
  out.metallic_roughness = Image(r, r, 3);
  Image dielectric_f0(r, r, 3, kDielectricF0);
  const std::vector<uint8_t> known = FittedTexels(maps, atlas);
  float max_ratio = 1.0f;
  for (int y = 0; y < r; ++y) {
    for (int x = 0; x < r; ++x) {
      if (!known[size_t(y) * r + x]) continue;
      const glm::vec3 kd = glm::clamp(Finite(maps.diffuse_albedo.Rgb(x, y)), 0.0f, 1.0f);
      const glm::vec3 f0 = glm::clamp(Finite(maps.specular_f0.Rgb(x, y)), 0.0f, 1.0f);
      const float alpha = std::clamp(Finite(maps.ggx_alpha.At(x, y, 0)), 0.0f, 1.0f);
      const float metallic = Smoothstep(0.15f, 0.25f, Luminance(f0));
      out.base_color.SetRgb(x, y, glm::mix(kd, f0, metallic));
      out.metallic_roughness.At(x, y, 1) = std::sqrt(alpha);
      out.metallic_roughness.At(x, y, 2) = metallic;
      if (metallic < 1.0f) {
        dielectric_f0.SetRgb(x, y, f0);
        for (int c = 0; c < 3; ++c) {
          if (std::abs(f0[c] - kDielectricF0) > 0.002f) out.needs_specular = true;
          max_ratio = std::max(max_ratio, f0[c] / kDielectricF0);
        }
      }
    }
  }
  DilateImage(out.base_color, known, dilation_passes);
  DilateImage(out.metallic_roughness, known, dilation_passes);
  if (out.needs_specular) {
    out.specular_color_factor = max_ratio;
    out.specular_color = dielectric_f0;
    for (float& v : out.specular_color.pixels) v /= kDielectricF0 * max_ratio;
    DilateImage(out.specular_color, known, dilation_passes);
  }
  return out;
}

std::vector<uint8_t> EncodePng(const Image& image, bool srgb) {
  if (image.Empty()) Fail("cannot encode an empty image as PNG");
  std::vector<uint8_t> pixels(image.pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    float v = std::clamp(Finite(image.pixels[i]), 0.0f, 1.0f);
    if (srgb) v = LinearToSrgb(v);
    pixels[i] = uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  }
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", srgb ? "sRGB" : "Linear");
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  auto output = OIIO::ImageOutput::create("png");
  if (!output || !output->supports("ioproxy") || !output->set_ioproxy(&proxy)) {
    Fail("PNG encoding: no in-memory PNG writer: {}", OIIO::geterror());
  }
  const bool ok = output->open("memory.png", spec) &&
                  output->write_image(OIIO::TypeDesc::UINT8, pixels.data()) && output->close();
  if (!ok) Fail("PNG encoding failed: {}", output->geterror());
  return std::vector<uint8_t>(buffer.begin(), buffer.end());
}

void WriteGlb(const fs::path& path, const Bundle& bundle) {
  const CornerMesh mesh = DedupeCorners(bundle.mesh);
  const PbrMaps pbr = ConvertToPbr(bundle.maps, bundle.atlas);
  const std::vector<glm::vec4> tangents = ComputeTangents(mesh);
  const Image normal_texture =
      TangentSpaceNormals(bundle.maps.normal, bundle.atlas, mesh, tangents);
  BinWriter bin;
  Json buffer_views = Json::array();
  auto view = [&](size_t offset, int target) {
    Json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bin.Size() - offset}};
    if (target) v["target"] = target;
    buffer_views.push_back(v);
    return int(buffer_views.size() - 1);
  };
  constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
  constexpr int kFloat = 5126, kUint32 = 5125;
  const size_t n = mesh.positions.size();
  Json accessors = Json::array();

  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  size_t offset = bin.Align();
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    bin.F32(p.x), bin.F32(p.y), bin.F32(p.z);
  }
  accessors.push_back({{"bufferView", view(offset, kArrayBuffer)},
                       {"componentType", kFloat},
                       {"count", n},
                       {"type", "VEC3"},
                       {"min", {lo.x, lo.y, lo.z}},
                       {"max", {hi.x, hi.y, hi.z}}});
  offset = bin.Align();
  for (const glm::vec3& v : mesh.normals) bin.F32(v.x), bin.F32(v.y), bin.F32(v.z);
  accessors.push_back({{"bufferView", view(offset, kArrayBuffer)},
                       {"componentType", kFloat},
                       {"count", n},
                       {"type", "VEC3"}});
  offset = bin.Align();
  for (const glm::vec4& t : tangents) bin.F32(t.x), bin.F32(t.y), bin.F32(t.z), bin.F32(t.w);
  accessors.push_back({{"bufferView", view(offset, kArrayBuffer)},
                       {"componentType", kFloat},
                       {"count", n},
                       {"type", "VEC4"}});
  offset = bin.Align();
  for (const glm::vec2& uv : mesh.uvs) bin.F32(uv.x), bin.F32(1.0f - uv.y);  // glTF: t down
  accessors.push_back({{"bufferView", view(offset, kArrayBuffer)},
                       {"componentType", kFloat},
                       {"count", n},
                       {"type", "VEC2"}});
  offset = bin.Align();
  for (uint32_t i : mesh.indices) bin.U32(i);
  accessors.push_back({{"bufferView", view(offset, kElementArrayBuffer)},
                       {"componentType", kUint32},
                       {"count", mesh.indices.size()},
                       {"type", "SCALAR"}});

  Json images = Json::array(), textures = Json::array();
  auto add_image = [&](const Image& image, bool srgb, const std::string& name) {
    offset = bin.Align();
    bin.Bytes(EncodePng(image, srgb));
    images.push_back({{"bufferView", view(offset, 0)}, {"mimeType", "image/png"}, {"name", name}});
    textures.push_back({{"sampler", 0}, {"source", images.size() - 1}});
    return int(textures.size() - 1);
  };
  Json pbr_json = {
      {"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 1.0}};
  pbr_json["baseColorTexture"] = {{"index", add_image(pbr.base_color, true, "base_color")}};
  pbr_json["metallicRoughnessTexture"] = {
      {"index", add_image(pbr.metallic_roughness, false, "metallic_roughness")}};
  Json material = {{"name", "relume_fitted"}, {"pbrMetallicRoughness", pbr_json}};
  // Linear, like metallic-roughness: a normal texture holds vectors, not colours.
  material["normalTexture"] = {{"index", add_image(normal_texture, false, "normal")},
                               {"scale", 1.0}};
  Json extensions_used = Json::array();
  if (pbr.needs_specular) {
    const float s = pbr.specular_color_factor;
    material["extensions"]["KHR_materials_specular"] = {
        {"specularColorFactor", {s, s, s}},
        {"specularColorTexture",
         {{"index", add_image(pbr.specular_color, true, "specular_color")}}}};
    extensions_used.push_back("KHR_materials_specular");
  }
  bin.Align();

  Json gltf = Json::object();
  gltf["asset"] = {{"version", "2.0"},
                   {"generator", std::string("relume ") + RELUME_VERSION},
                   {"extras",
                    {{"note",
                      "fitted Lambert + GGX model as metallic-roughness; relume's Z-up "
                      "frame is rotated to glTF's Y-up by the node"}}}};
  gltf["scene"] = 0;
  Json scene = Json::object();
  scene["nodes"] = Json::array({0});
  gltf["scenes"] = Json::array({scene});
  Json node = Json::object();
  node["mesh"] = 0;
  node["name"] = "relume_object";
  // -90 degrees about X: relume (x, y, z) Z-up -> glTF (x, z, -y) Y-up.
  node["rotation"] = Json::array({-0.70710678118654752, 0.0, 0.0, 0.70710678118654752});
  gltf["nodes"] = Json::array({node});
  Json primitive = Json::object();
  primitive["attributes"] = {{"POSITION", 0}, {"NORMAL", 1}, {"TANGENT", 2}, {"TEXCOORD_0", 3}};
  primitive["indices"] = 4;
  primitive["material"] = 0;
  primitive["mode"] = 4;
  Json gltf_mesh = Json::object();
  gltf_mesh["name"] = "relume_mesh";
  gltf_mesh["primitives"] = Json::array({primitive});
  gltf["meshes"] = Json::array({gltf_mesh});
  gltf["materials"] = Json::array({material});
  Json sampler = {{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}};
  gltf["samplers"] = Json::array({sampler});
  gltf["textures"] = textures;
  gltf["images"] = images;
  gltf["accessors"] = accessors;
  gltf["bufferViews"] = buffer_views;
  Json buffer = Json::object();
  buffer["byteLength"] = bin.Size();
  gltf["buffers"] = Json::array({buffer});
  if (!extensions_used.empty()) gltf["extensionsUsed"] = extensions_used;

  std::string json_text = gltf.dump();
  while (json_text.size() % 4) json_text.push_back(' ');
  const std::vector<uint8_t>& bin_data = bin.Data();
  const size_t total = 12 + 8 + json_text.size() + 8 + bin_data.size();
  if (total > 0xFFFFFFFFull)
    Fail("{}: the model is too large for a .glb ({} bytes)", path.string(), total);
  BinWriter glb;
  glb.U32(0x46546C67);  // "glTF"
  glb.U32(2);
  glb.U32(uint32_t(total));
  glb.U32(uint32_t(json_text.size()));
  glb.U32(0x4E4F534A);  // "JSON"
  glb.Bytes(std::vector<uint8_t>(json_text.begin(), json_text.end()));
  glb.U32(uint32_t(bin_data.size()));
  glb.U32(0x004E4942);  // "BIN\0"
  glb.Bytes(bin_data);
  WriteFileAtomic(path, glb.Data().data(), glb.Size());
  spdlog::info("wrote {} ({} vertices with tangents, {} triangles, {} textures{})", path.string(),
               n, mesh.indices.size() / 3, images.size(),
               pbr.needs_specular ? ", KHR_materials_specular" : "");
}

void WriteObjExport(const fs::path& path, const Bundle& bundle) {
  const CornerMesh mesh = DedupeCorners(bundle.mesh);
  const TexelAtlas& atlas = bundle.atlas;
  const int r = atlas.resolution;
  CheckMapSize(bundle.maps.diffuse_albedo, atlas, "diffuse_albedo", 3);
  CheckMapSize(bundle.maps.specular_f0, atlas, "specular_f0", 3);
  CheckMapSize(bundle.maps.ggx_alpha, atlas, "ggx_alpha", 1);
  Image diffuse = bundle.maps.diffuse_albedo, specular = bundle.maps.specular_f0;
  Image roughness(r, r, 1);
  for (int y = 0; y < r; ++y) {
    for (int x = 0; x < r; ++x) {
      roughness.At(x, y, 0) =
          std::sqrt(std::clamp(Finite(bundle.maps.ggx_alpha.At(x, y, 0)), 0.0f, 1.0f));
    }
  }
  const std::vector<uint8_t> known = FittedTexels(bundle.maps, atlas);
  for (Image* image : {&diffuse, &specular, &roughness}) DilateImage(*image, known, 16);

  const fs::path dir = path.parent_path();
  const std::string stem = Stem(path);
  const std::string mtl_name = stem + ".mtl";
  const std::string kd = stem + "_diffuse.png", ks = stem + "_specular.png",
                    pr = stem + "_roughness.png", nm = stem + "_normal.png";
  auto write_png = [&](const std::string& name, const Image& image, bool srgb) {
    const std::vector<uint8_t> png = EncodePng(image, srgb);
    WriteFileAtomic(dir / name, png.data(), png.size());
  };
  write_png(kd, diffuse, true);
  write_png(ks, specular, true);
  write_png(pr, roughness, false);
  write_png(nm, TangentSpaceNormals(bundle.maps.normal, atlas, mesh, ComputeTangents(mesh)), false);

  std::ostringstream mtl;
  mtl << "# relume " << RELUME_VERSION << ": fitted Lambert + GGX (PBR MTL extension)\n"
      << "# map_Ks is the GGX F0 (sRGB PNG); map_Pr the roughness sqrt(alpha) (linear PNG);\n"
      << "# norm a tangent-space normal map (linear PNG, +Y = +v, MikkTSpace-like tangents)\n"
      << "newmtl relume_fitted\n"
      << "Ka 0 0 0\nKd 1 1 1\nKs 1 1 1\nPr 1\nPm 0\nillum 2\n"
      << "map_Kd " << kd << "\nmap_Ks " << ks << "\nmap_Pr " << pr << "\nnorm " << nm << "\n";
  WriteTextFileAtomic(dir / mtl_name, mtl.str());

  std::ostringstream obj;
  obj.precision(9);
  obj << "# relume " << RELUME_VERSION << " export (Z up, metres)\nmtllib " << mtl_name
      << "\no relume_object\n";
  for (const glm::vec3& p : mesh.positions) obj << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (const glm::vec2& t : mesh.uvs) obj << "vt " << t.x << ' ' << t.y << '\n';
  for (const glm::vec3& v : mesh.normals) obj << "vn " << v.x << ' ' << v.y << ' ' << v.z << '\n';
  obj << "usemtl relume_fitted\ns 1\n";
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    obj << 'f';
    for (int c = 0; c < 3; ++c) {
      const uint32_t k = mesh.indices[i + c] + 1;
      obj << ' ' << k << '/' << k << '/' << k;
    }
    obj << '\n';
  }
  WriteTextFileAtomic(path, obj.str());
  spdlog::info("wrote {} (+ {}, {}, {}, {}, {})", path.string(), mtl_name, kd, ks, pr, nm);
}

}  // namespace relume
