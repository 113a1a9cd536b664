#include "relume/map_comparison.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <spdlog/fmt/ranges.h>
#include <tbb/parallel_for.h>

#include "relume/albedo_deblur.h"
#include "relume/error.h"
#include "relume/fitting.h"
#include "relume/mesh_distance.h"
#include "relume/statistics.h"

namespace relume {
namespace {

// A UV in a map's pixels (row 0 = v 1).
glm::vec2 UvInMap(const glm::vec2& uv, const Image& map) {
  return {uv.x * float(map.width), (1.0f - uv.y) * float(map.height)};
}

// Whether two meshes have the same faces with the same corner UVs.
bool SameUvLayout(const Mesh& a, const Mesh& b) {
  if (!a.HasUVs() || a.faces.size() != b.faces.size() ||
      a.corner_uvs.size() != b.corner_uvs.size()) {
    return false;
  }
  for (size_t i = 0; i < a.corner_uvs.size(); ++i) {
    if (glm::length(a.corner_uvs[i] - b.corner_uvs[i]) > 1e-6f) return false;
  }
  return true;
}

// Per-texel errors of F0 and alpha over a set of texels, summarised by median and 90th
// percentile (the tail is what a render's PSNR feels).
struct SpecularErrors {
  std::vector<double> metal_f0, dielectric_f0, alpha;

  void Add(bool metal, const glm::vec3& fit_f0, const glm::vec3& true_f0, double alpha_error) {
    if (metal) {
      double rel = 0;
      for (int c = 0; c < 3; ++c) {
        rel += std::abs(fit_f0[c] - true_f0[c]) / std::max(true_f0[c], 1e-3f);
      }
      metal_f0.push_back(rel / 3);
    } else {
      dielectric_f0.push_back(std::abs((fit_f0.x + fit_f0.y + fit_f0.z) / 3 - 0.04));
    }
    alpha.push_back(alpha_error);
  }

  Json Summary() const {
    Json out = {{"texels", alpha.size()}};
    if (alpha.empty()) return out;
    out["ggx_alpha_median_abs_error"] = Median(alpha);
    out["ggx_alpha_p90_abs_error"] = Percentile(alpha, 0.9);
    if (!metal_f0.empty()) {
      out["f0_metal_median_relative_error"] = Median(metal_f0);
      out["f0_metal_p90_relative_error"] = Percentile(metal_f0, 0.9);
    }
    if (!dielectric_f0.empty()) {
      out["f0_dielectric_median_abs_deviation"] = Median(dielectric_f0);
      out["f0_dielectric_p90_abs_deviation"] = Percentile(dielectric_f0, 0.9);
    }
    return out;
  }
};

constexpr float kConfident = 0.5f;  // the split of the confidence breakdown

// The mean of `map` over the atlas texels of the 3 x 3 block around (x, y).
glm::vec3 BlockMean(const TexelAtlas& atlas, const Image& map, int x, int y) {
  glm::vec3 sum(0.0f);
  int count = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (atlas.Lookup(x + dx, y + dy) < 0) continue;
      sum += map.Rgb(x + dx, y + dy);
      ++count;
    }
  }
  return sum / float(std::max(count, 1));
}

// A truth map (any size) resampled at the atlas texels' places in the truth into `target`.
void ResampleOnAtlas(const TexelAtlas& atlas, const TruthCorrespondence& truth, const Image& source,
                     Image* target) {
  const int res = atlas.resolution;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const glm::vec2 p = UvInMap(truth.uv[t], source);
    for (int c = 0; c < target->channels; ++c) {
      target->At(x, y, c) = source.Bilinear(p.x, p.y, std::min(c, source.channels - 1));
    }
  }
}

// The maps truth/maps/ holds, by the bundle manifest's role names.
struct TruthMap {
  const char* role;
  Image MaterialMaps::*image;
};
constexpr TruthMap kTruthMaps[] = {{"diffuse_albedo", &MaterialMaps::diffuse_albedo},
                                   {"specular_f0", &MaterialMaps::specular_f0},
                                   {"ggx_alpha", &MaterialMaps::ggx_alpha}};

}  // namespace

