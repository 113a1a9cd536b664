#include "relume/oiio_open.h"

#include <mutex>

namespace relume {

std::unique_ptr<OIIO::ImageInput> OpenImageInput(const std::filesystem::path& path,
                                                 const OIIO::ImageSpec* config) {
  static std::mutex open_mutex;
  const std::lock_guard<std::mutex> lock(open_mutex);
  return OIIO::ImageInput::open(path.string(), config);
}

}  // namespace relume
