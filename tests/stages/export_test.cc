// `relume export`: a bundle from the suzanne shoot (--resolution 128) as .glb and OBJ; the GLB
// container, its JSON, tangents and embedded images (the normal texture decoded) are checked
// here, by the Khronos validator when node and the gltf-validator module are available (else
// that part is skipped), and by Blender's glTF importer (required: install-deps installs it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "relume/files.h"
#include "relume/gltf_export.h"
#include "relume/image.h"
#include "relume/json_io.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The same shoot and base workspace as pipeline_test (same key, same lock: built once).
using testing::BaseWorkspace;
using testing::Exec;
using testing::Quote;
using testing::Result;
using testing::Shell;

uint32_t U32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
         uint32_t(b[at + 3]) << 24;
}

// Where the gltf-validator module is: NODE_PATH as given, or node_modules in the build tree.
std::string ValidatorNodePath() {
  if (std::system("command -v node > /dev/null 2>&1") != 0) return "";
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("NODE_PATH")) {
    std::stringstream ss(env);
    std::string part;
    while (std::getline(ss, part, ':')) {
      if (!part.empty()) candidates.push_back(part);
    }
  }
  candidates.push_back(testing::BinDir().parent_path() / "node_modules");
  candidates.push_back(testing::SourceDir() / "node_modules");
  std::string found;
  for (const fs::path& c : candidates) {
    if (fs::exists(c / "gltf-validator" / "package.json")) {
      found += (found.empty() ? "" : ":") + c.string();
    }
  }
  return found;
}

