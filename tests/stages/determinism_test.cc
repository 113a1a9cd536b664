// Same inputs and parameters give a bit-identical bundle: two independent runs into two
// workspaces must list the same files with the same SHA-256 in their manifests, and the
// manifests themselves (provenance included: no timings) must be byte for byte the same.
#include <gtest/gtest.h>

#include <filesystem>

#include "relume/files.h"
#include "relume/json_io.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using testing::Exec;
using testing::Result;

TEST(Determinism, TwoRunsGiveTheSameBundle) {
  const fs::path suzanne = testing::Suzanne();
  if (suzanne.empty()) GTEST_SKIP() << "no suzanne shoot";
  const fs::path dir = testing::TempDir("determinism");
  Json files[2];
  std::string manifest_sha[2];
  for (int run = 0; run < 2; ++run) {
    const fs::path ws = dir / ("ws" + std::to_string(run));
    const Result r = Exec("relume",
                          testing::RunArgs(suzanne / "shoot", ws, suzanne / "truth",
                                           {"--to", "bake"}, {}, "64"),
                          dir);
    ASSERT_EQ(r.status, 0) << r.output;
    files[run] = ReadJsonFile(ws / "bundle" / "manifest.json").at("files");
    manifest_sha[run] = Sha256File(ws / "bundle" / "manifest.json");
  }
  ASSERT_FALSE(files[0].empty());
  EXPECT_EQ(files[0].dump(), files[1].dump());
  EXPECT_EQ(manifest_sha[0], manifest_sha[1])
      << "manifest.json differs: " << (dir / "ws0" / "bundle") << " vs " << (dir / "ws1" / "bundle");
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace relume
