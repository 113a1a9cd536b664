// The report's Prediction section: every held-out photo (left out of separate and fit)
// re-rendered from its own pose under its own flash with both methods and compared with the
// photo's linear radiance where the object is, saturated pixels excluded.
#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/light.h"
#include "relume/metrics.h"
#include "relume/render.h"
#include "relume/report.h"
#include "relume/report_images.h"
#include "relume/stage.h"

namespace relume {

namespace fs = std::filesystem;
using report::Escape;
using report::Num;

namespace {

// Photo | ibr | fitted | |ibr - photo| | |fitted - photo|, display values, 4x error gain.
Image SideBySide(const Image& photo, const Image& ibr, const Image& fitted,
                 const std::vector<uint8_t>& mask, int panel_width) {
  // Cropped to the compared pixels with a margin, so the object fills the panels.
  glm::ivec2 lo(photo.width, photo.height), hi(-1, -1);
  for (int y = 0; y < photo.height; ++y) {
    for (int x = 0; x < photo.width; ++x) {
      if (!mask[size_t(y) * photo.width + x]) continue;
      lo = glm::min(lo, glm::ivec2(x, y));
      hi = glm::max(hi, glm::ivec2(x, y));
    }
  }
  if (hi.x < 0) lo = {0, 0}, hi = {photo.width - 1, photo.height - 1};
  const int margin = std::max(4, std::max(hi.x - lo.x, hi.y - lo.y) / 10);
  lo = glm::max(lo - margin, glm::ivec2(0));
  hi = glm::min(hi + margin, glm::ivec2(photo.width - 1, photo.height - 1));
  const glm::ivec2 crop = hi - lo + 1;
  const glm::ivec2 size = report::FitSize(crop.x, crop.y, panel_width);
  const int gap = 4;
  Image out(5 * size.x + 4 * gap, size.y, 3, 1.0f);
  auto error = [&](const Image& r) {
    Image e(photo.width, photo.height, 3, 0.0f);
    for (int y = 0; y < photo.height; ++y) {
      for (int x = 0; x < photo.width; ++x) {
        if (!mask[size_t(y) * photo.width + x]) {
          e.SetRgb(x, y, glm::vec3(0.92f));
          continue;
        }
        float d = 0;
        for (int c = 0; c < 3; ++c) {
          d += std::abs(LinearToSrgb(std::clamp(r.At(x, y, c), 0.0f, 1.0f)) -
                        LinearToSrgb(std::clamp(photo.At(x, y, c), 0.0f, 1.0f)));
        }
        e.SetRgb(x, y, report::Ramp(4.0f * d / 3.0f));
      }
    }
    return e;
  };
  auto display = [](const Image& linear) {
    Image d(linear.width, linear.height, 3);
    for (int y = 0; y < linear.height; ++y) {
      for (int x = 0; x < linear.width; ++x) {
        for (int c = 0; c < 3; ++c)
          d.At(x, y, c) = LinearToSrgb(std::clamp(linear.At(x, y, c), 0.0f, 1.0f));
      }
    }
    return d;
  };
  const Image panels[] = {display(photo), display(ibr), display(fitted), error(ibr), error(fitted)};
  for (int p = 0; p < 5; ++p) {
    const Image small =
        report::Resize(report::Crop(panels[p], lo.x, lo.y, crop.x, crop.y), size.x, size.y);
    for (int y = 0; y < size.y; ++y) {
      for (int x = 0; x < size.x; ++x) out.SetRgb(p * (size.x + gap) + x, y, small.Rgb(x, y));
    }
  }
  return out;
}

// Area-average downsampling of the photo and of its masks (a pixel counts when every source
// pixel under it is object and none is saturated).
struct Target {
  Image linear;
  std::vector<uint8_t> usable;  // object and not saturated (before the rendered alpha)
  bool has_mask = false;
};

Target LoadTarget(const Shoot& shoot, const std::string& name, int width, int height) {
  const Photo photo = ReadPhoto(shoot.ImagePath(name));
  const int w = photo.linear.width, h = photo.linear.height;
  Image usable(w, h, 1, 1.0f);
  for (size_t i = 0; i < photo.saturated.size(); ++i) {
    if (photo.saturated[i]) usable.pixels[i] = 0.0f;
  }
  Target t;
  const fs::path mask_path = shoot.MaskPath(name);
  if (!mask_path.empty()) {
    const Image mask = ReadImage(mask_path, true);
    if (mask.width != w || mask.height != h) {
      Fail("{}: mask is {}x{} but its photo is {}x{}", mask_path.string(), mask.width, mask.height,
           w, h);
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (mask.At(x, y, 0) < 0.5f) usable.At(x, y, 0) = 0.0f;
      }
    }
    t.has_mask = true;
  }
  t.linear =
      (width == w && height == h) ? photo.linear : report::Resize(photo.linear, width, height);
  const Image small = (width == w && height == h) ? usable : report::Resize(usable, width, height);
  t.usable.resize(size_t(width) * height);
  for (size_t i = 0; i < t.usable.size(); ++i) t.usable[i] = small.pixels[i] > 0.999f;
  return t;
}

}  // namespace

