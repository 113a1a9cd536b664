// What relight and evaluate share: choosing render options from the command line; and what
// relight adds: display options, light rigs, and writing a rendered view as EXR and PNG.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "relume/image.h"
#include "relume/json_io.h"
#include "relume/light.h"
#include "relume/render.h"
#include "relume/tone_map.h"

namespace relume {

struct RenderFlags {
  std::string method = "ibr";
  RenderOptions options;
  bool no_shadows = false;
  bool no_lobe_transport = false;

  // Defaults for measuring a renderer against ground truth rather than previewing: enough light
  // samples and indirect paths that the render's own noise stays below the fit's error (4x the
  // light samples and 16x the paths of relight's defaults).
  static RenderFlags ForMeasurement();

  void Declare(CLI::App& app);
  RenderOptions Resolve() const;  // validated
  Json ToJson() const;
};

struct DisplayFlags {
  std::string tone_map = "srgb";
  DisplayOptions options;

  void Declare(CLI::App& app);
  DisplayOptions Resolve() const;  // validated
  Json ToJson() const;
};

// What relight renders from a light file: each light on its own (a rig of one) and each rig,
// or only those named in `only` (an unknown name is an error listing the names there are).
std::vector<LightRig> RenderedRigs(const LightSetup& setup, const std::vector<std::string>& only);

// A rig's rendering: the sum of its members' renderings times their scales (alpha: coverage).
Image RenderRig(const Renderer& renderer, const Camera& view, const LightSetup& setup,
                const LightRig& rig, const RenderOptions& options);

// Writes `<stem>.exr` (linear RGBA times the exposure) and `<stem>.png` (tone mapped; opaque,
// or with alpha when `display.transparent`) into `dir`.
void WriteRendering(const std::filesystem::path& dir, const std::string& stem, const Image& rgba,
                    const DisplayOptions& display = {});

}  // namespace relume
