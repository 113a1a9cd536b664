// relume's cameras.json and the datasets' truth/eval camera layouts (ReadCamerasJson).
#include "fuzz_common.h"
#include "relume/camera.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = relume::fuzz::ScratchDir() / "cameras.json";
  relume::fuzz::WriteBytes(path, relume::fuzz::AsView(data, size));
  return relume::fuzz::Accepting([&] { relume::ReadCamerasJson(path); });
}
