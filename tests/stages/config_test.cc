// Shoot configuration through `relume run` and `relume config`: defaults generated from the
// stages, SHOOT/relume.toml and --config layered under the command line, WS/config.toml, and
// a changed value rerunning exactly the stages it concerns.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "relume/config.h"
#include "relume/files.h"
#include "relume/json_io.h"
#include "shoot_copy.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using testing::Exec;
using testing::Result;

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

TEST(Config, DefaultsComeFromEveryStageAndReadBack) {
  const fs::path dir = testing::TempDir("config_defaults");
  const Result r = Exec("relume", {"config", "--defaults"}, dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* table : {"[sfm]", "[mesh]", "[separate]", "[fit]", "[bake]", "[relight]"}) {
    EXPECT_TRUE(Contains(r.output, table)) << table << "\n" << r.output;
  }
  EXPECT_TRUE(Contains(r.output, "# Atlas texels per side\nresolution = 1024\n")) << r.output;
  EXPECT_TRUE(Contains(r.output, "method = \"ibr\"")) << r.output;
  // Each stage's own --print-defaults is the source: its options all appear.
  const Result fit = Exec("relume_fit", {"--print-defaults"}, dir);
  ASSERT_EQ(fit.status, 0) << fit.output;
  // Named: a range-for over a member of a temporary would outlive it (ASan found this).
  const Json fit_defaults = Json::parse(fit.output);
  for (const Json& o : fit_defaults.at("options")) {
    EXPECT_TRUE(Contains(r.output, "\n" + o.at("name").get<std::string>() + " = ")) << o.dump();
  }
  // The defaults are a valid configuration, and read back to themselves.
  WriteTextFileAtomic(dir / "defaults.toml", r.output);
  const Result back = Exec("relume", {"config", "--config", (dir / "defaults.toml").string()}, dir);
  ASSERT_EQ(back.status, 0) << back.output;
  WriteTextFileAtomic(dir / "back.toml", back.output);
  EXPECT_EQ(ReadTomlFile(dir / "back.toml"), ReadTomlFile(dir / "defaults.toml"));
}

TEST(Config, AStageOptionOnRelumeRunSaysWhereItGoes) {
  const fs::path dir = testing::TempDir("config_stray");
  const fs::path ws = dir / "ws";
  const Result r = Exec("relume",
                        {"run", (testing::SampleShoot() / "shoot").string(), "-w", ws.string(),
                         "--pixel-samples", "4", "--iterations=20", "--no-such-thing"},
                        dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(Contains(r.output, "--pixel-samples 4 --iterations=20 --no-such-thing")) << r.output;
  EXPECT_TRUE(Contains(r.output, "the relight stage")) << r.output;
  EXPECT_TRUE(Contains(r.output, "  [relight]\n  pixel-samples = 4\n")) << r.output;
  EXPECT_TRUE(Contains(r.output, "  [fit]\n  iterations = 20\n")) << r.output;
  EXPECT_FALSE(fs::exists(ws)) << "nothing is run or written";
  fs::remove_all(dir);
}

TEST(Config, BadFilesAreRefusedNamingFileAndKey) {
  const fs::path dir = testing::TempDir("config_bad");
  const fs::path shoot = testing::CopyShoot(dir / "shoot", 16, 16);
  struct Case {
    std::string toml, needle;
  };
  for (const Case& c :
       {Case{"[separate]\nresolutoin = 32\n", "[separate] resolutoin: no such"},
        Case{"[separate]\nresolution = \"big\"\n", "[separate] resolution: expected an integer"},
        Case{"[fitting]\niterations = 3\n", "[fitting]: no such stage"},
        Case{"iterations = 3\n", "iterations: settings belong in a stage"},
        Case{"[fit\n", "bad.toml:1:"}}) {
    WriteTextFileAtomic(dir / "bad.toml", c.toml);
    const Result r = Exec("relume",
                          {"run", shoot.string(), "-w", (dir / "ws").string(), "--config",
                           (dir / "bad.toml").string()},
                          dir);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_TRUE(Contains(r.output, (dir / "bad.toml").string())) << r.output;
    EXPECT_TRUE(Contains(r.output, c.needle)) << c.needle << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "ws" / "sfm")) << "no stage may run on a bad configuration";
  }
  // A stage given a configuration directly checks its own table the same way.
  WriteTextFileAtomic(dir / "bad.toml", "[fit]\niterations = 2.5\n");
  const Result r = Exec(
      "relume_fit",
      {shoot.string(), "-w", (dir / "ws").string(), "--config", (dir / "bad.toml").string()}, dir);
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(Contains(r.output, "bad.toml: [fit] iterations: expected an integer")) << r.output;
}

// Which stages skipped ("is up to date") in a run's output, as "sfm mesh ...".
std::string Skipped(const std::string& output) {
  std::string out;
  for (const char* stage : {"sfm", "mesh", "separate", "fit", "bundle"}) {
    if (Contains(output, std::string(stage) + " is up to date")) {
      out += (out.empty() ? "" : " ") + std::string(stage);
    }
  }
  return out;
}

TEST(Config, ChangedValuesRerunExactlyTheirStages) {
  const fs::path dir = testing::TempDir("config_rerun");
  const fs::path shoot = testing::CopyShoot(dir / "shoot", 4, 32, "\n[fit]\niterations = 10\n");
  const fs::path ws = dir / "ws";
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", shoot.string(), "-w", ws.string(), "--to", "bake"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = Exec("relume", args, dir);
    EXPECT_EQ(r.status, 0) << r.output;
    return r.output;
  };
  EXPECT_EQ(Skipped(run({})), "");
  // The resolved configuration is saved, with the shoot's relative paths made absolute.
  const Json saved = ReadTomlFile(ws / "config.toml");
  EXPECT_EQ(saved["separate"]["resolution"], 32);
  EXPECT_EQ(saved["fit"]["iterations"], 10);
  EXPECT_EQ(saved["sfm"]["import-cameras"], fs::absolute(shoot / "cameras.json").string());
  EXPECT_EQ(saved["fit"]["min-samples"], 3);  // a default
  EXPECT_EQ(ReadJsonFile(ws / "fit" / "record.json")["parameters"]["config"]["iterations"], 10);
  EXPECT_EQ(Skipped(run({})), "sfm mesh separate fit bundle");

  // A fit value reruns fit and what depends on it only.
  WriteTextFileAtomic(shoot / "relume.toml",
                      ReadTextFile(shoot / "relume.toml") + "min-samples = 4\n");
  EXPECT_EQ(Skipped(run({})), "sfm mesh separate");
  EXPECT_EQ(ReadTomlFile(ws / "config.toml")["fit"]["min-samples"], 4);

  // --config lays over the shoot's file, the command line over both.
  WriteTextFileAtomic(dir / "over.toml", "[separate]\nresolution = 24\n");
  EXPECT_EQ(Skipped(run({"--config", (dir / "over.toml").string(), "--resolution", "40"})),
            "sfm mesh");
  EXPECT_EQ(ReadTomlFile(ws / "config.toml")["separate"]["resolution"], 40);
  EXPECT_EQ(ReadJsonFile(ws / "separate" / "record.json")["parameters"]["resolution"], 40);
  EXPECT_EQ(Skipped(run({"--config", (dir / "over.toml").string()})), "sfm mesh");
  EXPECT_EQ(ReadTomlFile(ws / "config.toml")["separate"]["resolution"], 24);
}

}  // namespace
}  // namespace relume
