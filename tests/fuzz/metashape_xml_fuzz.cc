// Agisoft Metashape camera XML (ReadMetashapeXml).
#include "fuzz_common.h"
#include "relume/metashape.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  relume::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = relume::fuzz::ScratchDir() / "cameras.xml";
  relume::fuzz::WriteBytes(path, relume::fuzz::AsView(data, size));
  return relume::fuzz::Accepting([&] { relume::ReadMetashapeXml(path); });
}
