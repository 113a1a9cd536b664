// Point-to-plane ICP with scale: a reconstruction moved by a known similarity, with a hole and
// noise, is brought back; without overlap it fails with a clear error.
#include "relume/mesh_alignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "relume/error.h"
#include "relume/mesh_distance.h"
#include "test_paths.h"

namespace relume {
namespace {

Mesh SampleTruthMesh() { return ReadMesh(testing::SampleShoot() / "truth" / "mesh.obj"); }

Similarity SmallMove() {
  Similarity s;
  s.scale = 1.007;
  s.rotation = glm::dmat3(
      glm::rotate(glm::dmat4(1.0), glm::radians(0.5), glm::normalize(glm::dvec3(1, 2, -1))));
  s.translation = {0.002, -0.001, 0.0015};
  return s;
}

Similarity Inverse(const Similarity& s) {
  Similarity inv;
  inv.scale = 1 / s.scale;
  inv.rotation = glm::transpose(s.rotation);
  inv.translation = -(inv.scale * (inv.rotation * s.translation));
  return inv;
}

TEST(MeshAlignment, UndoesASimilarityDespiteAHoleAndNoise) {
  const Mesh truth = SampleTruthMesh();
  // The "reconstruction": the truth moved off by the inverse of a small similarity, with a
  // tenth of its faces gone (a hole has no counterpart) and 0.2 mm of noise on every vertex.
  const Similarity move = SmallMove();
  Mesh recon = TransformMesh(truth, Inverse(move));
  recon.faces.resize(recon.faces.size() * 9 / 10);
  recon.corner_normals.resize(3 * recon.faces.size());
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.0002f);
  for (glm::vec3& p : recon.positions) p += glm::vec3(noise(rng), noise(rng), noise(rng));
  // From the reconstruction to the truth: the hole's side of the Chamfer would not shrink.
  const double before = MeasureChamfer(recon, truth, 20000).a_to_b.mean;

  MeshAlignmentOptions options;
  options.samples = 20000;
  options.reference_samples = 300000;
  const MeshAlignment a = AlignMeshToReference(recon, truth, options);
  EXPECT_NEAR(a.similarity.scale, move.scale, 5e-4);
  EXPECT_LT(RotationAngleDeg(a.similarity.rotation, move.rotation), 0.05);
  const glm::dvec3 probe(0.05, 0.03, 0.02);  // a point on the object's scale
  EXPECT_LT(glm::length(a.similarity.Apply(probe) - move.Apply(probe)), 1e-4);
  EXPECT_LT(a.rms_after, a.rms_before);
  const double after = MeasureChamfer(TransformMesh(recon, a.similarity), truth, 20000).a_to_b.mean;
  EXPECT_GT(before, 1e-3);   // the move is visible: over a millimetre
  EXPECT_LT(after, 0.2e-3);  // back to the noise (0.2 mm a coordinate: 0.16 mm mean along n)
}

// A torus about the z axis (radii R, r), closed.
Mesh Torus(float big, float small, int around = 160, int tube = 48) {
  Mesh m;
  for (int i = 0; i < around; ++i) {
    const float u = 2 * float(M_PI) * float(i) / float(around);
    for (int j = 0; j < tube; ++j) {
      const float v = 2 * float(M_PI) * float(j) / float(tube);
      const float rho = big + small * std::cos(v);
      m.positions.push_back({rho * std::cos(u), rho * std::sin(u), small * std::sin(v)});
    }
  }
  auto at = [&](int i, int j) { return uint32_t((i % around) * tube + (j % tube)); };
  for (int i = 0; i < around; ++i) {
    for (int j = 0; j < tube; ++j) {
      m.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  m.ComputeNormals();
  return m;
}

// A torus says nothing about a turn about its axis: the alignment must leave that turn where
// the cameras put it (here: none) while it still takes out the rest of the move.
TEST(MeshAlignment, ASurfaceOfRevolutionDoesNotSpinAboutItsAxis) {
  const Mesh truth = Torus(0.1f, 0.04f);
  Similarity move;
  move.scale = 1.005;
  move.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(0.3), glm::dvec3(1, 0, 0)));
  move.translation = {0.001, 0.0005, -0.001};
  MeshAlignmentOptions options;
  options.samples = 20000;
  options.reference_samples = 300000;
  Mesh recon = TransformMesh(truth, Inverse(move));
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.0003f);
  for (glm::vec3& p : recon.positions) p += glm::vec3(noise(rng), noise(rng), noise(rng));
  const MeshAlignment a = AlignMeshToReference(recon, truth, options);
  EXPECT_NEAR(a.similarity.scale, move.scale, 5e-4);
  EXPECT_LT(RotationAngleDeg(a.similarity.rotation, move.rotation), 0.02);
  const glm::dvec3 rim(0.14, 0.0, 0.0);  // on the outer equator: a spin would move it
  EXPECT_LT(glm::length(a.similarity.Apply(rim) - move.Apply(rim)), 1e-4);
}

TEST(MeshAlignment, TheSameMeshStaysWhereItIs) {
  const Mesh truth = SampleTruthMesh();
  MeshAlignmentOptions options;
  options.samples = 10000;
  options.reference_samples = 200000;
  const MeshAlignment a = AlignMeshToReference(truth, truth, options);
  EXPECT_NEAR(a.similarity.scale, 1.0, 1e-4);
  EXPECT_LT(RotationAngleDeg(a.similarity.rotation, glm::dmat3(1.0)), 0.01);
  EXPECT_LT(glm::length(a.similarity.translation), 2e-5);
}

TEST(MeshAlignment, SurfacesFarApartAreRefused) {
  const Mesh truth = SampleTruthMesh();
  Similarity away;
  away.translation = {1.0, 0.0, 0.0};
  MeshAlignmentOptions options;
  options.samples = 1000;
  options.reference_samples = 10000;
  try {
    AlignMeshToReference(TransformMesh(truth, away), truth, options);
    ADD_FAILURE() << "aligned surfaces a metre apart";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("within"), std::string::npos) << e.what();
  }
  options.keep_fraction = 0;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace relume
