// The renderer's options: names of its methods and the ranges it accepts.
#include <string>

#include "relume/error.h"
#include "relume/pixel_filter.h"
#include "relume/render.h"

namespace relume {

RenderMethod ParseRenderMethod(const std::string& name) {
  if (name == "ibr") return RenderMethod::kIbr;
  if (name == "fitted") return RenderMethod::kFitted;
  Fail("unknown render method \"{}\" (ibr or fitted)", name);
}

const char* RenderMethodName(RenderMethod method) {
  return method == RenderMethod::kIbr ? "ibr" : "fitted";
}

void RenderOptions::Check() const {
  if (pixel_samples < 1 || pixel_samples > 256) Fail("--pixel-samples must be in [1, 256]");
  if (edge_samples < 0 || edge_samples > 4096) Fail("--edge-samples must be in [0, 4096]");
  if (!(pixel_filter_radius > 0.0f && pixel_filter_radius <= PixelFilter::kMaxRadius)) {
    Fail("--pixel-filter-radius must be in (0, {}] px", PixelFilter::kMaxRadius);
  }
  if (irradiance_samples < 1 || irradiance_samples > 65536) {
    Fail("--irradiance-samples must be in [1, 65536]");
  }
  if (environment_samples < 1 || environment_samples > 65536) {
    Fail("--env-samples must be in [1, 65536]");
  }
  if (!(ibr_exponent > 0 && ibr_exponent < 10000)) Fail("--ibr-exponent must be positive");
  if (bounces < 0 || bounces > 16) Fail("--bounces must be in [0, 16]");
  if (indirect_samples < 1 || indirect_samples > 1024) {
    Fail("--indirect-samples must be in [1, 1024]");
  }
}

}  // namespace relume