TruthCorrespondence CorrespondToTruth(const Bundle& bundle, const Mesh& truth_mesh) {
  const TexelAtlas& atlas = bundle.atlas;
  const int res = atlas.resolution;
  TruthCorrespondence out;
  out.same_layout = SameUvLayout(bundle.mesh, truth_mesh);
  out.uv.resize(atlas.Count());
  out.normal.assign(atlas.Count(), glm::vec3(0.0f));
  out.distance.assign(atlas.Count(), 0.0f);
  if (out.same_layout) {
    out = AssumeSameLayout(bundle);
    const TexelAtlas on_truth = RasterizeAtlas(truth_mesh, res);
    for (size_t t = 0; t < atlas.Count(); ++t) {
      const uint32_t texel = atlas.texel_of_index[t];
      const int k = on_truth.Lookup(int(texel % res), int(texel / res));
      if (k >= 0) out.normal[t] = on_truth.normals[size_t(k)];
    }
    return out;
  }
  if (!truth_mesh.HasUVs()) Fail("the truth mesh has no UVs: its maps cannot be looked up");
  const TriangleGrid grid(truth_mesh);
  tbb::parallel_for(size_t(0), atlas.Count(), [&](size_t t) {
    uint32_t face = 0;
    glm::vec2 bary;
    out.distance[t] = grid.Closest(atlas.positions[t], &face, &bary);
    out.uv[t] = truth_mesh.UvAt(face, bary.x, bary.y);
    out.normal[t] = truth_mesh.NormalAt(face, bary.x, bary.y);
  });
  return out;
}

TruthCorrespondence AssumeSameLayout(const Bundle& bundle) {
  const TexelAtlas& atlas = bundle.atlas;
  const int res = atlas.resolution;
  TruthCorrespondence out;
  out.same_layout = true;
  out.uv.resize(atlas.Count());
  out.normal.assign(atlas.Count(), glm::vec3(0.0f));
  out.distance.assign(atlas.Count(), 0.0f);
  for (size_t t = 0; t < atlas.Count(); ++t) {
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    out.uv[t] = {(float(x) + 0.5f) / float(res), 1.0f - (float(y) + 0.5f) / float(res)};
  }
  return out;
}

const std::vector<std::string>& TruthMapRoles() {
  static const std::vector<std::string> roles = [] {
    std::vector<std::string> names;
    for (const TruthMap& map : kTruthMaps) names.emplace_back(map.role);
    return names;
  }();
  return roles;
}

MaterialMaps TruthMapsOnAtlas(const Bundle& bundle, const std::filesystem::path& truth_maps,
                              const TruthCorrespondence& truth,
                              const std::vector<std::string>& roles) {
  for (const std::string& role : roles) {
    if (std::find(TruthMapRoles().begin(), TruthMapRoles().end(), role) == TruthMapRoles().end()) {
      Fail("truth maps: no role '{}' ({})", role, fmt::join(TruthMapRoles(), ", "));
    }
  }
  MaterialMaps maps = bundle.maps;
  for (const TruthMap& map : kTruthMaps) {
    if (std::find(roles.begin(), roles.end(), map.role) == roles.end()) continue;
    ResampleOnAtlas(bundle.atlas, truth,
                    ReadImage(truth_maps / (std::string(map.role) + ".exr"), true),
                    &(maps.*map.image));
  }
  return maps;
}

