// The mesh stage without --import-mesh, on the sample shoot at a small working size: a
// closed mesh with a valid atlas near the truth surface, which the separate stage accepts, and
// evaluate-geometry's numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "relume/json_io.h"
#include "relume/mesh.h"
#include "relume/mesh_cleanup.h"
#include "relume/mesh_distance.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The `quality` of each vertex of evaluate-geometry's --distance-ply (x y z quality r g b).
std::vector<float> ReadDistancePly(const fs::path& path, size_t expected_vertices) {
  std::ifstream in(path, std::ios::binary);
  std::string line, header;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("element vertex " + std::to_string(expected_vertices) + "\n"),
            std::string::npos)
      << header;
  EXPECT_NE(header.find("property float quality"), std::string::npos) << header;
  std::vector<float> quality(expected_vertices);
  for (float& q : quality) {
    char vertex[19];
    in.read(vertex, sizeof(vertex));
    std::memcpy(&q, vertex + 12, 4);
  }
  EXPECT_TRUE(in.good()) << path;
  return quality;
}

TEST(MeshFromPhotosTest, BuildsACleanMeshWithUvsThatSeparateAccepts) {
  const fs::path suzanne = testing::Suzanne();
  ASSERT_FALSE(suzanne.empty());
  const fs::path dir = testing::TempDir("mesh_from_photos"), ws = dir / "ws";
  const std::string shoot = (suzanne / "shoot").string();
  testing::Result r = testing::Exec("relume_sfm",
                                    {shoot, "--workspace", ws.string(), "--import-cameras",
                                     (suzanne / "truth" / "cameras.json").string()},
                                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::Exec("relume_mesh",
                    {shoot, "--workspace", ws.string(), "--max-views", "24", "--max-image-size",
                     "224", "--poisson-depth", "8", "--faces", "4000"},
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("[2/6] PatchMatch"), std::string::npos) << r.output;

  const Mesh mesh = ReadMesh(ws / "mesh" / "mesh.obj");
  ASSERT_TRUE(mesh.HasUVs());
  EXPECT_LE(mesh.FaceCount(), 4000u);
  EXPECT_GE(mesh.FaceCount(), 3500u);
  for (const glm::vec2& uv : mesh.corner_uvs) {
    ASSERT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1);
  }
  const Mesh ply = ReadMesh(ws / "mesh" / "mesh.ply");
  EXPECT_EQ(ply.FaceCount(), mesh.FaceCount());
  EXPECT_TRUE(ply.HasUVs());
  // 24 photos at 224 pixels (a pixel is ~2 mm on the object): what is built lies within a
  // few millimetres of the truth. Only 5 of the 24 look from below, 72 degrees apart, so
  // the underside is thin: completeness is asserted on the median only.
  const Mesh truth = ReadMesh(suzanne / "truth" / "mesh.obj");
  const ChamferResult d = MeasureChamfer(mesh, truth, 20000);
  EXPECT_LT(d.a_to_b.mean, 0.003) << "mesh -> truth mean " << d.a_to_b.mean;
  EXPECT_LT(d.a_to_b.median, 0.0015) << "mesh -> truth median " << d.a_to_b.median;
  EXPECT_LT(d.b_to_a.median, 0.003) << "truth -> mesh median " << d.b_to_a.median;
  const Json record = ReadJsonFile(ws / "mesh" / "record.json");
  EXPECT_GT(record["summary"]["fused_points"].get<int>(), 5000);
  // The shoot has masks: silhouette points fill what stereo left (the underside, here).
  EXPECT_NE(r.output.find("silhouette rays"), std::string::npos) << r.output;
  EXPECT_GT(record["summary"]["contour_points"].get<int>(), 0);
  EXPECT_EQ(record["summary"]["views"].get<int>(), 24);
  // The fitted mesh fills its masks but for a sliver (at 224 px stereo and Poisson depth 8).
  EXPECT_LT(record["summary"]["silhouette_missed"].get<double>(), 0.05);
  EXPECT_LT(record["summary"]["silhouette_extra"].get<double>(), 0.05);
  // Poisson's surface far from every point stays inside the visual hull: the mesh is all but
  // closed (here 6 boundary edges; trimming there too, `--trim-inside-hull`, left 40).
  EXPECT_GT(record["summary"]["unsupported_faces_in_hull"].get<int>(), 0);
  EXPECT_LT(record["summary"]["boundary_edges"].get<int>(), 20);

  // A second run is up to date; the separate stage reads the mesh.
  r = testing::Exec("relume_mesh",
                    {shoot, "--workspace", ws.string(), "--max-views", "24", "--max-image-size",
                     "224", "--poisson-depth", "8", "--faces", "4000"},
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("up to date"), std::string::npos) << r.output;
  r = testing::Exec("relume_separate", {shoot, "--workspace", ws.string(), "--resolution", "128"},
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;

  r = testing::Exec(
      "relume",
      {"evaluate-geometry", "--mesh", (ws / "mesh" / "mesh.ply").string(), "--truth",
       (suzanne / "truth").string(), "--samples", "5000", "--out", (dir / "geometry.json").string(),
       "--distance-ply", (dir / "distance.ply").string()},
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const Json geometry = ReadJsonFile(dir / "geometry.json");
  // The distance PLY: the mesh's vertices, each with its signed distance (mm) to the truth.
  const std::vector<float> signed_mm = ReadDistancePly(dir / "distance.ply", ply.positions.size());
  double mean_abs = 0;
  for (float mm : signed_mm) mean_abs += std::abs(mm) / double(signed_mm.size());
  EXPECT_GT(mean_abs, 0.3 * d.a_to_b.mean * 1e3);
  EXPECT_LT(mean_abs, 3.0 * d.a_to_b.mean * 1e3);
  EXPECT_TRUE(std::any_of(signed_mm.begin(), signed_mm.end(), [](float mm) { return mm > 0; }));
  EXPECT_TRUE(std::any_of(signed_mm.begin(), signed_mm.end(), [](float mm) { return mm < 0; }));
  EXPECT_NEAR(geometry["mesh_to_truth"]["mean_mm"].get<double>(), d.a_to_b.mean * 1e3,
              0.3 * d.a_to_b.mean * 1e3);
  EXPECT_NEAR(geometry["chamfer_mm"].get<double>(), d.chamfer * 1e3, 0.3 * d.chamfer * 1e3);
  EXPECT_NEAR(geometry["normal_error_deg"]["mesh_to_truth"]["mean"].get<double>(),
              d.normal_deg_a_to_b.mean, 0.3 * d.normal_deg_a_to_b.mean);
}

TEST(MeshFromPhotosTest, WithoutTheSfmStageItFailsNamingTheMissingFile) {
  const fs::path suzanne = testing::Suzanne();
  ASSERT_FALSE(suzanne.empty());
  const fs::path dir = testing::TempDir("mesh_without_sfm");
  const testing::Result r = testing::Exec(
      "relume_mesh", {(suzanne / "shoot").string(), "--workspace", (dir / "ws").string()}, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("sfm/cameras.json"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace relume
