// The Snakemake workflow (workflow/Snakefile) over a collection of three small shoots: a
// local run builds every bundle and export, a second run has nothing to do, a changed
// setting in one shoot's relume.toml reruns that shoot's jobs only (and inside them only the
// stages it concerns), and the Slurm profile submits each job with the shoot's resources
// (through a stand-in sbatch that runs the job script here).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "relume/files.h"
#include "shoot_copy.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::Result;
using testing::Shell;

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

struct Collection {
  fs::path dir, shoots, out;

  explicit Collection(const std::string& name) : dir(testing::TempDir(name)) {
    shoots = dir / "shoots";
    out = dir / "out";
  }
  // snakemake on this collection with `extra` arguments (and `env` assignments before it);
  // caches and logs stay in `dir`.
  Result Snakemake(const std::string& extra, const std::string& env = "") const {
    return Shell("cd " + Quote(dir.string()) + " && " + env +
                     " XDG_CACHE_HOME=" + Quote((dir / "cache").string()) + " snakemake -s " +
                     Quote((testing::SourceDir() / "workflow" / "Snakefile").string()) + " -d " +
                     Quote(out.string()) + " --config collection=" + Quote(shoots.string()) +
                     " relume=" + Quote((testing::BinDir() / "relume").string()) + " " + extra,
                 dir);
  }
};

fs::file_time_type Time(const fs::path& p) { return fs::last_write_time(p); }

TEST(Snakemake, CollectionRunsOnceThenOnlyWhatChanged) {
  ASSERT_EQ(std::system("command -v snakemake > /dev/null 2>&1"), 0)
      << "snakemake is not installed (scripts/install-deps.sh installs it)";
  const Collection c("snakemake_local");
  for (const char* name : {"a", "b", "c"}) {
    testing::CopyShoot(c.shoots / name, 8, 32, "\n[workflow]\nthreads = 1\nmem_mb = 1000\n");
  }
  const Result first = c.Snakemake("--cores 2");
  ASSERT_EQ(first.status, 0) << first.output;
  for (const char* name : {"a", "b", "c"}) {
    const fs::path ws = c.out / name;
    EXPECT_TRUE(fs::exists(ws / "bundle" / "manifest.json")) << name;
    EXPECT_TRUE(fs::exists(ws / "config.toml")) << name;
    EXPECT_GT(fs::file_size(ws / "export" / (std::string(name) + ".glb")), 1000u) << name;
    for (const char* stage : {"sfm", "mesh", "separate", "fit", "bake"}) {
      EXPECT_TRUE(fs::exists(ws / "done" / (std::string(stage) + ".json"))) << name << stage;
    }
    const Result v = testing::Exec("relume", {"validate", (ws / "bundle").string()}, c.dir);
    EXPECT_EQ(v.status, 0) << v.output;
  }

  const Result again = c.Snakemake("--cores 2");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(Contains(again.output, "Nothing to be done")) << again.output;

  // One shoot's fit setting: only that shoot's jobs run, and in them only fit and bake work.
  const auto a_fit = Time(c.out / "a" / "done" / "fit.json");
  const auto b_fit = Time(c.out / "b" / "done" / "fit.json");
  WriteTextFileAtomic(c.shoots / "b" / "relume.toml",
                      ReadTextFile(c.shoots / "b" / "relume.toml") + "\n[fit]\niterations = 7\n");
  const Result plan = c.Snakemake("--cores 2 -n");
  EXPECT_EQ(plan.status, 0) << plan.output;
  EXPECT_TRUE(Contains(plan.output, "output: b/done/fit.json")) << plan.output;
  EXPECT_FALSE(Contains(plan.output, "output: a/")) << plan.output;
  EXPECT_FALSE(Contains(plan.output, "output: c/")) << plan.output;
  const Result changed = c.Snakemake("--cores 2");
  ASSERT_EQ(changed.status, 0) << changed.output;
  EXPECT_TRUE(
      Contains(ReadTextFile(c.out / "b" / "logs" / "separate.log"), "separate is up to date"));
  EXPECT_FALSE(Contains(ReadTextFile(c.out / "b" / "logs" / "fit.log"), "fit is up to date"));
  EXPECT_GT(Time(c.out / "b" / "done" / "fit.json"), b_fit);
  EXPECT_EQ(Time(c.out / "a" / "done" / "fit.json"), a_fit);
  const Result last = c.Snakemake("--cores 2 -n");
  EXPECT_TRUE(Contains(last.output, "Nothing to be done")) << last.output;
}

TEST(Snakemake, SlurmProfileSubmitsWithTheShootsResources) {
  ASSERT_EQ(std::system("command -v snakemake > /dev/null 2>&1"), 0)
      << "snakemake is not installed (scripts/install-deps.sh installs it)";
  const Collection c("snakemake_slurm");
  testing::CopyShoot(c.shoots / "s1", 16, 16,
                     "\n[workflow]\nthreads = 3\nmem_mb = 1234\n[workflow.mesh]\nmem_mb = 555\n");
  // A stand-in sbatch: logs its arguments and runs the job script at once.
  const fs::path bin = c.dir / "bin";
  fs::create_directories(bin);
  WriteTextFileAtomic(bin / "sbatch", "#!/bin/sh\necho \"$@\" >> " +
                                          Quote((c.dir / "sbatch.log").string()) +
                                          "\nfor last; do :; done\nsh \"$last\" >/dev/null 2>&1\n"
                                          "echo 4242\n");
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const fs::path profile = testing::SourceDir() / "workflow" / "profiles" / "slurm-sbatch";
  const Result submitted =
      c.Snakemake("--profile " + Quote(profile.string()) + " s1/done/sfm.json s1/done/mesh.json",
                  "PATH=" + Quote(bin.string()) + ":\"$PATH\"");
  ASSERT_EQ(submitted.status, 0) << submitted.output;
  EXPECT_TRUE(fs::exists(c.out / "s1" / "done" / "mesh.json")) << submitted.output;
  const std::string log = ReadTextFile(c.dir / "sbatch.log");
  EXPECT_TRUE(Contains(log, "--job-name=relume-sfm-s1 --cpus-per-task=3 --mem=1234")) << log;
  EXPECT_TRUE(Contains(log, "--job-name=relume-mesh-s1 --cpus-per-task=3 --mem=555")) << log;
  // The native Slurm executor's profile is valid too (a dry run: no cluster here).
  const Result dry = c.Snakemake(
      "-n --profile " + Quote((testing::SourceDir() / "workflow/profiles/slurm").string()));
  EXPECT_EQ(dry.status, 0) << dry.output;
}

}  // namespace
}  // namespace relume
