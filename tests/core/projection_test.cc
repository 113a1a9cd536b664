// The key convention test: the truth mesh, projected through the truth cameras, must agree with
// the photos' object masks. It checks camera.h's conventions (R, t, K, pixel centres), the mesh
// reader and the ray caster together, on real dataset files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relume/camera.h"
#include "relume/files.h"
#include "relume/image.h"
#include "relume/mesh.h"
#include "relume/raycast.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// The project's sample shoot when it carries truth, else the shared synthetic dataset.
fs::path FindDataset() {
  const fs::path sample = relume::testing::SampleShoot();
  if (fs::exists(sample / "truth" / "cameras.json") && fs::exists(sample / "truth" / "mesh.obj")) {
    return sample;
  }
  return relume::testing::SharedDataset("suzanne_dielectric");
}

struct Dataset {
  fs::path root;
  Mesh mesh;
  CameraSet cameras;
};

class ProjectionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path root = FindDataset();
    if (root.empty()) return;
    data_ = new Dataset{root, ReadMesh(root / "truth" / "mesh.obj"),
                        ReadCamerasJson(root / "truth" / "cameras.json")};
    scene_ = new RayScene(data_->mesh);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete data_;
    scene_ = nullptr;
    data_ = nullptr;
  }
  void SetUp() override {
    if (!data_) GTEST_SKIP() << "no dataset with truth (data-samples/ or shared/datasets/)";
  }

  // Object mask of a photo: 255 = object.
  static std::vector<uint8_t> ReadMask(const Camera& camera) {
    const fs::path path =
        data_->root / "shoot" / "masks" / fs::path(camera.image_name).replace_extension(".png");
    const Image image = ReadImage(path, /*assume_linear=*/true);
    EXPECT_EQ(image.width, camera.intrinsics.width);
    EXPECT_EQ(image.height, camera.intrinsics.height);
    std::vector<uint8_t> mask(size_t(image.width) * image.height);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x)
        mask[size_t(y) * image.width + x] = image.At(x, y, 0) > 0.5f;
    }
    return mask;
  }

  // Some photos spread over the shoot.
  static std::vector<size_t> SomePhotos() {
    const size_t n = data_->cameras.cameras.size(), count = std::min<size_t>(n, 8);
    std::vector<size_t> picks;
    for (size_t i = 0; i < count; ++i) picks.push_back(i * n / count);
    return picks;
  }

  static Dataset* data_;
  static RayScene* scene_;
};

Dataset* ProjectionTest::data_ = nullptr;
RayScene* ProjectionTest::scene_ = nullptr;

// The camera reader against the file's own numbers: pixel = K (R x + t), R row-major.
TEST_F(ProjectionTest, CameraReaderMatchesTheJson) {
  const nlohmann::json json =
      nlohmann::json::parse(ReadTextFile(data_->root / "truth" / "cameras.json"));
  const auto& K = json["K"];
  const auto& entry = json["images"][0];
  const Camera* camera = data_->cameras.Find(entry["name"].get<std::string>());
  ASSERT_NE(camera, nullptr);
  for (size_t v = 0; v < data_->mesh.positions.size(); v += 997) {
    const glm::dvec3 x(data_->mesh.positions[v]);
    double c[3];
    for (int r = 0; r < 3; ++r) {
      c[r] = entry["t"][r].get<double>();
      for (int k = 0; k < 3; ++k) c[r] += entry["R"][r][k].get<double>() * x[k];
    }
    const double u = (K[0][0].get<double>() * c[0] + K[0][2].get<double>() * c[2]) / c[2];
    const double w = (K[1][1].get<double>() * c[1] + K[1][2].get<double>() * c[2]) / c[2];
    glm::dvec2 pixel;
    double depth;
    camera->Project(x, &pixel, &depth);
    EXPECT_NEAR(pixel.x, u, 1e-6);
    EXPECT_NEAR(pixel.y, w, 1e-6);
    EXPECT_NEAR(depth, c[2], 1e-9);
  }
}

// Every vertex the camera sees projects onto the object mask (1-pixel tolerance).
TEST_F(ProjectionTest, VisibleVerticesLandOnTheMask) {
  const Mesh& mesh = data_->mesh;
  // Vertex normals from the corners (a seam vertex has several corners).
  std::vector<glm::vec3> normals(mesh.positions.size(), glm::vec3(0.0f));
  for (size_t f = 0; f < mesh.FaceCount(); ++f) {
    for (int k = 0; k < 3; ++k) normals[mesh.faces[f][k]] += mesh.corner_normals[3 * f + k];
  }
  for (size_t index : SomePhotos()) {
    const Camera& camera = data_->cameras.cameras[index];
    const std::vector<uint8_t> mask = ReadMask(camera);
    const int w = camera.intrinsics.width, h = camera.intrinsics.height;
    const glm::vec3 centre(camera.Center());
    size_t visible = 0, on_mask = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      if (!scene_->Visible(mesh.positions[v], normals[v], centre)) continue;
      glm::dvec2 pixel;
      if (!camera.Project(glm::dvec3(mesh.positions[v]), &pixel)) continue;
      ++visible;
      const int px = int(pixel.x), py = int(pixel.y);
      bool hit = false;
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        for (int dx = -1; dx <= 1 && !hit; ++dx) {
          const int x = px + dx, y = py + dy;
          hit = x >= 0 && y >= 0 && x < w && y < h && mask[size_t(y) * w + x];
        }
      }
      on_mask += hit;
    }
    EXPECT_GT(visible, mesh.positions.size() / 20) << camera.image_name;
    EXPECT_GE(double(on_mask), 0.99 * double(visible))
        << camera.image_name << ": " << on_mask << " of " << visible << " on the mask";
  }
}

// The other direction: rays through mask pixel centres hit the mesh, and rays through the
// background miss it. Tight enough to catch a half-pixel convention error (which moves ~0.4%
// of the pixels across the silhouette); exact conventions measure ~0.01-0.03%.
TEST_F(ProjectionTest, MaskPixelsSeeTheMesh) {
  for (size_t index : SomePhotos()) {
    const Camera& camera = data_->cameras.cameras[index];
    const std::vector<uint8_t> mask = ReadMask(camera);
    const int w = camera.intrinsics.width, h = camera.intrinsics.height;
    const glm::vec3 centre(camera.Center());
    size_t mask_pixels = 0, mask_hits = 0, background_hits = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const glm::vec3 direction(camera.PixelRay({x + 0.5, y + 0.5}));
        const bool hit = scene_->Intersect(centre, direction).hit;
        const bool object = mask[size_t(y) * w + x];
        mask_pixels += object;
        mask_hits += object && hit;
        background_hits += !object && hit;
      }
    }
    ASSERT_GT(mask_pixels, 1000u) << camera.image_name;
    EXPECT_GE(double(mask_hits), 0.998 * double(mask_pixels))
        << camera.image_name << ": " << mask_hits << " of " << mask_pixels;
    EXPECT_LE(double(background_hits), 0.002 * double(mask_pixels))
        << camera.image_name << ": " << background_hits << " background pixels hit the mesh";
  }
}

}  // namespace
}  // namespace relume
