// The texel atlas and sample stacks: rasterisation, gutters, file round trips, hostile files.
#include "relume/texel_samples.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "quad_mesh.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/image.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A 1 m x 1 m quad in z = 0: world (x, y) = uv mapped from [u0, u1] x [v0, v1] to [0,1]^2.
Mesh QuadMesh(float u0, float v0, float u1, float v1) {
  return testing::SquareMesh({0.5f, 0.5f, 0.0f}, 0.5f, {u0, v0}, {u1, v1});
}

void WriteBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

template <typename F>
void ExpectRelumeError(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error (expected \"" << needle << "\")";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a relume::Error: " << e.what();
  }
}

TEST(RasterizeAtlas, FullQuadCoversEveryTexel) {
  const int res = 32;
  const TexelAtlas atlas = RasterizeAtlas(QuadMesh(0, 0, 1, 1), res);
  EXPECT_EQ(atlas.resolution, res);
  EXPECT_EQ(atlas.Count(), size_t(res * res));
  for (uint8_t in : atlas.inside) EXPECT_EQ(in, 1);
  // Texel (x, y) centre is uv ((x+.5)/res, 1 - (y+.5)/res) = world position.
  for (int y = 0; y < res; y += 7) {
    for (int x = 0; x < res; x += 5) {
      const int i = atlas.Lookup(x, y);
      ASSERT_GE(i, 0);
      EXPECT_EQ(atlas.texel_of_index[i], uint32_t(y * res + x));
      EXPECT_NEAR(atlas.positions[i].x, (x + 0.5f) / res, 1e-5f);
      EXPECT_NEAR(atlas.positions[i].y, 1.0f - (y + 0.5f) / res, 1e-5f);
      EXPECT_NEAR(atlas.positions[i].z, 0.0f, 1e-6f);
      EXPECT_NEAR(atlas.normals[i].z, 1.0f, 1e-5f);
    }
  }
  EXPECT_EQ(atlas.Lookup(-1, 0), -1);
  EXPECT_EQ(atlas.Lookup(0, res), -1);
}

TEST(RasterizeAtlas, PartialChartHasGutter) {
  // The chart spans texels [8, 24) in x and y at resolution 32 (uv 0.25 .. 0.75).
  const int res = 32;
  const TexelAtlas atlas = RasterizeAtlas(QuadMesh(0.25f, 0.25f, 0.75f, 0.75f), res);
  size_t inside = 0, gutter = 0;
  for (size_t i = 0; i < atlas.Count(); ++i) (atlas.inside[i] ? inside : gutter)++;
  EXPECT_EQ(inside, 16u * 16u);
  // One texel ring around the 16x16 chart (18^2 - 16^2 = 68); the diagonal corner texels are
  // 0.5*sqrt(2) ~ 0.71 px from the chart, within the 1.5 px gutter.
  EXPECT_EQ(gutter, 18u * 18u - 16u * 16u);
  EXPECT_EQ(atlas.Lookup(6, 16), -1);
  EXPECT_EQ(atlas.Lookup(16, 25), -1);
  // Inside texel (8, 8): uv centre (8.5/32, 1 - 8.5/32); world = (uv - 0.25) * 2.
  const int corner = atlas.Lookup(8, 8);
  ASSERT_GE(corner, 0);
  EXPECT_EQ(atlas.inside[corner], 1);
  EXPECT_NEAR(atlas.positions[corner].x, (8.5f / 32 - 0.25f) * 2, 1e-5f);
  EXPECT_NEAR(atlas.positions[corner].y, (1 - 8.5f / 32 - 0.25f) * 2, 1e-5f);
  // Gutter texel (7, 12) left of the chart: clamps to the chart's edge x = 0 at the same row.
  const int left = atlas.Lookup(7, 12);
  ASSERT_GE(left, 0);
  EXPECT_EQ(atlas.inside[left], 0);
  EXPECT_NEAR(atlas.positions[left].x, 0.0f, 1e-5f);
  EXPECT_NEAR(atlas.positions[left].y, (1 - 12.5f / 32 - 0.25f) * 2, 1e-5f);
  // Gutter texel (24, 24) at the bottom right corner (u 0.75, v 0.25): world (1, 0).
  const int diag = atlas.Lookup(24, 24);
  ASSERT_GE(diag, 0);
  EXPECT_EQ(atlas.inside[diag], 0);
  EXPECT_NEAR(atlas.positions[diag].x, 1.0f, 1e-5f);
  EXPECT_NEAR(atlas.positions[diag].y, 0.0f, 1e-5f);
  // Positions interpolate linearly between texels of the interior.
  const int a = atlas.Lookup(10, 12), b = atlas.Lookup(12, 12), m = atlas.Lookup(11, 12);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_GE(m, 0);
  EXPECT_NEAR(glm::length(atlas.positions[m] - 0.5f * (atlas.positions[a] + atlas.positions[b])),
              0.0f, 1e-5f);
}

