// What relight and evaluate share: choosing render options from the command line and writing
// a rendered view as linear EXR and sRGB PNG.
#pragma once

#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "relume/image.h"
#include "relume/json_io.h"
#include "relume/render.h"

namespace relume {

struct RenderFlags {
  std::string method = "ibr";
  RenderOptions options;
  bool no_shadows = false;

  void Declare(CLI::App& app);
  RenderOptions Resolve() const;  // validated
  Json ToJson() const;
};

// Writes `<stem>.exr` (linear RGBA) and `<stem>.png` (sRGB) into `dir`.
void WriteRendering(const std::filesystem::path& dir, const std::string& stem, const Image& rgba);

}  // namespace relume