report::Section PredictionSection(const ReportContext& ctx, Json* json) {
  report::Section s{"prediction", "Prediction", ""};
  std::string why;
  if (!ctx.HasRecord("mesh")) {
    why = "No prediction: there is no mesh yet, so nothing has been fitted to predict from.";
  } else if (!ctx.HasRecord("bundle") || !fs::exists(ctx.Stage("bundle") / "manifest.json")) {
    why = "No prediction: the bake stage has not run (no bundle in the workspace).";
  } else if (ctx.held_out.empty()) {
    why =
        "No prediction: no photo was held out (separate ran with --holdout-every 0 or "
        "before held-out photos existed); rerun with --holdout-every 10.";
  } else if (!ctx.shoot) {
    why = "No prediction: " + ctx.shoot_problem;
  }
  if (!why.empty()) {
    s.html = report::NotAvailable(why);
    *json = {{"available", false}, {"why", why}};
    return s;
  }
  const Bundle bundle = ReadBundle(ctx.Stage("bundle"));
  const Renderer renderer(bundle);
  Light flash;
  flash.name = "flash";
  flash.type = LightType::kFlash;

  Json photos = Json::array();
  std::vector<std::vector<std::string>> rows;
  std::string figures;
  const char* methods[] = {"ibr", "fitted"};
  double sum_psnr[2] = {0, 0}, sum_ssim[2] = {0, 0};
  size_t measured = 0;
  Progress progress("held-out photos predicted", ctx.held_out.size());
  for (const std::string& name : ctx.held_out) {
    const Camera* camera = bundle.cameras.Find(name);
    if (!camera)
      Fail("{}: held-out photo {} has no camera in the bundle", ctx.Stage("bundle").string(), name);
    Camera view = *camera;
    const glm::ivec2 size = report::FitSize(view.intrinsics.width, view.intrinsics.height,
                                            ctx.options.prediction_max_size);
    view.intrinsics = view.intrinsics.Rescaled(size.x, size.y);
    const Target target = LoadTarget(*ctx.shoot, name, size.x, size.y);
    Image rendered[2];
    for (int m = 0; m < 2; ++m) {
      RenderOptions options;
      options.method = ParseRenderMethod(methods[m]);
      options.pixel_samples = ctx.options.pixel_samples;
      // Against a photo's dark background a silhouette pixel's coverage weighs little; the
      // report keeps to its own ray count there too.
      options.edge_samples = 0;
      rendered[m] = renderer.Render(view, flash, options);
    }
    // Where the object is: the shoot's mask, else the rendered silhouette; and unsaturated.
    std::vector<uint8_t> mask = target.usable;
    const std::vector<uint8_t> alpha = MaskFromAlpha(rendered[1]);
    if (!target.has_mask) {
      for (size_t i = 0; i < mask.size(); ++i) mask[i] = mask[i] && alpha[i];
    }
    Json entry = {{"photo", name}, {"width", size.x}, {"height", size.y}};
    std::vector<std::string> row = {Escape(name)};
    ImageMetrics metrics[2];
    for (int m = 0; m < 2; ++m) {
      metrics[m] = CompareImages(rendered[m], target.linear, mask);
      entry[methods[m]] = {{"psnr", metrics[m].psnr_l},
                           {"psnr_h", metrics[m].psnr_h},
                           {"ssim", metrics[m].ssim},
                           {"pixels", metrics[m].pixels}};
      row.push_back(Num(metrics[m].psnr_l, 2));
      row.push_back(Num(metrics[m].ssim, 4));
    }
    row.push_back(std::to_string(metrics[0].pixels));
    if (metrics[0].pixels > 0) {
      ++measured;
      for (int m = 0; m < 2; ++m) {
        sum_psnr[m] += metrics[m].psnr_l;
        sum_ssim[m] += metrics[m].ssim;
      }
    }
    const std::string png = "prediction_" + fs::path(name).stem().string() + ".png";
    report::WriteDisplayPng(ctx.out / png,
                            SideBySide(target.linear, rendered[0], rendered[1], mask, 300));
    figures += report::Figure(
        png, fmt::format("{}: photo | ibr ({} dB) | fitted ({} dB) | "
                         "ibr error | fitted error (4×, colour ramp)",
                         name, Num(metrics[0].psnr_l, 1), Num(metrics[1].psnr_l, 1)));
    spdlog::info("  {}: ibr PSNR {:.2f} dB SSIM {:.4f}, fitted PSNR {:.2f} dB SSIM {:.4f}", name,
                 metrics[0].psnr_l, metrics[0].ssim, metrics[1].psnr_l, metrics[1].ssim);
    photos.push_back(entry);
    rows.push_back(row);
    progress.Advance();
  }
  progress.Done();
  Json means = Json::object();
  if (measured > 0) {
    for (int m = 0; m < 2; ++m) {
      means[methods[m]] = {{"psnr", sum_psnr[m] / measured}, {"ssim", sum_ssim[m] / measured}};
    }
    rows.push_back({"<b>mean</b>", "<b>" + Num(sum_psnr[0] / measured, 2) + "</b>",
                    "<b>" + Num(sum_ssim[0] / measured, 4) + "</b>",
                    "<b>" + Num(sum_psnr[1] / measured, 2) + "</b>",
                    "<b>" + Num(sum_ssim[1] / measured, 4) + "</b>", ""});
  }
  s.html += fmt::format(
      "<p>{} photos were held out of separate and fit (every {}th). Each is rendered from its "
      "own camera under its own flash with both methods and compared with the photo inside "
      "the object ({}), saturated pixels excluded: PSNR of the sRGB values (dB) and SSIM. On a "
      "real shoot this is the most honest measure of the result.</p>",
      ctx.held_out.size(),
      ctx.records["separate"].value("parameters", Json::object()).value("holdout_every", 0),
      ctx.shoot->masks_dir.empty() ? "the rendered silhouette" : "the shoot's masks");
  s.html += report::Table({"photo", "ibr PSNR", "ibr SSIM", "fitted PSNR", "fitted SSIM", "pixels"},
                          rows);
  s.html += figures;
  *json = {{"available", true},
           {"photos", photos},
           {"mean", means},
           {"measured", measured},
           {"pixel_samples", ctx.options.pixel_samples}};
  return s;
}

}  // namespace relume
