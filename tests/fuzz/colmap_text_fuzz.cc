// A COLMAP text model folder (ReadColmapModel): the input is cameras.txt, images.txt and
// points3D.txt joined by kFileSeparator.
#include "fuzz_common.h"
#include "relume/colmap_model.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = relume::fuzz::ScratchDir() / "model";
  relume::fuzz::fs::create_directories(dir);
  const auto parts = relume::fuzz::SplitFiles(relume::fuzz::AsView(data, size), 3);
  relume::fuzz::WriteBytes(dir / "cameras.txt", parts[0]);
  relume::fuzz::WriteBytes(dir / "images.txt", parts[1]);
  relume::fuzz::WriteBytes(dir / "points3D.txt", parts[2]);
  return relume::fuzz::Accepting([&] { relume::ReadColmapModel(dir); });
}