Json CompareWithTruthMaps(const Bundle& bundle, const std::filesystem::path& truth_maps,
                          const TruthCorrespondence& truth, int min_photos) {
  // The truth albedo on the atlas: the 3 x 3 means below need it texel by texel.
  Image truth_diffuse(bundle.atlas.resolution, bundle.atlas.resolution, 3);
  ResampleOnAtlas(bundle.atlas, truth, ReadImage(truth_maps / "diffuse_albedo.exr", true),
                  &truth_diffuse);
  const Image f0 = ReadImage(truth_maps / "specular_f0.exr", true);
  const Image alpha = ReadImage(truth_maps / "ggx_alpha.exr", true);
  const Image metallic = ReadImage(truth_maps / "metallic.png", true);
  const TexelAtlas& atlas = bundle.atlas;
  const int res = atlas.resolution;
  // Besides texel by texel, at the scale of 3 x 3 texels: a truth map with detail finer than
  // the photos resolve caps the texel-by-texel figure whatever the fit does.
  double squared = 0, squared_block = 0, squared_detail = 0;
  size_t values = 0;
  SpecularErrors all, confident, unconfident;
  const Image& confidence = bundle.maps.confidence;  // older bundles may have none
  const bool has_confidence =
      confidence.width == res && confidence.height == res && confidence.channels >= 1;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (!atlas.inside[t] || bundle.ibr_samples.CountAt(t) < size_t(min_photos)) continue;
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    auto at = [&](const Image& image) { return UvInMap(truth.uv[t], image); };
    const glm::vec2 pf = at(f0), pa = at(alpha), pm = at(metallic);
    const glm::vec3 true_diffuse = truth_diffuse.Rgb(x, y);
    const glm::vec3 fit_diffuse = bundle.maps.diffuse_albedo.Rgb(x, y);
    const glm::vec3 true_block = BlockMean(atlas, truth_diffuse, x, y);
    const glm::vec3 fit_block = BlockMean(atlas, bundle.maps.diffuse_albedo, x, y);
    for (int c = 0; c < 3; ++c) {
      squared += double(fit_diffuse[c] - true_diffuse[c]) * (fit_diffuse[c] - true_diffuse[c]);
      squared_block += double(fit_block[c] - true_block[c]) * (fit_block[c] - true_block[c]);
      squared_detail += double(true_block[c] - true_diffuse[c]) * (true_block[c] - true_diffuse[c]);
      ++values;
    }
    const glm::vec3 true_f0 = f0.BilinearRgb(pf.x, pf.y);
    const glm::vec3 fit_f0 = bundle.maps.specular_f0.Rgb(x, y);
    const bool metal = metallic.Bilinear(pm.x, pm.y, 0) > 0.5f;
    const double alpha_error =
        std::abs(bundle.maps.ggx_alpha.At(x, y, 0) - alpha.Bilinear(pa.x, pa.y, 0));
    all.Add(metal, fit_f0, true_f0, alpha_error);
    if (has_confidence) {
      (confidence.At(x, y, 0) >= kConfident ? confident : unconfident)
          .Add(metal, fit_f0, true_f0, alpha_error);
    }
  }
  if (values == 0) Fail("no texel is seen by {} photos; nothing to compare", min_photos);
  auto psnr = [&](double sum) {
    const double mse = sum / double(values);
    return mse > 0 ? 10 * std::log10(1.0 / mse) : 100.0;
  };
  Json out = all.Summary();
  out["min_photos"] = min_photos;
  out["diffuse_albedo_psnr"] = psnr(squared);
  out["diffuse_albedo_psnr_3x3"] = psnr(squared_block);
  // The truth against its own 3 x 3 means: what a map that resolves no finer would score.
  out["truth_albedo_3x3_psnr"] = psnr(squared_detail);
  out["photo_pixel_texels"] = PhotoPixelInTexels(atlas, bundle.ibr_samples, bundle.cameras);
  out["metal_texels"] = all.metal_f0.size();
  out["dielectric_texels"] = all.dielectric_f0.size();
  // Whether the confidence map says where the fit can be trusted: the same errors over the
  // texels above and below the split.
  if (has_confidence) {
    out["by_confidence"] = {{"split", kConfident},
                            {"confident", confident.Summary()},
                            {"unconfident", unconfident.Summary()}};
  }
  return out;
}

Json CompareNormals(const Bundle& bundle, const TruthCorrespondence& truth, int min_photos) {
  const TexelAtlas& atlas = bundle.atlas;
  const int res = atlas.resolution;
  const Image& fitted = bundle.maps.normal;
  const bool has_map = fitted.width == res && fitted.height == res && fitted.channels >= 3;
  auto angle = [](const glm::vec3& a, const glm::vec3& b) {
    const float c = glm::dot(glm::normalize(a), glm::normalize(b));
    return double(glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f))));
  };
  std::vector<double> mesh_error, fitted_error;
  for (size_t t = 0; t < atlas.Count(); ++t) {
    if (!atlas.inside[t] || bundle.ibr_samples.CountAt(t) < size_t(min_photos)) continue;
    const uint32_t texel = atlas.texel_of_index[t];
    const int x = int(texel % res), y = int(texel / res);
    const glm::vec3 true_normal = truth.normal[t];
    if (true_normal == glm::vec3(0.0f)) continue;
    mesh_error.push_back(angle(atlas.normals[t], true_normal));
    if (has_map) fitted_error.push_back(angle(fitted.Rgb(x, y), true_normal));
  }
  if (mesh_error.empty()) Fail("no texel of the bundle is on the truth mesh's atlas");
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double e : v) sum += e;
    return v.empty() ? std::nan("") : sum / double(v.size());
  };
  Json out = {{"texels", mesh_error.size()},
              {"mesh_mean_deg", mean(mesh_error)},
              {"mesh_median_deg", Median(mesh_error)}};
  if (has_map) {
    out["fitted_mean_deg"] = mean(fitted_error);
    out["fitted_median_deg"] = Median(fitted_error);
  }
  return out;
}

}  // namespace relume
