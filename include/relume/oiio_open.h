// Opening an image file with OpenImageIO from many threads at once.
#pragma once

#include <filesystem>
#include <memory>

#include <OpenImageIO/imageio.h>

namespace relume {

// OIIO::ImageInput::open, one call at a time: OpenImageIO 2.4 (Debian 12) parses a JPEG's ICC
// profile in decode_icc_profile with shared state and crashes when two threads open JPEGs
// together (OpenImageIO issue #3756; the Rodin's photos carry profiles). Reading the pixels
// afterwards stays parallel. Returns null on failure, with the reason in OIIO::geterror().
std::unique_ptr<OIIO::ImageInput> OpenImageInput(const std::filesystem::path& path,
                                                 const OIIO::ImageSpec* config = nullptr);

}  // namespace relume
