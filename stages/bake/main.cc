// relume_bake: the versioned, self-describing relightable bundle (WS/bundle/manifest.json with
// every file's role, size and SHA-256), including the per-view microfacet samples for IBR.
#include <spdlog/spdlog.h>

#include <cmath>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/interreflection.h"
#include "relume/json_io.h"
#include "relume/separation.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string shoot_dir, workspace;
  bool force = false;
  return relume::StageMain(
      "bake", argc, argv,
      [&](CLI::App& app) {
        app.add_option("shoot", shoot_dir, "Shoot folder")->required();
        app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
        app.add_flag("--force", force, "Rerun even when up to date");
      },
      [&] {
        const relume::fs::path ws(workspace);
        const relume::fs::path shoot_json = relume::fs::path(shoot_dir) / "shoot.json";
        // `microfacet_samples_about`: a bundle baked before the samples followed the fit's
        // refined normals (the normals the renderer shades with) is out of date.
        relume::StageRun run(ws, "bundle",
                             {{"schema_version", relume::kBundleSchemaVersion},
                              {"microfacet_samples_about", "shading_normals"}},
                             {ws / "mesh", ws / "separate", ws / "fit", shoot_json});
        if (!force && run.UpToDate()) {
          spdlog::info("bundle is up to date; skipping (use --force to rerun)");
          return;
        }
        relume::Bundle bundle;
        spdlog::info("[1/3] reading the mesh, atlas, samples and maps");
        bundle.flash = relume::ReadFlashCalibration(shoot_json);
        bundle.mesh = relume::ReadMesh(ws / "mesh" / "mesh.obj");
        bundle.cameras = relume::ReadCamerasJson(ws / "separate" / "cameras.json");
        bundle.atlas = relume::ReadAtlas(ws / "separate" / "atlas.bin");
        const relume::SampleStack samples =
            relume::ReadSampleStack(ws / "separate" / "samples.bin", bundle.atlas.Count(),
                                    uint32_t(bundle.cameras.cameras.size()));
        const relume::fs::path maps = ws / "fit" / "maps";
        bundle.maps.diffuse_albedo = relume::ReadImage(maps / "diffuse_albedo.exr", true);
        bundle.maps.specular_f0 = relume::ReadImage(maps / "specular_f0.exr", true);
        bundle.maps.ggx_alpha = relume::ReadImage(maps / "ggx_alpha.exr", true);
        bundle.maps.normal = relume::ReadImage(maps / "normal.exr", true);
        bundle.maps.fit_error = relume::ReadImage(maps / "fit_error.exr", true);
        bundle.maps.confidence = relume::ReadImage(maps / "confidence.exr", true);
        // What the fit's albedo explained of the samples, before its deblurring (fit stages
        // before that wrote only the one map).
        const relume::fs::path fitted_albedo_path = maps / "diffuse_albedo_fitted.exr";
        const relume::Image fitted_albedo = relume::fs::exists(fitted_albedo_path)
                                                ? relume::ReadImage(fitted_albedo_path, true)
                                                : bundle.maps.diffuse_albedo;
        if (fitted_albedo.width != bundle.maps.diffuse_albedo.width ||
            fitted_albedo.height != bundle.maps.diffuse_albedo.height) {
          relume::Fail("{}: {}x{}, but diffuse_albedo.exr is {}x{}", fitted_albedo_path.string(),
                       fitted_albedo.width, fitted_albedo.height, bundle.maps.diffuse_albedo.width,
                       bundle.maps.diffuse_albedo.height);
        }
        spdlog::info("[2/3] microfacet samples for image-based relighting");
        const std::vector<relume::PhotoGeometry> photos =
            relume::PhotoGeometries(bundle.cameras, bundle.flash);
        bundle.provenance = {{"stages", relume::Json::object()}};
        for (const char* stage : {"sfm", "mesh", "separate", "fit"}) {
          const relume::fs::path record = ws / stage / "record.json";
          if (relume::fs::exists(record)) {
            const relume::Json json = relume::ReadJsonFile(record);
            bundle.provenance["stages"][stage] = {
                {"parameters", json.value("parameters", relume::Json())},
                {"summary", json.value("summary", relume::Json())}};
          }
        }
        // The residuals leave out what the fit explained besides the lobe's response to the
        // flash, with the fit's ray counts (from its record; 0 when there is no fit record or
        // it has no such parameter): the flash light off the object's own walls, diffuse, with
        // the albedo as fitted; and those walls seen in reflection, times the fitted F0, as the
        // fit estimated them (the separate stage's albedo). The record is the workspace's: a
        // value outside the fit's own range (an edited or hostile record) is refused rather
        // than cast rays without bound.
        const auto fit_parameter = [&](const char* name, double fallback, double low, double high,
                                       bool whole = false) {
          const relume::Json::json_pointer pointer(std::string("/stages/fit/parameters/") + name);
          if (!bundle.provenance.contains(pointer)) return fallback;
          const relume::Json& value = bundle.provenance.at(pointer);
          if (!value.is_number() || !(value.get<double>() >= low && value.get<double>() <= high) ||
              (whole && value.get<double>() != std::floor(value.get<double>()))) {
            relume::Fail("{}: the fit's parameter {} is {}; expected a {} from {} to {}",
                         (ws / "fit" / "record.json").string(), name, value.dump(),
                         whole ? "whole number" : "number", low, high);
          }
          return value.get<double>();
        };
        // Ray counts: a fractional one is an edited record, not a count to round.
        const int interreflection_rays =
            int(fit_parameter("interreflection_rays", 0, 0, relume::kMaxInterreflectionRays, true));
        const int reflection_rays =
            int(fit_parameter("reflection_rays", 0, 0, relume::kMaxReflectionRays, true));
        const float reflection_alpha =
            float(fit_parameter("reflection_alpha", 0.1, relume::kMinReflectionLobeAlpha, 1.0));
        std::vector<glm::vec3> indirect, reflected;
        if (interreflection_rays > 0) {
          indirect = relume::FlashInterreflection(bundle.atlas, samples, bundle.mesh, photos,
                                                  bundle.flash.intensity, fitted_albedo,
                                                  interreflection_rays);
        }
        if (reflection_rays > 0) {
          const relume::Image estimate =
              relume::ReadImage(ws / "separate" / "diffuse_estimate.exr", true);
          reflected = relume::FlashReflection(bundle.atlas, samples, bundle.mesh, photos,
                                              bundle.flash.intensity, estimate, reflection_rays,
                                              reflection_alpha);
        }
        // About the normals the renderer shades with: the fit's, where it refined them.
        const std::vector<glm::vec3> normals =
            relume::ShadingNormals(bundle.atlas, bundle.maps.normal);
        bundle.ibr_samples = relume::MicrofacetSamples(
            bundle.atlas, samples, photos, bundle.flash.intensity, fitted_albedo,
            indirect.empty() ? nullptr : &indirect, reflected.empty() ? nullptr : &reflected,
            &bundle.maps.specular_f0, &normals);
        spdlog::info("[3/3] writing the bundle");
        relume::WriteBundle(run.Output(), bundle);
        run.Commit({{"texels", bundle.atlas.Count()}, {"photos", bundle.cameras.cameras.size()}});
      });
}
