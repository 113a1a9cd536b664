// relume_evaluate: renders every view x light of a synthetic shoot's truth/eval/ and measures
// them against the path-traced truth inside the object mask (PSNR-L, PSNR-H, SSIM); with the
// truth maps present, also the fitted maps against them. Writes DIR/<view>_<light>.exr and
// DIR/metrics.json.
#include <algorithm>
#include <map>

#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/files.h"
#include "relume/light.h"
#include "relume/map_comparison.h"
#include "relume/mesh.h"
#include "relume/mesh_alignment.h"
#include "relume/metrics.h"
#include "relume/relight_job.h"
#include "relume/stage.h"
#include "relume/statistics.h"

namespace {

// Moves the bundle into the truth's frame by the similarity that best fits its mesh to the
// truth mesh, and says how far that was. A bundle made on the truth mesh moves by nothing.
relume::Json AlignToTruth(relume::Bundle* bundle, const relume::Mesh& truth_mesh) {
  const relume::MeshAlignment a = relume::AlignMeshToReference(bundle->mesh, truth_mesh);
  const relume::Similarity& s = a.similarity;
  glm::vec3 lo, hi;
  bundle->mesh.Bounds(&lo, &hi);
  const glm::dvec3 centre = 0.5 * glm::dvec3(lo + hi);
  relume::Json json = {{"method", "point-to-plane ICP with scale onto truth/mesh.obj"},
                       {"scale", s.scale},
                       {"rotation_deg", relume::RotationAngleDeg(s.rotation, glm::dmat3(1.0))},
                       {"centre_shift_mm", 1e3 * glm::length(s.Apply(centre) - centre)},
                       {"rms_before_mm", 1e3 * a.rms_before},
                       {"rms_after_mm", 1e3 * a.rms_after},
                       {"iterations", a.iterations}};
  spdlog::info(
      "aligned the bundle to the truth mesh: scale {:.5f}, rotation {:.4f} deg, centre moved "
      "{:.3f} mm; point-to-plane RMS {:.3f} -> {:.3f} mm ({} iterations)",
      s.scale, json["rotation_deg"].get<double>(), json["centre_shift_mm"].get<double>(),
      json["rms_before_mm"].get<double>(), json["rms_after_mm"].get<double>(), a.iterations);
  relume::TransformBundle(bundle, s);
  return json;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bundle_dir, truth_dir, out_dir;
  std::vector<std::string> maps_source = {"fitted"};
  std::vector<std::string> light_types;
  std::string align = "auto";
  relume::RenderFlags flags = relume::RenderFlags::ForMeasurement();
  return relume::StageMain(
      "evaluate", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--bundle", bundle_dir, "Bundle folder")->required();
        app.add_option("--truth", truth_dir, "A synthetic shoot's truth/ folder")->required();
        app.add_option("--out", out_dir, "Output folder")->required();
        app.add_option("--maps", maps_source,
                       "fitted; truth: render with truth/maps/ in place of the fitted maps; or the "
                       "roles to take from truth/maps/ (diffuse_albedo,specular_f0,ggx_alpha), the "
                       "others fitted")
            ->delimiter(',')
            ->capture_default_str();
        app.add_option("--light-types", light_types,
                       "Render only lights of these types (flash, point, area, environment); "
                       "\"none\": only the maps are compared")
            ->delimiter(',')
            ->check(CLI::IsMember({"flash", "point", "area", "environment", "none"}));
        app.add_option(
               "--align", align,
               "mesh: first fit the bundle's frame to truth/mesh.obj (a similarity, by "
               "point-to-plane ICP), as a reconstruction from photos alone is known only up "
               "to one; none: take the bundle's frame as the truth's; auto: mesh when the "
               "truth has mesh.obj")
            ->check(CLI::IsMember({"auto", "mesh", "none"}))
            ->capture_default_str();
        flags.Declare(app);
      },
      [&] {
        const relume::RenderOptions options = flags.Resolve();
        const relume::fs::path truth(truth_dir), out(out_dir);
        relume::Bundle bundle = relume::ReadBundle(bundle_dir);
        const bool has_truth_mesh = relume::fs::exists(truth / "mesh.obj");
        const relume::Mesh truth_mesh =
            has_truth_mesh ? relume::ReadMesh(truth / "mesh.obj") : relume::Mesh();
        relume::Json alignment = "none";
        if (align == "mesh" && !has_truth_mesh)
          relume::Fail("{}: no mesh.obj to align the bundle to (use --align none)", truth_dir);
        if (align == "auto" && !has_truth_mesh)
          spdlog::info("{} has no mesh.obj: the bundle's frame is taken as the truth's", truth_dir);
        if (align != "none" && has_truth_mesh) alignment = AlignToTruth(&bundle, truth_mesh);
        // Where the texels lie in the truth maps: after the alignment, which moves them.
        const relume::TruthCorrespondence correspondence =
            has_truth_mesh ? relume::CorrespondToTruth(bundle, truth_mesh)
                           : relume::AssumeSameLayout(bundle);
        if (!correspondence.same_layout) {
          spdlog::info(
              "the bundle's mesh is not the truth's: texels take the truth maps at their "
              "closest truth point (median distance {:.3f} mm)",
              1e3 * relume::Median(std::vector<double>(correspondence.distance.begin(),
                                                       correspondence.distance.end())));
        }
        // "truth" is every role; the list is validated before any rendering starts.
        const bool fitted_maps = maps_source == std::vector<std::string>{"fitted"};
        if (maps_source == std::vector<std::string>{"truth"}) maps_source = relume::TruthMapRoles();
        if (!fitted_maps) {
          bundle.maps =
              relume::TruthMapsOnAtlas(bundle, truth / "maps", correspondence, maps_source);
        }
        const relume::CameraSet views = relume::ReadCamerasJson(truth / "eval" / "cameras.json");
        std::vector<relume::Light> lights = relume::ReadLights(truth / "eval" / "lights.json");
        if (!light_types.empty()) {
          std::erase_if(lights, [&](const relume::Light& light) {
            return std::find(light_types.begin(), light_types.end(),
                             relume::LightTypeName(light.type)) == light_types.end();
          });
        }
        relume::fs::create_directories(out);
        const relume::Renderer renderer(bundle);

        relume::Json images = relume::Json::array();
        std::map<std::string, std::vector<relume::ImageMetrics>> by_type;
        size_t done = 0;
        for (const relume::Camera& view : views.cameras) {
          // The object mask is the alpha of this view's flash render (transparent background).
          const relume::Image flash_truth =
              relume::ReadImage(truth / "eval" / (view.image_name + "_flash.exr"), true);
          const std::vector<uint8_t> mask = relume::MaskFromAlpha(flash_truth);
          for (const relume::Light& light : lights) {
            const std::string stem = view.image_name + "_" + light.name;
            spdlog::info("[{}/{}] {} ({}, {})", ++done, views.cameras.size() * lights.size(), stem,
                         relume::LightTypeName(light.type), flags.method);
            const relume::Image truth_image =
                relume::ReadImage(truth / "eval" / (stem + ".exr"), true);
            const relume::Image rendered = renderer.Render(view, light, options);
            if (rendered.width != truth_image.width || rendered.height != truth_image.height) {
              relume::Fail("{}: truth is {}x{} but the eval camera is {}x{}", stem,
                           truth_image.width, truth_image.height, rendered.width, rendered.height);
            }
            relume::WriteImage(out / (stem + ".exr"), rendered);
            const relume::ImageMetrics m = relume::CompareImages(rendered, truth_image, mask);
            by_type[relume::LightTypeName(light.type)].push_back(m);
            spdlog::info("    PSNR-L {:.2f} dB, PSNR-H {:.2f} dB, SSIM {:.4f}", m.psnr_l, m.psnr_h,
                         m.ssim);
            images.push_back({{"view", view.image_name},
                              {"light", light.name},
                              {"type", relume::LightTypeName(light.type)},
                              {"psnr_l", m.psnr_l},
                              {"psnr_h", m.psnr_h},
                              {"ssim", m.ssim},
                              {"pixels", m.pixels}});
          }
        }
        relume::Json means = relume::Json::object();
        for (const auto& [type, list] : by_type) {
          double l = 0, h = 0, s = 0;
          for (const relume::ImageMetrics& m : list) {
            l += m.psnr_l;
            h += m.psnr_h;
            s += m.ssim;
          }
          const double n = double(list.size());
          means[type] = {
              {"psnr_l", l / n}, {"psnr_h", h / n}, {"ssim", s / n}, {"images", list.size()}};
          spdlog::info("mean over {:<12} PSNR-L {:.2f} dB  PSNR-H {:.2f} dB  SSIM {:.4f}", type,
                       l / n, h / n, s / n);
        }
        relume::Json metrics = {
            {"method", flags.method},
            {"render_options", flags.ToJson()},
            {"bundle", bundle_dir},
            {"truth", truth_dir},
            {"maps_source", fitted_maps ? relume::Json("fitted") : relume::Json(maps_source)},
            {"alignment", alignment},
            {"mask", "alpha >= 0.5 of <view>_flash.exr"},
            {"images", images},
            {"means_by_light_type", means}};
        metrics["truth_lookup"] = !has_truth_mesh ? "uv (assumed: the truth has no mesh.obj)"
                                  : correspondence.same_layout
                                      ? "uv (the bundle's mesh has the truth's UVs)"
                                      : "closest point of the truth mesh";
        if (fitted_maps && relume::fs::exists(truth / "maps" / "diffuse_albedo.exr")) {
          metrics["maps"] = relume::CompareWithTruthMaps(bundle, truth / "maps", correspondence);
          spdlog::info("maps: {}", metrics["maps"].dump());
        }
        if (has_truth_mesh) {
          metrics["normals"] = relume::CompareNormals(bundle, correspondence);
          spdlog::info("normals: {}", metrics["normals"].dump());
        }
        relume::WriteJsonFileAtomic(out / "metrics.json", metrics);
        spdlog::info("wrote {}", (out / "metrics.json").string());
      });
}
