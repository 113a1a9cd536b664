// The report's Shoot section: photo count, contact sheet, EXIF summary, camera positions and
// per-photo registration.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <map>
#include <mutex>

#include <spdlog/fmt/fmt.h>
#include <tbb/parallel_for.h>

#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/mesh.h"
#include "relume/oiio_open.h"
#include "relume/report.h"
#include "relume/report_images.h"
#include "relume/report_svg.h"
#include "relume/stage.h"

namespace relume {

namespace fs = std::filesystem;
using report::Escape;
using report::Num;

namespace {

// The EXIF fields a photographer checks, as OIIO names them, with the label shown.
const std::vector<std::pair<std::string, std::vector<std::string>>>& ExifFields() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> fields = {
      {"camera", {"Make", "Model"}},
      {"lens", {"Exif:LensModel"}},
      {"focal length (mm)", {"Exif:FocalLength"}},
      {"exposure (s)", {"ExposureTime"}},
      {"aperture (f/)", {"FNumber"}},
      {"ISO", {"Exif:PhotographicSensitivity", "Exif:ISOSpeedRatings"}},
      {"flash", {"Exif:Flash", "exif:Fired"}},
  };
  return fields;
}

std::string AttributeText(const OIIO::ImageSpec& spec, const std::string& name) {
  const OIIO::ParamValue* p = spec.find_attribute(name);
  if (!p) return "";
  if (p->type() == OIIO::TypeDesc::FLOAT) {
    const float v = p->get_float();
    return v > 0 && v < 0.5f ? fmt::format("1/{:.0f}", 1.0 / v) : fmt::format("{:g}", v);
  }
  return std::string(spec.get_string_attribute(name, p->get_string()));
}

// One photo's EXIF values per field label ("" when absent).
std::vector<std::string> ReadExif(const fs::path& path) {
  std::vector<std::string> values;
  auto in = OpenImageInput(path);
  for (const auto& [label, names] : ExifFields()) {
    std::string value;
    if (in) {
      for (const std::string& name : names) {
        std::string v = AttributeText(in->spec(), name);
        if (v.empty()) continue;
        if (name == "Exif:Flash") {
          // EXIF Flash is a bit field; bit 0 says whether the camera's flash fired.
          const int code = in->spec().get_int_attribute(name, 0);
          v = fmt::format("{} (EXIF code {})", (code & 1) ? "fired" : "did not fire", code);
        }
        // "Canon" + "Canon EOS 5DS R": the model alone already names the make.
        if (label == "camera" && !value.empty() && v.rfind(value, 0) == 0) value.clear();
        value += (value.empty() ? "" : " ") + v;
        if (label != "camera") break;
      }
    }
    values.push_back(value);
  }
  return values;
}

// A thumbnail in display values with a coloured frame for its state.
Image Thumbnail(const fs::path& path, int cell, const glm::vec3& frame) {
  const Image photo = ReadImage(path, /*assume_linear=*/true);  // raw codes = display values
  const glm::ivec2 size = report::FitSize(photo.width, photo.height, cell);
  Image small = report::Resize(photo, size.x, size.y);
  if (small.channels != 3) {
    Image rgb(small.width, small.height, 3);
    for (int y = 0; y < small.height; ++y) {
      for (int x = 0; x < small.width; ++x) rgb.SetRgb(x, y, glm::vec3(small.At(x, y, 0)));
    }
    small = rgb;
  }
  for (int y = 0; y < small.height; ++y) {
    for (int x = 0; x < small.width; ++x) {
      if (std::min({x, y, small.width - 1 - x, small.height - 1 - y}) < 3)
        small.SetRgb(x, y, frame);
    }
  }
  return small;
}

}  // namespace

