// Where tests find their data: the project's data-samples/ (always there) and the shared
// datasets beside the checkout (present in CI; tests that need them skip without).
#pragma once

#include <filesystem>
#include <string>

namespace relume::testing {

std::filesystem::path SourceDir();
std::filesystem::path BinDir();
std::filesystem::path SampleShoot();          // data-samples/suzanne (shoot + truth subset)
std::filesystem::path SharedDataset(const std::string& name);  // empty when absent
// A fresh empty folder under the system temp dir, unique to this test.
std::filesystem::path TempDir(const std::string& name);

}  // namespace relume::testing