TEST(RasterizeAtlas, RefusesBadInput) {
  Mesh no_uvs = QuadMesh(0, 0, 1, 1);
  no_uvs.corner_uvs.clear();
  ExpectRelumeError([&] { RasterizeAtlas(no_uvs, 32); }, "UV");
  ExpectRelumeError([&] { RasterizeAtlas(QuadMesh(0, 0, 1, 1), 2); }, "resolution");
  // UVs entirely outside [0,1]: nothing covered.
  ExpectRelumeError([&] { RasterizeAtlas(QuadMesh(2, 2, 3, 3), 32); }, "cover no texel");
}

class TexelFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir("texel-files");
    atlas_ = RasterizeAtlas(QuadMesh(0.25f, 0.25f, 0.75f, 0.75f), 32);
    stack_.offsets.push_back(0);
    for (size_t t = 0; t < atlas_.Count(); ++t) {
      for (uint32_t p = 0; p < uint32_t(t % 4); ++p) {
        stack_.obs.push_back({p, glm::vec3(float(t), 0.5f * float(p), -0.25f)});
      }
      stack_.offsets.push_back(stack_.obs.size());
    }
    WriteAtlas(dir_ / "atlas.bin", atlas_);
    WriteSampleStack(dir_ / "samples.bin", stack_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  TexelAtlas atlas_;
  SampleStack stack_;
};

TEST_F(TexelFilesTest, RoundTrip) {
  const TexelAtlas a = ReadAtlas(dir_ / "atlas.bin");
  EXPECT_EQ(a.resolution, atlas_.resolution);
  EXPECT_EQ(a.index_of_texel, atlas_.index_of_texel);
  EXPECT_EQ(a.texel_of_index, atlas_.texel_of_index);
  EXPECT_EQ(a.inside, atlas_.inside);
  ASSERT_EQ(a.Count(), atlas_.Count());
  for (size_t i = 0; i < a.Count(); ++i) {
    EXPECT_EQ(a.positions[i], atlas_.positions[i]);
    EXPECT_EQ(a.normals[i], atlas_.normals[i]);
  }
  const SampleStack s = ReadSampleStack(dir_ / "samples.bin", atlas_.Count(), 3);
  EXPECT_EQ(s.offsets, stack_.offsets);
  ASSERT_EQ(s.obs.size(), stack_.obs.size());
  for (size_t i = 0; i < s.obs.size(); ++i) {
    EXPECT_EQ(s.obs[i].photo, stack_.obs[i].photo);
    EXPECT_EQ(s.obs[i].radiance, stack_.obs[i].radiance);
  }
  EXPECT_EQ(s.CountAt(3), 3u);
  EXPECT_EQ(s.Begin(3)->photo, 0u);
}

TEST_F(TexelFilesTest, EmptyStackRoundTrip) {
  SampleStack empty;
  empty.offsets.assign(atlas_.Count() + 1, 0);
  WriteSampleStack(dir_ / "empty.bin", empty);
  const SampleStack s = ReadSampleStack(dir_ / "empty.bin", atlas_.Count(), 0);
  EXPECT_EQ(s.TexelCount(), atlas_.Count());
  EXPECT_TRUE(s.obs.empty());
}

TEST_F(TexelFilesTest, TruncatedFilesRefused) {
  for (const char* name : {"atlas.bin", "samples.bin"}) {
    SCOPED_TRACE(name);
    const std::vector<uint8_t> bytes = ReadBinaryFile(dir_ / name);
    for (size_t keep : {size_t(0), size_t(4), size_t(8), size_t(15), size_t(20), bytes.size() / 2,
                        bytes.size() - 1}) {
      SCOPED_TRACE(keep);
      const fs::path cut = dir_ / (std::string("cut-") + name);
      WriteBytes(cut, std::vector<uint8_t>(bytes.begin(), bytes.begin() + keep));
      if (std::string(name) == "atlas.bin") {
        EXPECT_THROW(ReadAtlas(cut), Error);
      } else {
        EXPECT_THROW(ReadSampleStack(cut, atlas_.Count(), 3), Error);
      }
    }
  }
}

TEST_F(TexelFilesTest, TrailingBytesRefused) {
  std::vector<uint8_t> bytes = ReadBinaryFile(dir_ / "atlas.bin");
  bytes.push_back(0);
  WriteBytes(dir_ / "long.bin", bytes);
  EXPECT_THROW(ReadAtlas(dir_ / "long.bin"), Error);
}