report::Section ShootSection(const ReportContext& ctx, Json* json) {
  report::Section s{"shoot", "Shoot", ""};
  if (!ctx.shoot) {
    s.html = report::NotAvailable("No shoot: " + ctx.shoot_problem);
    *json = {{"available", false}, {"why", ctx.shoot_problem}};
    return s;
  }
  const Shoot& shoot = *ctx.shoot;
  const size_t n = shoot.image_names.size();
  auto held_out = [&](const std::string& name) {
    return std::find(ctx.held_out.begin(), ctx.held_out.end(), name) != ctx.held_out.end();
  };
  auto has_camera = [&](const std::string& name) {
    return ctx.cameras && ctx.cameras->Find(name) != nullptr;
  };

  // Thumbnails and EXIF, one pass over the photos. A large shoot gets smaller cells, so the
  // sheet stays about 1200 pixels wide and a few screens tall.
  const int cell =
      n > 100 ? std::min(ctx.options.thumbnail_width, 96) : ctx.options.thumbnail_width;
  const int columns = std::max(1, 1200 / (cell + 4));
  std::vector<Image> thumbs(n);
  std::vector<std::vector<std::string>> exif(n);
  Progress progress("photos read for the contact sheet", n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const std::string& name = shoot.image_names[i];
    const glm::vec3 frame = !has_camera(name) ? glm::vec3(0.6f)
                            : held_out(name)  ? glm::vec3(0.88f, 0.48f, 0.0f)
                                              : glm::vec3(0.16f, 0.44f, 0.86f);
    thumbs[i] = Thumbnail(shoot.ImagePath(name), cell, frame);
    exif[i] = ReadExif(shoot.ImagePath(name));
    progress.Advance();
  });
  progress.Done();
  int cell_h = 1;
  for (const Image& t : thumbs) cell_h = std::max(cell_h, t.height);
  report::WriteDisplayPng(ctx.out / "contact_sheet.png",
                          report::ContactSheet(thumbs, columns, cell, cell_h));

  size_t registered = 0, held = 0;
  for (const std::string& name : shoot.image_names) {
    if (has_camera(name)) ++registered;
    if (held_out(name)) ++held;
  }
  s.html += report::KeyValues(
      {{"photos", std::to_string(n)},
       {"with a camera", fmt::format("{} ({} without: dropped)", registered, n - registered)},
       {"held out for prediction", std::to_string(held)},
       {"masks", shoot.masks_dir.empty() ? "none (object = rendered silhouette)" : "yes"},
       {"flash", fmt::format("offset ({:.3f}, {:.3f}, {:.3f}) m in the camera frame, "
                             "intensity {:.4g}",
                             shoot.flash.offset_camera.x, shoot.flash.offset_camera.y,
                             shoot.flash.offset_camera.z, shoot.flash.intensity)}});
  if (registered < n) {
    s.html += report::Warning(
        fmt::format("{} of {} photos have no camera and are not used.", n - registered, n));
  }
  s.html += "<h3>Contact sheet</h3>";
  s.html += report::Figure("contact_sheet.png",
                           "All photos in the shoot's order. Frame: blue = used, orange = held "
                           "out for prediction, grey = no camera (dropped).",
                           0);

  // EXIF summary: each field's distinct values with their photo counts.
  s.html += "<h3>EXIF summary</h3>";
  std::vector<std::vector<std::string>> exif_rows;
  Json exif_json = Json::object();
  for (size_t f = 0; f < ExifFields().size(); ++f) {
    std::map<std::string, size_t> counts;
    for (size_t i = 0; i < n; ++i) ++counts[exif[i][f].empty() ? "(not recorded)" : exif[i][f]];
    std::string cell_html;
    for (const auto& [value, count] : counts) {
      cell_html +=
          (cell_html.empty() ? "" : "<br>") + Escape(value) + fmt::format(" &times; {}", count);
      exif_json[ExifFields()[f].first][value] = count;
    }
    exif_rows.push_back({Escape(ExifFields()[f].first), cell_html});
  }
  s.html += report::Table({"field", "values (photos)"}, exif_rows);

  // Camera positions around the object.
  s.html += "<h3>Camera positions</h3>";
  if (ctx.cameras) {
    std::vector<report::CameraMark> marks;
    for (const Camera& c : ctx.cameras->cameras) {
      marks.push_back({c.Center(), c.Forward(), held_out(c.image_name) ? 1 : 0});
    }
    glm::dvec3 lo(1), hi(0);
    const fs::path mesh_path = ctx.Stage("mesh") / "mesh.obj";
    if (ctx.HasRecord("mesh") && fs::exists(mesh_path)) {
      const Mesh mesh = ReadMesh(mesh_path);
      lo = glm::dvec3(1e300);
      hi = glm::dvec3(-1e300);
      for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
      }
    }
    s.html += report::CameraPlot(marks, lo, hi);
  } else {
    s.html += report::NotAvailable("No cameras: the sfm stage has not run.");
  }

  // Registration per photo: sfm's registration.json gives COLMAP's observations and mean
  // reprojection error per photo.
  std::string source = "none";
  double colmap_error = std::nan("");
  std::map<std::string, std::pair<int, double>> per_photo_error;  // observations, mean px
  if (ctx.HasRecord("sfm")) {
    source = ctx.records["sfm"].value("summary", Json::object()).value("source", "unknown");
    const fs::path registration = ctx.Stage("sfm") / "registration.json";
    if (source == "colmap" && fs::is_regular_file(registration)) {
      const Json reg = ReadJsonFile(registration);
      double sum = 0;
      int count = 0;
      for (const Json& photo : reg.value("photos", Json::array())) {
        if (!photo.is_object() || !photo.contains("mean_reprojection_error_px")) continue;
        const int observations = photo.value("observations", 0);
        const double error = photo.value("mean_reprojection_error_px", 0.0);
        per_photo_error[photo.value("image", std::string())] = {observations, error};
        sum += error * observations;
        count += observations;
      }
      if (count > 0) colmap_error = sum / count;
    }
  }
  const std::string reprojection =
      source == "import" ? "imported, not measured"
      : source == "colmap"
          ? (std::isfinite(colmap_error)
                 ? "COLMAP, mean over all observations " + Num(colmap_error, 3) + " px"
                 : "COLMAP ran; not recorded")
          : "sfm has not run";
  s.html += "<h3>Registration per photo</h3>";
  s.html += "<p>Reprojection error: " + Escape(reprojection) + ".</p>";
  std::vector<std::vector<std::string>> rows;
  Json photos = Json::array();
  for (size_t i = 0; i < n; ++i) {
    const std::string& name = shoot.image_names[i];
    const std::string state = !has_camera(name) ? "dropped"
                              : held_out(name)  ? "held out"
                                                : "registered";
    const auto error = per_photo_error.find(name);
    const bool measured = error != per_photo_error.end();
    rows.push_back({std::to_string(i + 1), Escape(name),
                    state == "dropped" ? "<span class=\"bad\">dropped</span>" : Escape(state),
                    measured ? std::to_string(error->second.first) : "",
                    measured ? Num(error->second.second, 3) : ""});
    Json photo = {{"name", name}, {"state", state}};
    if (measured) photo["mean_reprojection_error_px"] = error->second.second;
    photos.push_back(photo);
  }
  s.html += report::Table({"#", "photo", "state", "observations", "reprojection error (px)"}, rows,
                          "scroll");

  *json = {{"available", true},
           {"photos", n},
           {"registered", registered},
           {"held_out", held},
           {"dropped", n - registered},
           {"masks", !shoot.masks_dir.empty()},
           {"camera_source", source},
           {"reprojection", reprojection},
           {"colmap_mean_reprojection_error_px",
            std::isfinite(colmap_error) ? Json(colmap_error) : Json()},
           {"exif", exif_json},
           {"per_photo", photos}};
  return s;
}

}  // namespace relume
