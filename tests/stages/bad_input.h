// Shared by the bad-input tests: a copy of pipeline_test's base workspace (built once under a
// lock) and of the shoot to break, and the checks every case makes: a non-zero exit that is
// not a crash, a message naming the offending file, and earlier results left exactly as they
// were (no half-written stage, no staging folder left behind).
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "relume/files.h"
#include "stage_runner.h"
#include "test_paths.h"

namespace relume {

namespace fs = std::filesystem;

using testing::BaseWorkspace;
using testing::Exec;
using testing::Result;
using testing::RunArgs;
using testing::Suzanne;

inline bool Mentions(const Result& r, const std::string& what) {
  return r.output.find(what) != std::string::npos;
}

// Fingerprint of a stage folder: its record (key, outputs' checksums and time).
inline std::string StageFingerprint(const fs::path& ws, const std::string& stage) {
  const fs::path record = ws / stage / "record.json";
  if (!fs::exists(record)) return "(none)";
  return Sha256File(record) + Sha256Tree(ws / stage);
}

inline void ExpectNoStaging(const fs::path& ws) {
  if (!fs::exists(ws)) return;
  for (const auto& entry : fs::directory_iterator(ws)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".staging-"), std::string::npos) << entry.path();
    EXPECT_EQ(name.find(".old-"), std::string::npos) << entry.path();
  }
}

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Suzanne().empty()) GTEST_SKIP() << "no suzanne shoot";
    dir_ = testing::TempDir(std::string("bad-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    truth_ = Suzanne() / "truth";
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }
  // A copy of the shoot to break and a copy of the base workspace that is up to date with it.
  void CopyShootAndWorkspace() {
    shoot_ = dir_ / "shoot";
    fs::copy(Suzanne() / "shoot", shoot_, fs::copy_options::recursive);
    ws_ = dir_ / "ws";
    fs::copy(BaseWorkspace(), ws_, fs::copy_options::recursive);
    fs::remove(ws_ / ".lock");
    for (const char* s : {"sfm", "mesh", "separate", "fit", "bundle"}) {
      before_[s] = StageFingerprint(ws_, s);
    }
  }
  Result RelumeRun(const std::vector<std::string>& extra, const fs::path& mesh = {}) {
    return Exec("relume", RunArgs(shoot_, ws_, truth_, extra, mesh), dir_);
  }
  // Every stage from `first` on is exactly as before.
  void ExpectIntactFrom(const std::string& first) {
    bool check = false;
    for (const char* s : {"sfm", "mesh", "separate", "fit", "bundle"}) {
      check |= first == s;
      if (check) {
        EXPECT_EQ(StageFingerprint(ws_, s), before_[s]) << s << " changed";
      }
    }
    EXPECT_TRUE(fs::exists(ws_ / "bundle" / "manifest.json"));
    ExpectNoStaging(ws_);
  }
  // Failed cleanly: non-zero, not killed by a signal (the shell reports those as 128 + n).
  void ExpectFailure(const Result& r, const std::string& names) {
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_LT(r.status, 128) << "crashed\n" << r.output;
    EXPECT_TRUE(Mentions(r, names)) << "expected the message to name " << names << "\n" << r.output;
    EXPECT_FALSE(Mentions(r, "unexpected error")) << r.output;
    // The first error line, for whoever reads the test log.
    const size_t at = r.output.find("error");
    if (at != std::string::npos) {
      const size_t begin = r.output.rfind('\n', at) + 1;
      std::printf("refused (exit %d): %s\n", r.status,
                  r.output.substr(begin, r.output.find('\n', at) - begin).c_str());
    }
  }
  fs::path dir_, truth_, shoot_, ws_;
  std::map<std::string, std::string> before_;
};

// relight of the base bundle with a light file under test, cheap render settings.
class BadLightsTest : public BadInputTest {
 protected:
  Result Relight(const fs::path& lights) {
    return Exec("relume",
                {"relight", "--bundle", (BaseWorkspace() / "bundle").string(), "--out",
                 (dir_ / "out").string(), "--lights", lights.string(), "--method", "fitted",
                 "--pixel-samples", "1", "--env-samples", "4"},
                dir_);
  }
};

}  // namespace relume