TEST_F(TexelFilesTest, WrongHeadersRefused) {
  // Magic swapped: an atlas is not a sample stack and vice versa.
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "atlas.bin", atlas_.Count(), 3); },
                    "not a relume sample stack");
  ExpectRelumeError([&] { ReadAtlas(dir_ / "samples.bin"); }, "not a relume texel atlas");
  // Atlas: absurd resolution and a texel count that does not fit.
  std::vector<uint8_t> bytes = ReadBinaryFile(dir_ / "atlas.bin");
  std::vector<uint8_t> bad = bytes;
  const uint32_t huge = 1u << 30;
  std::memcpy(bad.data() + 8, &huge, 4);
  WriteBytes(dir_ / "bad.bin", bad);
  ExpectRelumeError([&] { ReadAtlas(dir_ / "bad.bin"); }, "implausible");
  bad = bytes;
  const uint64_t count = uint64_t(1) << 62;
  std::memcpy(bad.data() + 12, &count, 8);
  WriteBytes(dir_ / "bad.bin", bad);
  EXPECT_THROW(ReadAtlas(dir_ / "bad.bin"), Error);
  // A repeated texel index.
  bad = bytes;
  std::memcpy(bad.data() + 20 + 4, bad.data() + 20, 4);
  WriteBytes(dir_ / "bad.bin", bad);
  ExpectRelumeError([&] { ReadAtlas(dir_ / "bad.bin"); }, "repeated");
  // Stack: wrong texel count, huge sample count, photo out of range, decreasing offsets.
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "samples.bin", atlas_.Count() + 1, 3); },
                    "texels");
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "samples.bin", atlas_.Count(), 2); },
                    "out of range");
  bytes = ReadBinaryFile(dir_ / "samples.bin");
  bad = bytes;
  const uint64_t many = ~uint64_t(0) / 2;
  std::memcpy(bad.data() + 16, &many, 8);
  WriteBytes(dir_ / "bad.bin", bad);
  EXPECT_THROW(ReadSampleStack(dir_ / "bad.bin", atlas_.Count(), 3), Error);
  bad = bytes;
  const uint64_t big_offset = 1000;
  std::memcpy(bad.data() + 24 + 8 * 2, &big_offset, 8);  // offsets[2] > offsets[3]
  WriteBytes(dir_ / "bad.bin", bad);
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "bad.bin", atlas_.Count(), 3); }, "decrease");
  // A NaN radiance.
  bad = bytes;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const size_t obs_start = 24 + 8 * (atlas_.Count() + 1);
  std::memcpy(bad.data() + obs_start + 4, &nan, 4);
  WriteBytes(dir_ / "bad.bin", bad);
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "bad.bin", atlas_.Count(), 3); }, "non-finite");
}

// Clipped channels are a bit each; a version-2 file's flag 1 (it kept no channels) reads as
// all three clipped, and a flag that names no channel combination is refused.
TEST_F(TexelFilesTest, SaturationFlagsPerChannel) {
  stack_.obs[0].saturated = 4u;  // blue only
  stack_.obs[1].saturated = kAllChannelsClipped;
  WriteSampleStack(dir_ / "flags.bin", stack_);
  SampleStack s = ReadSampleStack(dir_ / "flags.bin", atlas_.Count(), 3);
  EXPECT_EQ(s.obs[0].saturated, 4u);
  EXPECT_EQ(s.obs[1].saturated, kAllChannelsClipped);
  EXPECT_EQ(s.obs[2].saturated, 0u);

  std::vector<uint8_t> bytes = ReadBinaryFile(dir_ / "samples.bin");  // no flag set
  const size_t flag0 = 24 + 8 * (atlas_.Count() + 1) + 16;  // photo, radiance, then the flag
  const uint32_t old_flag = 1;
  std::memcpy(bytes.data() + flag0, &old_flag, 4);
  std::vector<uint8_t> version2 = bytes;
  version2[7] = '2';
  WriteBytes(dir_ / "v2.bin", version2);
  s = ReadSampleStack(dir_ / "v2.bin", atlas_.Count(), 3);
  EXPECT_EQ(s.obs[0].saturated, kAllChannelsClipped);
  EXPECT_EQ(s.obs[2].saturated, 0u);
  // Version 2 knew only 0 and 1; version 3 only the three channels' bits.
  version2 = bytes;
  version2[7] = '2';
  const uint32_t four = 4, eight = 8;
  std::memcpy(version2.data() + flag0, &four, 4);
  WriteBytes(dir_ / "v2bad.bin", version2);
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "v2bad.bin", atlas_.Count(), 3); },
                    "saturation flag");
  std::memcpy(bytes.data() + flag0, &eight, 4);
  WriteBytes(dir_ / "v3bad.bin", bytes);
  ExpectRelumeError([&] { ReadSampleStack(dir_ / "v3bad.bin", atlas_.Count(), 3); },
                    "saturation flag");
}

TEST_F(TexelFilesTest, MissingFileNamesIt) {
  ExpectRelumeError([&] { ReadAtlas(dir_ / "nope.bin"); }, "nope.bin");
}

}  // namespace
}  // namespace relume
