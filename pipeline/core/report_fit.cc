// The report's Fit section: the fitted maps as pictures with histograms over the surface.
#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>

#include "relume/report.h"
#include "relume/report_images.h"
#include "relume/report_svg.h"
#include "relume/texel_samples.h"

namespace relume {

namespace fs = std::filesystem;
using report::Num;

namespace {

float LuminanceAt(const Image& image, int x, int y) {
  return image.channels < 3 ? image.At(x, y, 0) : Luminance(image.Rgb(x, y));
}

struct MapView {
  std::string file;  // in WS/fit/maps/
  std::string title;
  std::string x_label;
  double lo, hi;  // histogram and ramp range (ramp only for scalar maps)
  enum { kColour, kNormal, kRamp } display;
};

}  // namespace

report::Section FitSection(const ReportContext& ctx, Json* json) {
  report::Section s{"fit", "Fit", ""};
  const fs::path maps = ctx.Stage("fit") / "maps";
  if (!ctx.HasRecord("fit") || !fs::exists(maps / "diffuse_albedo.exr")) {
    const std::string why = !ctx.HasRecord("mesh")
                                ? "No fit: there is no mesh yet, so separate and fit have not run."
                                : "No fit: the fit stage has not run in this workspace.";
    s.html = report::NotAvailable(why);
    *json = {{"available", false}, {"why", why}};
    return s;
  }
  // The atlas says which texels are surface; without it every texel counts.
  TexelAtlas atlas;
  const fs::path atlas_path = ctx.Stage("separate") / "atlas.bin";
  if (fs::exists(atlas_path)) atlas = ReadAtlas(atlas_path);
  auto surface = [&](int x, int y) {
    if (atlas.resolution == 0) return true;
    const int i = atlas.Lookup(x, y);
    return i >= 0 && atlas.inside[i];
  };

  const Json summary = ctx.records["fit"].value("summary", Json::object());
  s.html += "<p>Fitted per texel by Levenberg&ndash;Marquardt (METHOD &sect;2).</p>";
  std::vector<std::pair<std::string, std::string>> facts;
  for (const auto& [key, value] : summary.items()) {
    facts.push_back({key, value.is_number_float() ? Num(value.get<double>(), 4)
                                                  : report::Escape(value.dump())});
  }
  s.html += report::KeyValues(facts);
  const std::vector<MapView> views = {
      {"diffuse_albedo.exr", "Diffuse albedo", "luminance", 0, 1, MapView::kColour},
      {"specular_f0.exr", "Specular F0", "luminance", 0, 0, MapView::kColour},
      {"ggx_alpha.exr", "Roughness (GGX alpha)", "alpha", 0, 1, MapView::kRamp},
      {"normal.exr", "Normal (world, 0.5 + 0.5 n)", "n.z", -1, 1, MapView::kNormal},
      {"fit_error.exr", "Fit error (RMS relative residual)", "error", 0, 0, MapView::kRamp},
      {"confidence.exr", "Confidence (samples x specular peak seen)", "confidence", 0, 1,
       MapView::kRamp}};
  Json maps_json = Json::object();
  std::string figures, plots;
  for (const MapView& view : views) {
    const fs::path path = maps / view.file;
    if (!fs::exists(path)) {
      figures += report::NotAvailable(path.string() + " is missing");
      continue;
    }
    const Image map = ReadImage(path);
    std::vector<double> values;
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        if (!surface(x, y)) continue;
        values.push_back(view.display == MapView::kNormal
                             ? map.At(x, y, std::min(2, map.channels - 1))
                             : LuminanceAt(map, x, y));
      }
    }
    double lo = view.lo, hi = view.hi;
    if (hi <= lo) {  // open-ended (F0, error): up to the 99th percentile
      std::vector<double> sorted = values;
      std::sort(sorted.begin(), sorted.end());
      hi = sorted.empty() ? 1.0 : std::max(1e-6, sorted[size_t(0.99 * (sorted.size() - 1))]);
    }
    Image display(map.width, map.height, 3, 0.92f);
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        if (!surface(x, y)) continue;
        glm::vec3 c;
        if (view.display == MapView::kColour) {
          const glm::vec3 v = map.channels >= 3 ? map.Rgb(x, y) : glm::vec3(map.At(x, y, 0));
          c = {LinearToSrgb(v.x), LinearToSrgb(v.y), LinearToSrgb(v.z)};
        } else if (view.display == MapView::kNormal) {
          c = 0.5f + 0.5f * map.Rgb(x, y);
        } else {
          c = report::Ramp(float((map.At(x, y, 0) - lo) / (hi - lo)));
        }
        display.SetRgb(x, y, c);
      }
    }
    const std::string png = "fit_" + fs::path(view.file).stem().string() + ".png";
    report::WriteDisplayPng(ctx.out / png, display);
    const std::string range = view.display == MapView::kRamp
                                  ? fmt::format(" (ramp {} to {})", Num(lo, 3), Num(hi, 3))
                                  : "";
    figures += report::Figure(png, view.title + range, 300);
    plots += report::Histogram(values, {view.title, view.x_label, lo, hi, 40});
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? std::nan("") : sorted[sorted.size() / 2];
    maps_json[fs::path(view.file).stem().string()] = {{"median", median},
                                                      {"texels", values.size()}};
  }
  s.html += figures + "<div class=\"plots\">" + plots + "</div>";
  *json = {{"available", true}, {"maps", maps_json}, {"summary", summary}};
  return s;
}

}  // namespace relume
