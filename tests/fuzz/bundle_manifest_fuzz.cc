// A hostile bundle manifest (ValidateBundle): the input is manifest.json in a bundle folder
// that also holds a small plain file (mesh.obj), a sub-folder (maps/) and a symbolic link
// leading out of the bundle (link.obj -> the scratch folder's secret.txt), so paths, sizes,
// checksums and links are all reachable.
#include <filesystem>

#include "fuzz_common.h"
#include "relume/bundle.h"

namespace {
const relume::fuzz::fs::path& BundleDir() {
  static const auto dir = relume::fuzz::ScratchDir() / "bundle";
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = relume::fuzz::fs;
  relume::fuzz::Quiet();
  fs::create_directories(BundleDir() / "maps");
  relume::fuzz::WriteBytes(BundleDir() / "mesh.obj", "v 0 0 0\n");
  relume::fuzz::WriteBytes(relume::fuzz::ScratchDir() / "secret.txt", "outside\n");
  std::error_code ec;
  fs::create_symlink(relume::fuzz::ScratchDir() / "secret.txt", BundleDir() / "link.obj", ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  relume::fuzz::WriteBytes(BundleDir() / "manifest.json", relume::fuzz::AsView(data, size));
  return relume::fuzz::Accepting([&] { relume::ValidateBundle(BundleDir()); });
}
