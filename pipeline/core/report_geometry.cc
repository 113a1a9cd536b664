// The report's Geometry and Coverage sections: mesh statistics, shaded renderings, atlas
// utilisation; per texel the photos that see it and the spread of their halfway vectors.
#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>
#include <tbb/parallel_for.h>
#include <glm/gtc/matrix_access.hpp>

#include "relume/report.h"
#include "relume/report_images.h"
#include "relume/report_svg.h"
#include "relume/separation.h"
#include "relume/statistics.h"
#include "relume/texel_samples.h"

namespace relume {

namespace fs = std::filesystem;
using report::Escape;
using report::Num;

namespace {

constexpr double kPiD = 3.14159265358979323846;

// Up to two photo poses to render the object from: the first used photo and one a third of
// the way round the shoot.
std::vector<const Camera*> ViewCameras(const ReportContext& ctx) {
  std::vector<const Camera*> views;
  if (!ctx.cameras || ctx.cameras->cameras.empty()) return views;
  const auto& cams = ctx.cameras->cameras;
  views.push_back(&cams[0]);
  if (cams.size() > 2) views.push_back(&cams[cams.size() / 3]);
  return views;
}

std::string MeshProblem(const ReportContext& ctx) {
  if (!ctx.HasRecord("mesh") || !fs::exists(ctx.Stage("mesh") / "mesh.obj")) {
    return "No mesh: the mesh stage has not run in this workspace (relume run, or relume mesh "
           "with the photos or --import-mesh).";
  }
  return "";
}

}  // namespace

report::Section GeometrySection(const ReportContext& ctx, Json* json) {
  report::Section s{"geometry", "Geometry", ""};
  const std::string problem = MeshProblem(ctx);
  if (!problem.empty()) {
    s.html = report::NotAvailable(problem);
    *json = {{"available", false}, {"why", problem}};
    return s;
  }
  const Mesh mesh = ReadMesh(ctx.Stage("mesh") / "mesh.obj");
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  double area = 0;
  for (const glm::uvec3& f : mesh.faces) {
    const glm::dvec3 a(mesh.positions[f.x]), b(mesh.positions[f.y]), c(mesh.positions[f.z]);
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  const glm::dvec3 size = hi - lo;
  s.html +=
      report::KeyValues({{"vertices", std::to_string(mesh.positions.size())},
                         {"triangles", std::to_string(mesh.FaceCount())},
                         {"bounding box", fmt::format("{:.1f} &times; {:.1f} &times; {:.1f} mm",
                                                      size.x * 1e3, size.y * 1e3, size.z * 1e3)},
                         {"surface area", fmt::format("{:.1f} cm&sup2;", area * 1e4)},
                         {"UV coordinates", mesh.HasUVs() ? "yes" : "no"}});
  *json = {{"available", true},
           {"vertices", mesh.positions.size()},
           {"triangles", mesh.FaceCount()},
           {"bbox_m", {size.x, size.y, size.z}},
           {"area_m2", area}};
  int k = 0;
  for (const Camera* view : ViewCameras(ctx)) {
    const std::string file = fmt::format("geometry_view{}.png", k++);
    report::WriteDisplayPng(ctx.out / file,
                            report::RenderPainted(mesh, *view, ctx.options.render_width, Image()));
    s.html += report::Figure(file, "Shaded mesh from the pose of " + view->image_name);
  }

  const fs::path atlas_path = ctx.Stage("separate") / "atlas.bin";
  if (ctx.HasRecord("separate") && fs::exists(atlas_path)) {
    const TexelAtlas atlas = ReadAtlas(atlas_path);
    size_t inside = 0;
    for (uint8_t v : atlas.inside) inside += v;
    const double total = double(atlas.resolution) * atlas.resolution;
    std::vector<float> chart(atlas.Count());
    for (size_t i = 0; i < atlas.Count(); ++i) chart[i] = atlas.inside[i] ? 0.55f : 0.15f;
    report::WriteDisplayPng(ctx.out / "atlas_charts.png",
                            report::AtlasScalarImage(atlas, chart, 0.0f, 1.0f));
    s.html += "<h3>Texel atlas</h3>" +
              report::KeyValues({{"resolution", fmt::format("{0} &times; {0}", atlas.resolution)},
                                 {"surface texels", std::to_string(inside)},
                                 {"utilisation", Num(100.0 * inside / total, 1) + " %"},
                                 {"gutter texels", std::to_string(atlas.Count() - inside)}});
    s.html +=
        report::Figure("atlas_charts.png",
                       "UV charts on the atlas (green: surface, dark: gutter, grey: unused)", 384);
    (*json)["atlas"] = {{"resolution", atlas.resolution},
                        {"surface_texels", inside},
                        {"utilisation", inside / total}};
  } else {
    s.html += report::NotAvailable("Atlas utilisation: the separate stage has not run.");
  }
  return s;
}

report::Section CoverageSection(const ReportContext& ctx, Json* json) {
  report::Section s{"coverage", "Coverage", ""};
  std::string problem = MeshProblem(ctx);
  if (problem.empty() && !ctx.HasRecord("separate")) {
    problem = "The separate stage has not run: no photo has been projected onto the mesh yet.";
  }
  if (problem.empty() && !ctx.shoot) problem = "No shoot (flash rig unknown): " + ctx.shoot_problem;
  if (problem.empty() && !ctx.cameras) problem = "No cameras.";
  if (!problem.empty()) {
    s.html = report::NotAvailable(problem);
    *json = {{"available", false}, {"why", problem}};
    return s;
  }
  const TexelAtlas atlas = ReadAtlas(ctx.Stage("separate") / "atlas.bin");
  const SampleStack samples = ReadSampleStack(ctx.Stage("separate") / "samples.bin", atlas.Count(),
                                              uint32_t(ctx.cameras->cameras.size()));
  const std::vector<PhotoGeometry> photos = PhotoGeometries(*ctx.cameras, ctx.shoot->flash);

  // Per texel: photos that see it, and the half-angle of the cone around their mean halfway
  // vector that holds them all (how much of the specular lobe the photos sample).
  // And the angle between the normal and the halfway vector closest to it: how near any photo
  // came to the texel's specular highlight.
  const size_t n = atlas.Count();
  std::vector<float> count(n), spread(n), flag(n), peak(n, 90.0f);
  const int min_photos = ctx.options.coverage_min_photos;
  const float min_spread = float(ctx.options.coverage_min_spread_deg);
  tbb::parallel_for(size_t(0), n, [&](size_t t) {
    const Observation* obs = samples.Begin(t);
    const size_t m = samples.CountAt(t);
    std::vector<glm::vec3> h(m);
    glm::vec3 mean(0.0f);
    float max_n_dot_h = 0.0f;
    for (size_t i = 0; i < m; ++i) {
      const SampleGeometry g =
          ObservationGeometry(atlas.positions[t], atlas.normals[t], photos[obs[i].photo]);
      h[i] = g.h;
      mean += h[i];
      max_n_dot_h = std::max(max_n_dot_h, g.n_dot_h);
    }
    if (m > 0) peak[t] = float(std::acos(std::min(max_n_dot_h, 1.0f)) * 180.0 / kPiD);
    float cone = 0.0f;
    if (m > 1 && glm::length(mean) > 1e-6f) {
      mean = glm::normalize(mean);
      float min_dot = 1.0f;
      for (const glm::vec3& v : h) min_dot = std::min(min_dot, glm::dot(v, mean));
      cone = float(std::acos(std::clamp(min_dot, -1.0f, 1.0f)) * 180.0 / kPiD);
    }
    count[t] = float(m);
    spread[t] = cone;
    flag[t] = (int(m) < min_photos || cone < min_spread) ? 1.0f : 0.0f;
  });
  // The photographers' up: the mean of the cameras' up axes (OpenCV's -y), to say which way
  // the texels never seen near their highlight face.
  glm::dvec3 up(0.0);
  for (const Camera& camera : ctx.cameras->cameras) up -= glm::row(camera.R, 1);
  if (glm::length(up) > 1e-9) up = glm::normalize(up);
  const float peak_limit = float(ctx.options.coverage_peak_deg);
  std::vector<double> counts, spreads, peaks;
  size_t flagged = 0, unseen = 0, surface = 0, peak_unseen = 0;
  double peak_unseen_up = 0;  // sum of their normals' sine of elevation
  for (size_t t = 0; t < n; ++t) {
    if (!atlas.inside[t]) continue;
    ++surface;
    counts.push_back(count[t]);
    spreads.push_back(spread[t]);
    flagged += flag[t] > 0.5f;
    unseen += count[t] == 0;
    if (count[t] == 0) continue;
    peaks.push_back(peak[t]);
    if (peak[t] > peak_limit) {
      ++peak_unseen;
      peak_unseen_up += glm::dot(glm::dvec3(atlas.normals[t]), up);
    }
  }
  const double peak_fraction = surface ? double(peak_unseen) / double(surface) : 0.0;
  const double peak_elevation =
      peak_unseen
          ? std::asin(std::clamp(peak_unseen_up / double(peak_unseen), -1.0, 1.0)) * 180.0 / kPiD
          : 0.0;
  const double max_count = std::max(1.0, Percentile(counts, 0.99));
  const Image count_map = report::AtlasScalarImage(atlas, count, 0.0f, float(max_count));
  const Image spread_map = report::AtlasScalarImage(atlas, spread, 0.0f, 90.0f);
  const Image peak_map = report::AtlasScalarImage(atlas, peak, 0.0f, 90.0f);
  // Flags: 0 = fine (ramp top, yellow-green), 1 = under-sampled (ramp bottom, dark purple).
  std::vector<float> flag_display(n);
  for (size_t t = 0; t < n; ++t) flag_display[t] = flag[t] > 0.5f ? 0.0f : 0.8f;
  const Image flag_map = report::AtlasScalarImage(atlas, flag_display, 0.0f, 1.0f);
  report::WriteDisplayPng(ctx.out / "coverage_photos.png", count_map);
  report::WriteDisplayPng(ctx.out / "coverage_spread.png", spread_map);
  report::WriteDisplayPng(ctx.out / "coverage_peak.png", peak_map);
  report::WriteDisplayPng(ctx.out / "coverage_flags.png", flag_map);

  const double fraction = surface ? double(flagged) / double(surface) : 0.0;
  s.html += report::KeyValues(
      {{"surface texels", std::to_string(surface)},
       {"photos per texel",
        fmt::format("median {}, 5th percentile {}, maximum {}", Num(Percentile(counts, 0.5), 0),
                    Num(Percentile(counts, 0.05), 0), Num(Percentile(counts, 1.0), 0))},
       {"halfway-vector cone (half-angle)",
        fmt::format("median {}&deg;, 5th percentile {}&deg;", Num(Percentile(spreads, 0.5), 1),
                    Num(Percentile(spreads, 0.05), 1))},
       {"seen by no photo",
        fmt::format("{} texels ({} %)", unseen, Num(surface ? 100.0 * unseen / surface : 0.0, 1))},
       {"under-sampled", fmt::format("{} texels ({} %)", flagged, Num(100.0 * fraction, 1))},
       {"closest halfway vector to the normal",
        fmt::format("median {}&deg;, 95th percentile {}&deg;", Num(Percentile(peaks, 0.5), 1),
                    Num(Percentile(peaks, 0.95), 1))},
       {"highlight never seen",
        fmt::format("{} texels ({} %) seen by photos, none within {}&deg; of the highlight; "
                    "they face {}&deg; {} the photos' horizon on average",
                    peak_unseen, Num(100.0 * peak_fraction, 1), Num(peak_limit, 0),
                    Num(std::abs(peak_elevation), 0), peak_elevation < 0 ? "below" : "above")}});
  const std::string rule = fmt::format(
      "A texel is flagged under-sampled when fewer than {} photos see it or their halfway "
      "vectors lie within a cone narrower than {}&deg; (half-angle). The paper warns that even "
      "with a filtered environment \"there is still the possibility of aliasing issues if all "
      "of the object has not been sampled well\": there, relighting rests on the fit's prior "
      "and its neighbours rather than on photos.",
      min_photos, Num(min_spread, 0));
  if (fraction > 0.05) {
    s.html +=
        report::Warning(fmt::format("{} % of the surface is under-sampled for reliable "
                                    "relighting (dark in the maps below).",
                                    Num(100.0 * fraction, 1)));
  }
  if (peak_fraction > 0.05) {
    s.html += report::Warning(fmt::format(
        "{} % of the surface was never photographed within {}° of its specular highlight; "
        "its gloss (F0 and roughness) is inferred from the highlight's tail and from "
        "neighbouring texels. It faces {}° {} the photos' horizon on average: photos from "
        "{} would see it.",
        Num(100.0 * peak_fraction, 1), Num(peak_limit, 0), Num(std::abs(peak_elevation), 0),
        peak_elevation < 0 ? "below" : "above", peak_elevation < 0 ? "lower down" : "higher up"));
  }
  s.html += "<p>" + rule + "</p>";
  s.html += report::Figure("coverage_photos.png",
                           fmt::format("Photos per texel on the atlas (0 to {:.0f}, colour ramp "
                                       "dark purple to yellow)",
                                       max_count),
                           384);
  s.html += report::Figure("coverage_spread.png",
                           "Halfway-vector cone half-angle per texel (0 to 90 degrees)", 384);
  s.html += report::Figure("coverage_flags.png",
                           "Under-sampled texels (dark purple) and well-sampled ones (green)", 384);
  s.html += report::Figure("coverage_peak.png",
                           "Angle between the normal and the closest halfway vector per texel "
                           "(0 to 90 degrees): how near a photo came to its highlight",
                           384);
  const Mesh mesh = ReadMesh(ctx.Stage("mesh") / "mesh.obj");
  int k = 0;
  for (const Camera* view : ViewCameras(ctx)) {
    const std::string a = fmt::format("coverage_photos_view{}.png", k);
    const std::string b = fmt::format("coverage_flags_view{}.png", k++);
    report::WriteDisplayPng(
        ctx.out / a, report::RenderPainted(mesh, *view, ctx.options.render_width, count_map));
    report::WriteDisplayPng(ctx.out / b,
                            report::RenderPainted(mesh, *view, ctx.options.render_width, flag_map));
    s.html += report::Figure(a, "Photos per texel, seen from " + view->image_name);
    s.html += report::Figure(b, "Under-sampled regions (dark), seen from " + view->image_name);
  }
  s.html +=
      "<div class=\"plots\">" +
      report::Histogram(counts, {"Photos per texel", "photos", 0.0, max_count, 40}) +
      report::Histogram(spreads, {"Halfway-vector cone", "half-angle (degrees)", 0.0, 90.0, 45}) +
      "</div>";
  *json = {{"available", true},
           {"surface_texels", surface},
           {"unseen_texels", unseen},
           {"under_sampled_texels", flagged},
           {"under_sampled_fraction", fraction},
           {"median_photos", Percentile(counts, 0.5)},
           {"median_cone_deg", Percentile(spreads, 0.5)},
           {"min_photos", min_photos},
           {"min_spread_deg", min_spread},
           {"median_peak_angle_deg", Percentile(peaks, 0.5)},
           {"peak_limit_deg", peak_limit},
           {"peak_unseen_texels", peak_unseen},
           {"peak_unseen_fraction", peak_fraction},
           {"peak_unseen_mean_elevation_deg", peak_elevation}};
  return s;
}

}  // namespace relume
