// A COLMAP binary model folder (ReadColmapModel): the input is cameras.bin, images.bin and
// points3D.bin joined by kFileSeparator.
#include "fuzz_common.h"
#include "relume/colmap_model.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = relume::fuzz::WriteColmapModel(data, size, ".bin");
  return relume::fuzz::Accepting([&] { relume::ReadColmapModel(dir); });
}
