#include "relume/mesh.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "relume/error.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

class MeshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = relume::testing::TempDir(
        std::string("mesh-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  // Expects ReadMesh to fail with a message naming the file and containing `fragment`.
  void ExpectError(const std::string& name, const std::string& text,
                   const std::string& fragment) const {
    const fs::path path = Write(name, text);
    try {
      ReadMesh(path);
      FAIL() << "no error for " << name;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(name), std::string::npos) << message;
      EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
  }

  fs::path dir_;
};

// Two quads sharing an edge, with a UV seam on that edge: vertices 2 and 3 have two vt each.
constexpr char kSeamObj[] = R"(# test
mtllib x.mtl
o thing
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 2 1 0
vt 0 0
vt 0.5 0
vt 0.5 1
vt 0 1
vt 0.6 0
vt 0.6 1
vt 1 0
vt 1 1
g group
usemtl m
s 1
f 1/1 2/2 3/3 4/4
f 2/5 5/7 -1/8 3/6
)";

TEST_F(MeshTest, SeamsKeepPerCornerUvsAndQuadsAreTriangulated) {
  const Mesh mesh = ReadMesh(Write("seam.obj", kSeamObj));
  ASSERT_EQ(mesh.positions.size(), 6u);
  ASSERT_EQ(mesh.FaceCount(), 4u);
  ASSERT_TRUE(mesh.HasUVs());
  ASSERT_EQ(mesh.corner_uvs.size(), 12u);
  EXPECT_EQ(mesh.faces[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(mesh.faces[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(mesh.faces[2], glm::uvec3(1, 4, 5));  // -1 = the last vertex so far
  // Vertex 1 (index 1) has UV (0.5, 0) in the first quad and (0.6, 0) in the second.
  EXPECT_EQ(mesh.corner_uvs[1], glm::vec2(0.5f, 0.0f));
  EXPECT_EQ(mesh.corner_uvs[6], glm::vec2(0.6f, 0.0f));
  EXPECT_EQ(mesh.UvAt(2, 0.0f, 1.0f), glm::vec2(1.0f, 1.0f));
  // No vn: smooth normals computed, all +z for this flat sheet.
  ASSERT_EQ(mesh.corner_normals.size(), 12u);
  for (const glm::vec3& n : mesh.corner_normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  EXPECT_EQ(mesh.PositionAt(0, 0.5f, 0.5f), glm::vec3(1.0f, 0.5f, 0.0f));
}

TEST_F(MeshTest, FormsWithAndWithoutVtAndVn) {
  const Mesh plain = ReadMesh(Write("plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_FALSE(plain.HasUVs());
  EXPECT_EQ(plain.corner_normals.size(), 3u);
  const Mesh vn = ReadMesh(Write("vn.obj",
                                 "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvn 0 0 2\r\nvn 1 0 0\r\n"
                                 "f 1//1 2//2 3//1\r\n"));
  EXPECT_FALSE(vn.HasUVs());
  EXPECT_EQ(vn.corner_normals[1], glm::vec3(1, 0, 0));                // the file's normals kept
  EXPECT_NEAR(glm::length(vn.NormalAt(0, 0.3f, 0.3f)), 1.0f, 1e-6f);  // NormalAt normalises
  const Mesh full = ReadMesh(Write("full.obj",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                   "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n"));
  EXPECT_TRUE(full.HasUVs());
  EXPECT_EQ(full.corner_uvs[2], glm::vec2(0, 1));
}

TEST_F(MeshTest, BadFilesFailNamingFileAndLine) {
  ExpectError("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4");
  ExpectError("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "out of range");
  ExpectError("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n", "texture index");
  ExpectError("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2");
  ExpectError("empty.obj", "# nothing\nv 0 0 0\n", "no faces");
  ExpectError("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n", "line 6");
  ExpectError("short.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "fewer than 3");
  ExpectError("garbage.obj", "v 0 zero 0\n", "expected a number");
  ExpectError("mesh.stl", "solid x\n", "unsupported");
  EXPECT_THROW(ReadMesh(dir_ / "missing.obj"), Error);
}

TEST_F(MeshTest, WriteReadRoundTrip) {
  const Mesh mesh = ReadMesh(Write("seam.obj", kSeamObj));
  WriteMeshObj(dir_ / "out.obj", mesh);
  const Mesh back = ReadMesh(dir_ / "out.obj");
  EXPECT_EQ(back.positions, mesh.positions);
  EXPECT_EQ(back.faces, mesh.faces);
  EXPECT_EQ(back.corner_uvs, mesh.corner_uvs);
  ASSERT_EQ(back.corner_normals.size(), mesh.corner_normals.size());
  for (size_t i = 0; i < mesh.corner_normals.size(); ++i) {
    EXPECT_NEAR(glm::distance(back.corner_normals[i], mesh.corner_normals[i]), 0.0f, 1e-6f);
  }
  Mesh bad = mesh;
  bad.faces[0].x = 99;
  EXPECT_THROW(WriteMeshObj(dir_ / "bad.obj", bad), Error);
  EXPECT_FALSE(fs::exists(dir_ / "bad.obj"));
}

TEST_F(MeshTest, PlyThroughOpenMesh) {
  // A tetrahedron with per-vertex texture coordinates, ASCII PLY.
  const fs::path path = Write("tet.ply", R"(ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
property float u
property float v
element face 4
property list uchar int vertex_indices
end_header
0 0 0 0 0
1 0 0 1 0
0 1 0 0 1
0 0 1 1 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
)");
  const Mesh mesh = ReadMesh(path);
  ASSERT_EQ(mesh.positions.size(), 4u);
  ASSERT_EQ(mesh.FaceCount(), 4u);
  ASSERT_TRUE(mesh.HasUVs());
  for (size_t f = 0; f < 4; ++f) {
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = mesh.positions[mesh.faces[f][k]];
      const glm::vec2 uv = mesh.corner_uvs[3 * f + k];
      // The uv table above: (x or z, y or z) pattern.
      EXPECT_EQ(uv, glm::vec2(p.x + p.z, p.y + p.z)) << f << " " << k;
    }
  }
  // Outward normals: the tetrahedron is closed and consistently oriented.
  const glm::vec3 centre(0.25f);
  for (size_t f = 0; f < 4; ++f) {
    EXPECT_GT(glm::dot(mesh.FaceNormal(f), mesh.PositionAt(f, 0.3f, 0.3f) - centre), 0.0f);
    EXPECT_GT(glm::dot(mesh.NormalAt(f, 0.3f, 0.3f), mesh.FaceNormal(f)), 0.0f);
  }
}

TEST_F(MeshTest, NonFiniteVerticesAreRefusedOrDroppedWithTheirFaces) {
  // A square of two triangles and a fifth vertex at NaN on a third face beside it, binary PLY
  // (as PoissonRecon writes it).
  const float nan = std::nanf("");
  const float xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {nan, 0, 0}};
  const int faces[3][3] = {{0, 1, 2}, {0, 2, 3}, {1, 0, 4}};
  const fs::path path = dir_ / "poisson.ply";
  {
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\n"
           "property float y\nproperty float z\nelement face 3\n"
           "property list uchar int vertex_indices\nend_header\n";
    out.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    for (const auto& f : faces) {
      out.put(3);
      out.write(reinterpret_cast<const char*>(f), sizeof(f));
    }
  }
  try {
    ReadMesh(path);
    FAIL() << "ReadMesh accepted a NaN vertex";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 4 is not finite"), std::string::npos) << e.what();
  }
  size_t dropped = 0;
  const Mesh mesh = ReadMeshDroppingNonFinite(path, &dropped);
  EXPECT_EQ(dropped, 1u);
  ASSERT_EQ(mesh.positions.size(), 4u);
  ASSERT_EQ(mesh.FaceCount(), 2u);
  for (size_t f = 0; f < 2; ++f) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(mesh.positions[mesh.faces[f][k]],
                glm::vec3(xyz[faces[f][k]][0], xyz[faces[f][k]][1], xyz[faces[f][k]][2]));
    }
    EXPECT_TRUE(std::isfinite(glm::length(mesh.NormalAt(f, 0.3f, 0.3f))));
  }
}

TEST(MeshDatasetTest, TruthMeshLoadsQuickly) {
  const fs::path dataset = relume::testing::SharedDataset("suzanne_dielectric");
  if (dataset.empty()) GTEST_SKIP() << "shared dataset not present";
  const fs::path path = dataset / "truth" / "mesh.obj";
  const auto start = std::chrono::steady_clock::now();
  const Mesh mesh = ReadMesh(path);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(mesh.FaceCount(), 10000u);
  EXPECT_TRUE(mesh.HasUVs());
#if defined(__SANITIZE_ADDRESS__)
  const double limit = 5.0;  // the asan preset (-O1, ASan + UBSan) parses ~20x slower
#else
  const double limit = 0.5;  // ~0.02 s in Release; generous for Debug builds
#endif
  EXPECT_LT(seconds, limit);
}

}  // namespace
}  // namespace relume
