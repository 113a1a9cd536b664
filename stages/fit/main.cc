// relume_fit: per-texel Levenberg–Marquardt of diffuse albedo, F0 and GGX alpha (METHOD §2),
// with an error and a confidence map. Writes WS/fit/maps/*.exr.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "relume/albedo_deblur.h"
#include "relume/albedo_super_resolution.h"
#include "relume/fitting.h"
#include "relume/interreflection.h"
#include "relume/json_io.h"
#include "relume/shoot.h"
#include "relume/stage.h"
#include "relume/texel_fill.h"

namespace {

// An imported mesh is usually the object's known, exact geometry (refining its normals only
// adds the fit's noise: about 2 degrees, and 1.8 dB PSNR-L under the flash on suzanne); a mesh
// from multi-view stereo carries its own errors, which refinement halves.
bool MeshWasImported(const relume::fs::path& ws) {
  const relume::fs::path record = ws / "mesh" / "record.json";
  if (!relume::fs::exists(record)) return true;
  const relume::Json json = relume::ReadJsonFile(record);
  return json.value("parameters", relume::Json::object()).value("import_mesh", false);
}

}  // namespace

int main(int argc, char** argv) {
  std::string shoot_dir, workspace;
  relume::FitOptions options;
  bool force = false, no_smith = false, no_metal = false;
  int interreflection_rays = 16;
  int reflection_rays = 4;
  float reflection_alpha = 0.1f;
  // The blur of the albedo as fitted (px, standard deviation): the photos' own (a camera's lens
  // and demosaicing, or in the synthetic shoots the renderer's Blackman-Harris pixel filter,
  // 0.29 px, with their textures' bilinear lookups about as wide again), then the separate
  // stage's bilinear lookup of each photo at a texel's projection (about 0.3 px more). Of those
  // tried on the synthetic shoots, 0.6 px with three steps gave the sharpest albedo map whose
  // renders did not lose on the whole (README, The pipeline).
  float albedo_psf = 0.6f;
  int albedo_deblur_iterations = 3;
  // The albedo fitted from all the samples at once through each photo's footprint, off by
  // default: on the synthetic shoots its maps come out sharper, but their renders score a
  // little lower (README, The pipeline). The blur, reach and prior are the best of those tried
  // there.
  relume::AlbedoSuperResolutionOptions super_resolution;
  super_resolution.sigma_pixels = 0.8f;
  super_resolution.iterations = 0;
  super_resolution.prior_weight = 0.01f;
  super_resolution.reach_texels = 4.0f;
  std::string normals = "auto";
  return relume::StageMain(
      "fit", argc, argv,
      [&](CLI::App& app) {
        app.add_option("shoot", shoot_dir, "Shoot folder")->required();
        app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
        app.add_option("--iterations", options.max_iterations, "LM iterations per texel")
            ->capture_default_str();
        app.add_option("--min-samples", options.min_samples, "Samples needed to fit a texel")
            ->capture_default_str();
        app.add_flag("--no-smith", no_smith, "Leave Smith shadowing-masking out of the model");
        app.add_option("--normals", normals,
                       "refine (fit a correction per texel), keep (the mesh's), or auto: refine a "
                       "mesh built from the photos, keep an imported one")
            ->check(CLI::IsMember({"auto", "refine", "keep"}))
            ->capture_default_str();
        app.add_option("--normal-prior", options.normal_prior_sigma,
                       "Width of the prior that keeps a refined normal near the mesh's (tangent "
                       "offset; 0.15 is about 8.5 degrees)")
            ->capture_default_str();
        app.add_option("--neighbourhood-normal-prior", options.neighbourhood_normal_sigma,
                       "Second pass: width of the prior towards the neighbours' normal (a plane "
                       "fitted to theirs)")
            ->capture_default_str();
        app.add_option("--neighbourhood-normal-radius", options.neighbourhood_normal_radius,
                       "Second pass: texels each side (at atlas 1024; in proportion at other "
                       "resolutions) whose normals, fitted by a plane, become the prior (0: the "
                       "mesh's)")
            ->capture_default_str();
        app.add_option("--neighbourhood-radius", options.neighbourhood_radius,
                       "Second pass: texels each side whose median F0 and alpha become the prior "
                       "(0: none)")
            ->capture_default_str();
        app.add_option("--dielectric-f0-prior", options.prior_f0_sigma,
                       "First pass: width of the prior towards a dielectric's F0 (0.04)")
            ->capture_default_str();
        app.add_option("--dielectric-alpha-prior", options.prior_log_alpha_sigma,
                       "First pass: width of the prior towards log alpha 0.25")
            ->capture_default_str();
        app.add_option("--neighbourhood-f0-prior", options.neighbourhood_f0_sigma,
                       "Second pass: width of the prior towards the neighbours' median F0")
            ->capture_default_str();
        app.add_option("--neighbourhood-alpha-prior", options.neighbourhood_log_alpha_sigma,
                       "Second pass: width of the prior towards the neighbours' median log alpha")
            ->capture_default_str();
        app.add_option("--region-radius", options.region_radius,
                       "Second pass: how far a texel whose samples missed its specular peak looks "
                       "for well-sampled texels of its diffuse albedo to take its prior from (0: "
                       "only the neighbourhood)")
            ->capture_default_str();
        app.add_option("--region-min-confidence", options.region_min_confidence,
                       "Second pass: texels below this confidence take the region's prior; those "
                       "above it are the region's donors")
            ->capture_default_str();
        app.add_option("--region-albedo-tolerance", options.region_albedo_tolerance,
                       "Second pass: how far (per channel) a donor's diffuse albedo may be from "
                       "the texel's own to count as its material")
            ->capture_default_str();
        app.add_option("--noise-floor", options.noise_floor,
                       "Noise width of a dark measurement, in linear pixel units (each sample's "
                       "width is this plus --noise-relative times its radiance)")
            ->capture_default_str();
        app.add_option("--noise-relative", options.noise_relative,
                       "Noise width's share of a sample's radiance (JPEG, photon noise)")
            ->capture_default_str();
        app.add_option("--robust-scale", options.robust_scale,
                       "Residuals beyond this many noise widths are down-weighted (Cauchy loss)")
            ->capture_default_str();
        app.add_option("--view-weight-exponent", options.view_weight_exponent,
                       "Samples weigh (n.v)^exponent, so grazing views count less")
            ->capture_default_str();
        app.add_option("--grazing-diffuse-noise", options.grazing_diffuse_noise,
                       "A grazing sample's extra noise: this share of its diffuse radiance "
                       "times 1/(n.v) - 1 (texture blur, departures from Lambert)")
            ->capture_default_str();
        app.add_option("--interreflection-rays", interreflection_rays,
                       "Rays per texel that find the flash light reflected onto it off the rest "
                       "of the object, which the diffuse fit then accounts for (0: ignore it)")
            ->check(CLI::Range(0, relume::kMaxInterreflectionRays))
            ->capture_default_str();
        app.add_option("--reflection-rays", reflection_rays,
                       "Rays per sample that find the flash-lit object in the texel's specular "
                       "reflection, which the fit's F0 then reflects as well (0: ignore it)")
            ->check(CLI::Range(0, relume::kMaxReflectionRays))
            ->capture_default_str();
        app.add_option("--reflection-alpha", reflection_alpha,
                       "GGX alpha of the lobe those rays are drawn from")
            ->check(CLI::Range(relume::kMinReflectionLobeAlpha, 1.0f))
            ->capture_default_str();
        app.add_option("--reflection-noise", options.reflection_noise,
                       "A sample's extra noise: this share of the light seen in its reflection, "
                       "times the first pass's F0 (the estimate takes every surface for diffuse, "
                       "a metal's too)")
            ->capture_default_str();
        app.add_flag("--no-metal-hypothesis", no_metal,
                     "Fit every texel as a dielectric (no metal refit of diffuse-free texels)");
        app.add_option("--metal-f0", options.metal_f0,
                       "Metal hypothesis: prior F0 of the strongest channel")
            ->capture_default_str();
        app.add_option("--metal-max-diffuse", options.metal_max_diffuse,
                       "Metal hypothesis: tried where the fitted diffuse albedo stays below this")
            ->capture_default_str();
        app.add_option("--albedo-deblur", albedo_psf,
                       "The photos' blur (point-spread standard deviation, in photo pixels) "
                       "taken back out of the diffuse albedo map, whose renders blur it again, "
                       "on the surface and so across the charts' seams, and out of the charts' "
                       "edges, where it mixed in the surface beyond the seam (0: keep the map "
                       "as the photos saw it)")
            ->check(CLI::Range(0.0, 2.0))
            ->capture_default_str();
        app.add_option("--albedo-deblur-iterations", albedo_deblur_iterations,
                       "Steps of the deblur's iteration (Van Cittert's, each value kept within "
                       "its 3 x 3 neighbours' range): 1 undoes the blur to second order, more "
                       "to higher orders")
            ->check(CLI::Range(1, 16))
            ->capture_default_str();
        app.add_option("--albedo-super-resolution", super_resolution.iterations,
                       "Conjugate-gradient steps of the diffuse albedo's fit to all the "
                       "samples at once, each read through its photo's pixel footprint on the "
                       "surface (0: the albedo texel by texel, then the deblur above)")
            ->check(CLI::Range(0, 200))
            ->capture_default_str();
        app.add_option("--albedo-super-resolution-blur", super_resolution.sigma_pixels,
                       "The photos' blur that the albedo's fit to all the samples models "
                       "(point-spread standard deviation, in photo pixels)")
            ->check(CLI::Range(0.1, 4.0))
            ->capture_default_str();
        app.add_option("--fill-neighbours", options.fill_neighbours,
                       "Texels without data take the median material of this many nearest "
                       "fitted texels (0: they keep the prior, black where no photo saw them)")
            ->capture_default_str();
        app.add_flag("--force", force, "Rerun even when up to date");
      },
      [&] {
        const relume::fs::path ws(workspace);
        options.smith_g = !no_smith;
        options.metal_hypothesis = !no_metal;
        options.refine_normals = normals == "refine" || (normals == "auto" && !MeshWasImported(ws));
        options.Check();
        const relume::fs::path shoot_json = relume::fs::path(shoot_dir) / "shoot.json";
        const relume::Json params = {
            {"iterations", options.max_iterations},
            {"min_samples", options.min_samples},
            {"smith_g", options.smith_g},
            {"normals", normals},
            {"refine_normals", options.refine_normals},
            {"normal_prior_sigma", options.normal_prior_sigma},
            {"neighbourhood_normal_sigma", options.neighbourhood_normal_sigma},
            {"neighbourhood_normal_radius", options.neighbourhood_normal_radius},
            {"prior_f0_sigma", options.prior_f0_sigma},
            {"prior_log_alpha_sigma", options.prior_log_alpha_sigma},
            {"neighbourhood_radius", options.neighbourhood_radius},
            {"neighbourhood_f0_sigma", options.neighbourhood_f0_sigma},
            {"neighbourhood_log_alpha_sigma", options.neighbourhood_log_alpha_sigma},
            {"region_radius", options.region_radius},
            {"region_min_confidence", options.region_min_confidence},
            {"region_albedo_tolerance", options.region_albedo_tolerance},
            {"region_max_extra_error", options.region_max_extra_error},
            {"noise_floor", options.noise_floor},
            {"noise_relative", options.noise_relative},
            {"robust_scale", options.robust_scale},
            {"view_weight_exponent", options.view_weight_exponent},
            {"grazing_diffuse_noise", options.grazing_diffuse_noise},
            {"interreflection_rays", interreflection_rays},
            {"reflection_rays", reflection_rays},
            {"reflection_alpha", reflection_alpha},
            {"reflection_noise", options.reflection_noise},
            {"metal_hypothesis", options.metal_hypothesis},
            {"metal_f0", options.metal_f0},
            {"metal_max_diffuse", options.metal_max_diffuse},
            {"fill_neighbours", options.fill_neighbours},
            {"albedo_deblur", albedo_psf},
            {"albedo_deblur_iterations", albedo_deblur_iterations},
            {"albedo_super_resolution", super_resolution.iterations},
            {"albedo_super_resolution_blur", super_resolution.sigma_pixels},
            // The blur is taken out on the surface, across seams: a map deblurred in the atlas
            // alone (before this entry) is out of date.
            {"albedo_deblur_kernel", "surface"},
            // F0 and alpha along the charts' edges taken from inside (before: the albedo only).
            {"chart_edge_maps", "diffuse_albedo,specular_f0,ggx_alpha"}};
        relume::StageRun run(ws, "fit", params, {ws / "separate", ws / "mesh", shoot_json});
        if (!force && run.UpToDate()) {
          spdlog::info("fit is up to date; skipping (use --force to rerun)");
          return;
        }
        const relume::FlashCalibration flash = relume::ReadFlashCalibration(shoot_json);
        const relume::CameraSet cameras = relume::ReadCamerasJson(ws / "separate" / "cameras.json");
        const relume::TexelAtlas atlas = relume::ReadAtlas(ws / "separate" / "atlas.bin");
        const relume::SampleStack samples = relume::ReadSampleStack(
            ws / "separate" / "samples.bin", atlas.Count(), uint32_t(cameras.cameras.size()));
        const relume::Image diffuse =
            relume::ReadImage(ws / "separate" / "diffuse_estimate.exr", true);
        const std::vector<relume::PhotoGeometry> photos = relume::PhotoGeometries(cameras, flash);
        // Under the flash a concavity also receives light off its own walls, which the separate
        // stage's diffuse estimate lights: the diffuse term takes it in, and a glossy surface
        // shows those walls in its reflection (on torus_metal's inner ring, metal otherwise
        // fitted with a diffuse albedo of 0.07 where it has none).
        std::vector<glm::vec3> indirect, reflected;
        if (interreflection_rays > 0 || reflection_rays > 0) {
          const relume::Mesh mesh = relume::ReadMesh(ws / "mesh" / "mesh.obj");
          // Each is 12 bytes a sample: only the terms asked for are held.
          if (interreflection_rays > 0) {
            indirect = relume::FlashInterreflection(atlas, samples, mesh, photos, flash.intensity,
                                                    diffuse, interreflection_rays);
          }
          if (reflection_rays > 0) {
            reflected = relume::FlashReflection(atlas, samples, mesh, photos, flash.intensity,
                                                diffuse, reflection_rays, reflection_alpha);
          }
        }
        relume::FitSummary summary;
        relume::MaterialMaps maps =
            relume::FitMaterials(atlas, samples, photos, flash.intensity, diffuse, options,
                                 &summary, interreflection_rays > 0 ? &indirect : nullptr,
                                 reflection_rays > 0 ? &reflected : nullptr);
        spdlog::info(
            "{} of {} texels fitted in {:.1f} s ({:.0f} texels/s), mean relative RMS {:.3f}",
            summary.fitted, summary.texels, summary.seconds,
            summary.texels / std::max(summary.seconds, 1e-9), summary.mean_rms_error);
        if (summary.filled > 0) {
          spdlog::info(
              "{} texels without data took the material of their {} nearest fitted "
              "texels (confidence 0)",
              summary.filled, options.fill_neighbours);
        }
        // The albedo as fitted explains the samples, blur and all: the bake stage takes the
        // specular residuals of the image-based method against it, not the deblurred map.
        const relume::Image fitted_albedo = maps.diffuse_albedo;
        float sigma = 0.0f;
        int seam_band = 0;
        if (albedo_psf > 0) {
          const double pixel = relume::PhotoPixelInTexels(atlas, samples, cameras);
          // Beyond 4 texels the atlas is far finer than the photos: nothing sharp to restore.
          sigma = std::min(4.0f, float(albedo_psf * pixel));
          // The blur reaches 2 sigma across a chart's edge.
          seam_band = int(std::ceil(2.0f * sigma));
          // The blur mixed the surface beyond a chart's edge into its F0 and alpha as well: on
          // torus_metal, where the metals change at seams, a line of dielectric along them.
          for (relume::Image* map : {&maps.specular_f0, &maps.ggx_alpha}) {
            relume::ReplaceSeamBand(atlas, seam_band, map);
          }
          spdlog::info(
              "the photos' blur of {:.2f} px is {:.2f} texels (a photo pixel spans "
              "{:.2f}); {} texels along the charts' edges taken from inside",
              albedo_psf, sigma, pixel, seam_band);
        }
        if (super_resolution.iterations > 0) {
          // From the map as fitted, under the F0 and alpha whose chart edges are settled.
          relume::SuperResolveAlbedo(atlas, samples, cameras, photos, flash.intensity, maps,
                                     options, interreflection_rays > 0 ? &indirect : nullptr,
                                     reflection_rays > 0 ? &reflected : nullptr, super_resolution,
                                     &maps.diffuse_albedo);
        }
        // A chart's edges saw beyond the seam, and after the super-resolution too its two outer
        // rings come out nearer the truth taken from inside (README, The pipeline).
        relume::ReplaceSeamBand(atlas, seam_band, &maps.diffuse_albedo);
        if (super_resolution.iterations == 0 && sigma > 0) {
          relume::DeblurAlbedo(atlas, sigma, albedo_deblur_iterations, &maps.diffuse_albedo);
          spdlog::info("diffuse albedo deblurred ({} steps)", albedo_deblur_iterations);
        } else if (super_resolution.iterations > 0) {
          relume::FillGutterFromInside(atlas, &maps.diffuse_albedo);
        }
        // Whatever the blur, a gutter texel's samples saw the surface beyond its chart's edge.
        relume::FillGutterFromInside(atlas, &maps.specular_f0);
        relume::FillGutterFromInside(atlas, &maps.ggx_alpha);
        const relume::fs::path maps_dir = run.Output() / "maps";
        relume::fs::create_directories(maps_dir);
        relume::WriteImage(maps_dir / "diffuse_albedo.exr", maps.diffuse_albedo, true);
        relume::WriteImage(maps_dir / "diffuse_albedo_fitted.exr", fitted_albedo, true);
        relume::WriteImage(maps_dir / "specular_f0.exr", maps.specular_f0, true);
        relume::WriteImage(maps_dir / "ggx_alpha.exr", maps.ggx_alpha, true);
        relume::WriteImage(maps_dir / "normal.exr", maps.normal, true);
        relume::WriteImage(maps_dir / "fit_error.exr", maps.fit_error, true);
        relume::WriteImage(maps_dir / "confidence.exr", maps.confidence, true);
        // No timing here: the summary enters the bundle's manifest, which must be bit-identical
        // for the same inputs (the record's "seconds" has the time).
        run.Commit({{"texels", summary.texels},
                    {"fitted", summary.fitted},
                    {"filled", summary.filled},
                    {"mean_rms_error", summary.mean_rms_error},
                    {"albedo_deblur_texels", sigma},
                    {"albedo_seam_band", seam_band}});
      });
}
