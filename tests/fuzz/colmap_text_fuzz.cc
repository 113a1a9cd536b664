// A COLMAP text model folder (ReadColmapModel): the input is cameras.txt, images.txt and
// points3D.txt joined by kFileSeparator.
#include "fuzz_common.h"
#include "relume/colmap_model.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = relume::fuzz::WriteColmapModel(data, size, ".txt");
  return relume::fuzz::Accepting([&] { relume::ReadColmapModel(dir); });
}
