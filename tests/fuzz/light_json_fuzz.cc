// Light files (ReadLights). An environment light may name env.exr, a small valid map written
// beside the file once, so the fuzzer also reaches the environment loader.
#include "fuzz_common.h"
#include "relume/image.h"
#include "relume/light.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  relume::Image env(8, 4, 3, 0.5f);
  env.At(3, 1, 0) = 4.0f;
  relume::WriteImage(relume::fuzz::ScratchDir() / "env.exr", env, /*full_float=*/true);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = relume::fuzz::ScratchDir() / "lights.json";
  relume::fuzz::WriteBytes(path, relume::fuzz::AsView(data, size));
  return relume::fuzz::Accepting([&] { relume::ReadLights(path); });
}
