#include "relume/mvs_fusion.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

struct Sample {
  uint64_t key;
  glm::vec3 p, n;
};

}  // namespace

FusionResult FuseDepthMaps(const std::vector<MvsView>& views,
                           const std::vector<DepthNormalMap>& maps, const FusionOptions& o) {
  FusionResult result;
  double voxel = o.voxel_size;
  if (voxel <= 0) {
    std::vector<double> footprints;
    for (size_t r = 0; r < views.size(); ++r) {
      std::vector<float> d;
      for (float z : maps[r].depth) {
        if (z > 0) d.push_back(z);
      }
      if (d.empty()) continue;
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      footprints.push_back(d[d.size() / 2] / views[r].fx);
    }
    if (footprints.empty()) Fail("multi-view stereo: every depth map is empty");
    std::nth_element(footprints.begin(), footprints.begin() + footprints.size() / 2,
                     footprints.end());
    voxel = footprints[footprints.size() / 2];
  }
  result.voxel_size = voxel;
  const double cos_normal = std::cos(o.max_normal_deg * M_PI / 180);

  std::vector<std::vector<Sample>> per_view(views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t r) {
    const MvsView& ref = views[r];
    const DepthNormalMap& map = maps[r];
    const glm::dmat3 Rt = glm::transpose(ref.R);
    for (int y = 0; y < ref.height; ++y) {
      for (int x = 0; x < ref.width; ++x) {
        const float z = map.Depth(x, y);
        if (z <= 0) continue;
        const glm::dvec3 X = ref.ToWorld(ref.Unproject(x + 0.5, y + 0.5, z));
        const glm::dvec3 n = Rt * glm::dvec3(map.normal[size_t(y) * ref.width + x]);
        int agree = 0;
        glm::dvec3 sum = X;
        for (int j : ref.neighbours) {
          const MvsView& s = views[size_t(j)];
          glm::dvec2 px;
          double zs;
          if (!s.Project(X, &px, &zs)) continue;
          const int sx = int(px.x), sy = int(px.y);
          const float ds = maps[size_t(j)].Depth(sx, sy);
          if (ds <= 0) continue;
          const glm::dvec3 Xs = s.ToWorld(s.Unproject(sx + 0.5, sy + 0.5, ds));
          glm::dvec2 back;
          double zb;
          if (!ref.Project(Xs, &back, &zb)) continue;
          const double reproj = glm::length(back - glm::dvec2(x + 0.5, y + 0.5));
          if (reproj > o.max_reprojection_px || std::abs(zb - z) > o.max_relative_depth * z) {
            continue;
          }
          const glm::dvec3 ns =
              glm::transpose(s.R) * glm::dvec3(maps[size_t(j)].normal[size_t(sy) * s.width + sx]);
          if (glm::dot(ns, n) < cos_normal) continue;
          ++agree;
          sum += Xs;
        }
        if (agree < o.min_consistent) continue;
        const glm::dvec3 P = sum / double(agree + 1);
        const auto q = glm::floor(P / voxel);
        const uint64_t key = (uint64_t(int64_t(q.x) + (1 << 20)) & 0x1FFFFF) |
                             ((uint64_t(int64_t(q.y) + (1 << 20)) & 0x1FFFFF) << 21) |
                             ((uint64_t(int64_t(q.z) + (1 << 20)) & 0x1FFFFF) << 42);
        per_view[r].push_back({key, glm::vec3(P), glm::vec3(n)});
      }
    }
  });
  std::vector<Sample> all;
  for (auto& v : per_view) {
    all.insert(all.end(), v.begin(), v.end());
    std::vector<Sample>().swap(v);
  }
  result.consistent_samples = all.size();
  tbb::parallel_sort(all.begin(), all.end(),
                     [](const Sample& a, const Sample& b) { return a.key < b.key; });
  OrientedPoints fused;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    glm::dvec3 p(0.0), n(0.0);
    while (j < all.size() && all[j].key == all[i].key) {
      p += glm::dvec3(all[j].p);
      n += glm::dvec3(all[j].n);
      ++j;
    }
    if (glm::length(n) > 1e-9) {
      fused.positions.push_back(glm::vec3(p / double(j - i)));
      fused.normals.push_back(glm::vec3(glm::normalize(n)));
      fused.support.push_back(int(j - i));
    }
    i = j;
  }
  // Mask carving: a point that any view sees outside the object's silhouette is not on it.
  std::vector<uint8_t> keep(fused.size(), 1);
  if (o.carve_with_masks) {
    tbb::parallel_for(size_t(0), fused.size(), [&](size_t i) {
      for (const MvsView& v : views) {
        if (v.mask.empty()) continue;
        glm::dvec2 px;
        double z;
        if (!v.Project(glm::dvec3(fused.positions[i]), &px, &z)) continue;
        if (!v.InMask(int(px.x), int(px.y))) {
          keep[i] = 0;
          return;
        }
      }
    });
  }
  OrientedPoints kept;
  for (size_t i = 0; i < fused.size(); ++i) {
    if (!keep[i]) {
      ++result.carved;
      continue;
    }
    if (!o.region.Contains(glm::dvec3(fused.positions[i]))) {
      ++result.outside_region;
      continue;
    }
    kept.positions.push_back(fused.positions[i]);
    kept.normals.push_back(fused.normals[i]);
    kept.support.push_back(fused.support[i]);
  }
  if (o.min_visible_fraction <= 0) {
    result.points = std::move(kept);
    return result;
  }
  // A point that most of the views facing it see behind the fused surface (a mirrored
  // surrounding) is not on the object.
  const std::vector<PointVisibility> visibility = CountVisibleViews(
      views, kept, voxel, o.visibility_tolerance_voxels * voxel, o.max_view_angle_deg);
  for (size_t i = 0; i < kept.size(); ++i) {
    const PointVisibility& seen = visibility[i];
    if (seen.visible == 0 || seen.visible < o.min_visible_fraction * seen.facing) {
      ++result.hidden;
      continue;
    }
    result.points.positions.push_back(kept.positions[i]);
    result.points.normals.push_back(kept.normals[i]);
    result.points.support.push_back(kept.support[i]);
  }
  return result;
}