TEST(Export, GlbAndObjFromBundle) {
  const fs::path dir = testing::TempDir("export_glb");
  const fs::path bundle = BaseWorkspace() / "bundle";
  ASSERT_TRUE(fs::exists(bundle / "manifest.json"));
  const fs::path glb = dir / "out" / "suzanne.glb", obj = dir / "out" / "suzanne.obj";
  // Through the driver, so `relume export` forwards to relume_export.
  const Result r = Exec("relume", {"export", bundle.string(), "--gltf", glb.string(), "--obj",
                                   obj.string()}, dir);
  ASSERT_EQ(r.status, 0) << r.output;

  const std::vector<uint8_t> b = ReadBinaryFile(glb);
  ASSERT_GE(b.size(), 28u);
  EXPECT_EQ(U32(b, 0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(U32(b, 4), 2u);
  EXPECT_EQ(U32(b, 8), b.size());
  const uint32_t json_length = U32(b, 12);
  EXPECT_EQ(U32(b, 16), 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(json_length % 4, 0u);
  ASSERT_LE(20 + size_t(json_length) + 8, b.size());
  const size_t bin_at = 20 + json_length;
  const uint32_t bin_length = U32(b, bin_at);
  EXPECT_EQ(U32(b, bin_at + 4), 0x004E4942u);  // "BIN\0"
  EXPECT_EQ(bin_length % 4, 0u);
  EXPECT_EQ(bin_at + 8 + bin_length, b.size());

  const Json gltf = Json::parse(std::string(b.begin() + 20, b.begin() + 20 + json_length));
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  ASSERT_EQ(gltf["meshes"].size(), 1u);
  ASSERT_EQ(gltf["buffers"].size(), 1u);
  EXPECT_FALSE(gltf["buffers"][0].contains("uri"));
  EXPECT_LE(gltf["buffers"][0]["byteLength"].get<size_t>(), bin_length);
  const Json& prim = gltf["meshes"][0]["primitives"][0];
  const Json& acc = gltf["accessors"];
  const size_t vertices = acc[prim["attributes"]["POSITION"].get<int>()]["count"];
  EXPECT_GT(vertices, 0u);
  EXPECT_EQ(acc[prim["attributes"]["NORMAL"].get<int>()]["count"], vertices);
  EXPECT_EQ(acc[prim["attributes"]["TEXCOORD_0"].get<int>()]["count"], vertices);
  ASSERT_TRUE(prim["attributes"].contains("TANGENT"));
  EXPECT_EQ(acc[prim["attributes"]["TANGENT"].get<int>()]["count"], vertices);
  EXPECT_EQ(acc[prim["attributes"]["TANGENT"].get<int>()]["type"], "VEC4");
  const Json& indices = acc[prim["indices"].get<int>()];
  EXPECT_EQ(indices["componentType"], 5125);
  EXPECT_EQ(indices["count"].get<size_t>() % 3, 0u);
  for (const Json& a : acc) {
    const Json& v = gltf["bufferViews"][a["bufferView"].get<int>()];
    const size_t width = a["type"] == "VEC4"   ? 16
                         : a["type"] == "VEC3" ? 12
                         : a["type"] == "VEC2" ? 8
                                               : 4;
    EXPECT_EQ(v["byteLength"].get<size_t>(), a["count"].get<size_t>() * width);
    EXPECT_EQ(v["byteOffset"].get<size_t>() % 4, 0u);
    EXPECT_LE(v["byteOffset"].get<size_t>() + v["byteLength"].get<size_t>(), bin_length);
  }
  // Texcoords are (u, 1 - v) of relume's v-up UVs: all inside [0, 1].
  {
    const Json& a = acc[prim["attributes"]["TEXCOORD_0"].get<int>()];
    const size_t at = bin_at + 8 + gltf["bufferViews"][a["bufferView"].get<int>()]["byteOffset"]
                                       .get<size_t>();
    for (size_t i = 0; i < 2 * vertices; ++i) {
      float f;
      const uint32_t u = U32(b, at + 4 * i);
      std::memcpy(&f, &u, 4);
      ASSERT_GE(f, 0.0f);
      ASSERT_LE(f, 1.0f);
    }
  }
  const Json& material = gltf["materials"][0];
  ASSERT_TRUE(material["pbrMetallicRoughness"].contains("baseColorTexture"));
  ASSERT_TRUE(material["pbrMetallicRoughness"].contains("metallicRoughnessTexture"));
  ASSERT_TRUE(material.contains("normalTexture"));
  ASSERT_GE(gltf["images"].size(), 3u);
  fs::path normal_png;
  for (const Json& image : gltf["images"]) {
    EXPECT_EQ(image["mimeType"], "image/png");
    EXPECT_FALSE(image.contains("uri"));
    const Json& v = gltf["bufferViews"][image["bufferView"].get<int>()];
    const size_t at = bin_at + 8 + v["byteOffset"].get<size_t>();
    ASSERT_LE(at + 8, b.size());
    EXPECT_EQ(std::memcmp(&b[at], "\x89PNG\r\n\x1a\n", 8), 0);
    if (image["name"] == "normal") {
      normal_png = dir / "normal.png";
      WriteFileAtomic(normal_png, &b[at], v["byteLength"].get<size_t>());
    }
  }
  // The fit does not refine normals yet (the bundle's normal map is the interpolated mesh
  // normal), so the tangent-space texture must be flat wherever the frames agree with the
  // atlas's: a mismatch in rasterisation, interpolation or encoding would show here.
  ASSERT_FALSE(normal_png.empty());
  {
    const int texture = material["normalTexture"]["index"];
    EXPECT_EQ(gltf["images"][gltf["textures"][texture]["source"].get<int>()]["name"], "normal");
    const Image n = ReadImage(normal_png, true);
    ASSERT_EQ(n.channels, 3);
    size_t off = 0;
    for (int y = 0; y < n.height; ++y) {
      for (int x = 0; x < n.width; ++x) {
        if (glm::length(n.Rgb(x, y) - glm::vec3(0.5f, 0.5f, 1.0f)) > 0.02f) ++off;
      }
    }
    EXPECT_LE(off, size_t(n.width) * n.height / 1000) << "texels off flat";
  }

  for (const char* name : {"suzanne.obj", "suzanne.mtl", "suzanne_diffuse.png",
                           "suzanne_specular.png", "suzanne_roughness.png",
                           "suzanne_normal.png"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
  }
  const std::string obj_text = ReadTextFile(obj);
  EXPECT_NE(obj_text.find("mtllib suzanne.mtl"), std::string::npos);
  EXPECT_NE(ReadTextFile(dir / "out" / "suzanne.mtl").find("map_Kd suzanne_diffuse.png"),
            std::string::npos);
  for (const auto& entry : fs::directory_iterator(dir / "out")) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos)
        << "leftover temporary " << entry.path();
  }

  // The Khronos validator, when available.
  const std::string node_path = ValidatorNodePath();
  if (node_path.empty()) GTEST_SKIP() << "node or the gltf-validator module not found";
  const Result v = Shell("NODE_PATH=" + Quote(node_path) + " node " +
                             Quote((testing::SourceDir() / "tests/tools/validate_gltf.js").string()) +
                             " " + Quote(glb.string()),
                         dir);
  EXPECT_EQ(v.status, 0) << v.output;
  std::cout << v.output;
}

// Blender's own glTF importer (install-deps installs blender, so its absence is a failure):
// tests/tools/blender_import.py checks the mesh, its UVs and the material's three textures.
TEST(Export, BlenderImportsGlb) {
  ASSERT_EQ(std::system("command -v blender > /dev/null 2>&1"), 0)
      << "blender is not installed (scripts/install-deps.sh installs it)";
  const fs::path dir = testing::TempDir("export_blender");
  const fs::path glb = dir / "suzanne.glb";
  const Result r = Exec("relume_export", {(BaseWorkspace() / "bundle").string(), "--gltf",
                                          glb.string()}, dir);
  ASSERT_EQ(r.status, 0) << r.output;
  // HOME in the temp folder: Blender writes its user config there, not into the real home.
  const std::string script = (testing::SourceDir() / "tests/tools/blender_import.py").string();
  const Result b = Shell("HOME=" + Quote(dir.string()) +
                             " blender -b --factory-startup --python-exit-code 1 --python " +
                             Quote(script) + " -- " + Quote(glb.string()),
                         dir);
  EXPECT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("blender_import: OK"), std::string::npos) << b.output;
  for (const char* socket : {"Base Color <- image", "Metallic <- image", "Roughness <- image",
                             "Normal <- image"}) {
    EXPECT_NE(b.output.find(socket), std::string::npos) << socket << "\n" << b.output;
  }
}

TEST(Export, RefusesInvalidBundle) {
  const fs::path dir = testing::TempDir("export_invalid");
  const fs::path bundle = dir / "bundle";
  fs::copy(BaseWorkspace() / "bundle", bundle, fs::copy_options::recursive);
  {
    std::ofstream out(bundle / "maps" / "specular_f0.exr", std::ios::app | std::ios::binary);
    out << "x";
  }
  const fs::path glb = dir / "out.glb";
  const Result r = Exec("relume_export", {bundle.string(), "--gltf", glb.string()}, dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("specular_f0.exr"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(glb));
  // And no output named at all is a usage error.
  EXPECT_NE(Exec("relume_export", {bundle.string()}, dir).status, 0);
}

// Dilation fills every uncovered texel from its covered neighbours, never with black.
TEST(Export, DilationAndPbrConversion) {
  TexelAtlas atlas;
  atlas.resolution = 8;
  atlas.index_of_texel.assign(64, -1);
  MaterialMaps maps;
  maps.diffuse_albedo = Image(8, 8, 3);
  maps.specular_f0 = Image(8, 8, 3);
  maps.ggx_alpha = Image(8, 8, 1);
  int k = 0;
  for (int y = 2; y < 4; ++y) {
    for (int x = 2; x < 4; ++x) {
      atlas.index_of_texel[y * 8 + x] = k++;
      atlas.texel_of_index.push_back(y * 8 + x);
      atlas.positions.push_back(glm::vec3(0.0f));
      atlas.normals.push_back(glm::vec3(0, 0, 1));
      atlas.inside.push_back(1);
      maps.diffuse_albedo.SetRgb(x, y, glm::vec3(0.5f));
      const bool metal = x == 3 && y == 3;
      maps.specular_f0.SetRgb(x, y, glm::vec3(metal ? 0.9f : 0.08f));
      maps.ggx_alpha.At(x, y, 0) = 0.25f;
    }
  }
  const PbrMaps pbr = ConvertToPbr(maps, atlas, 2);
  EXPECT_NEAR(pbr.metallic_roughness.At(2, 2, 1), 0.5f, 1e-6f);  // sqrt(alpha)
  EXPECT_EQ(pbr.metallic_roughness.At(2, 2, 2), 0.0f);
  EXPECT_EQ(pbr.metallic_roughness.At(3, 3, 2), 1.0f);
  EXPECT_NEAR(pbr.base_color.At(3, 3, 0), 0.9f, 1e-6f);
  EXPECT_NEAR(pbr.base_color.At(2, 2, 0), 0.5f, 1e-6f);
  ASSERT_TRUE(pbr.needs_specular);  // F0 0.08 != 0.04
  EXPECT_NEAR(pbr.specular_color.At(2, 2, 0) * 0.04f * pbr.specular_color_factor, 0.08f, 1e-5f);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) EXPECT_GT(pbr.base_color.At(x, y, 0), 0.4f) << x << "," << y;
  }
  const std::vector<uint8_t> png = EncodePng(pbr.base_color, true);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(std::memcmp(png.data(), "\x89PNG\r\n\x1a\n", 8), 0);
}

}  // namespace
}  // namespace relume