std::vector<PointVisibility> CountVisibleViews(const std::vector<MvsView>& views,
                                               const OrientedPoints& points, double voxel_size,
                                               double tolerance, double max_view_angle_deg) {
  const double cos_facing = std::cos(max_view_angle_deg * M_PI / 180);
  const double tan_facing = std::tan(max_view_angle_deg * M_PI / 180);
  const auto splat_radius = [voxel_size](const MvsView& v, double z) {
    return std::max(1, int(std::ceil(0.5 * voxel_size * v.fx / z)));
  };
  std::vector<std::atomic<int>> visible(points.size()), facing(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    visible[i].store(0, std::memory_order_relaxed);
    facing[i].store(0, std::memory_order_relaxed);
  }
  tbb::parallel_for(size_t(0), views.size(), [&](size_t r) {
    const MvsView& v = views[r];
    std::vector<float> front(size_t(v.width) * v.height, std::numeric_limits<float>::infinity());
    for (const glm::vec3& p : points.positions) {
      glm::dvec2 px;
      double z;
      if (!v.Project(glm::dvec3(p), &px, &z)) continue;
      const int radius = splat_radius(v, z);
      const int x0 = std::max(0, int(px.x) - radius),
                x1 = std::min(v.width - 1, int(px.x) + radius);
      const int y0 = std::max(0, int(px.y) - radius),
                y1 = std::min(v.height - 1, int(px.y) + radius);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          float& f = front[size_t(y) * v.width + x];
          f = std::min(f, float(z));
        }
      }
    }
    const glm::dvec3 centre = v.Center();
    for (size_t i = 0; i < points.size(); ++i) {
      const glm::dvec3 p(points.positions[i]);
      glm::dvec2 px;
      double z;
      if (!v.Project(p, &px, &z)) continue;
      if (glm::dot(glm::dvec3(points.normals[i]), glm::normalize(centre - p)) < cos_facing)
        continue;
      facing[i].fetch_add(1, std::memory_order_relaxed);
      // The splats of the point's own surface reach (radius + 1/2) pixels from its pixel's
      // centre, that many pixel footprints over the surface, and up to tan(max view angle)
      // times that nearer in depth: more than `tolerance` where a view's pixel is wider than a
      // voxel (its splats 3 pixels at least), where the surface would otherwise hide itself.
      const double own_surface = tan_facing * (splat_radius(v, z) + 0.5) * z / v.fx;
      if (z <= front[size_t(int(px.y)) * v.width + int(px.x)] + std::max(tolerance, own_surface)) {
        visible[i].fetch_add(1, std::memory_order_relaxed);
      }
    }
  });
  std::vector<PointVisibility> result(points.size());
  for (size_t i = 0; i < points.size(); ++i) result[i] = {visible[i].load(), facing[i].load()};
  return result;
}

void WritePointsPly(const std::filesystem::path& path, const OrientedPoints& points) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) Fail("{}: cannot write", tmp.string());
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
           "property float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nend_header\n";
    const uint8_t grey[3] = {128, 128, 128};
    for (size_t i = 0; i < points.size(); ++i) {
      out.write(reinterpret_cast<const char*>(&points.positions[i]), 12);
      out.write(reinterpret_cast<const char*>(&points.normals[i]), 12);
      out.write(reinterpret_cast<const char*>(grey), 3);
    }
    if (!out) Fail("{}: write failed", tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace relume
