// relume_evaluate_geometry: how far a reconstructed surface is from a reference one. Samples
// both surfaces uniformly by area and measures each sample's distance to the other surface
// (exact point-to-triangle), reporting mean / median / 95th percentile / max both ways and
// the Chamfer distance (mean of the two means), in millimetres for meshes in metres; and the
// angle between the two surfaces' normals at each sample and its closest point. With
// --distance-ply, also the mesh coloured by each vertex's signed distance to the reference, to
// see where it is off.
#include <algorithm>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/mesh.h"
#include "relume/mesh_distance.h"
#include "relume/mesh_ply.h"
#include "relume/stage.h"

namespace {

relume::Json ToJson(const relume::DistanceStats& s) {
  return {{"mean_mm", s.mean * 1e3},
          {"median_mm", s.median * 1e3},
          {"p95_mm", s.p95 * 1e3},
          {"max_mm", s.max * 1e3},
          {"samples", s.samples}};
}

relume::Json AnglesToJson(const relume::DistanceStats& s) {
  return {{"mean", s.mean}, {"median", s.median}, {"p95", s.p95}};
}

// Signed distance (metres) from each vertex of `mesh` to `reference`: positive outside (on
// the side the reference's normal points to), negative inside.
std::vector<float> SignedVertexDistances(const relume::Mesh& mesh, const relume::Mesh& reference) {
  const relume::TriangleGrid grid(reference);
  std::vector<float> out(mesh.positions.size());
  for (size_t i = 0; i < out.size(); ++i) {
    uint32_t face = 0;
    glm::vec2 uv(0.0f);
    const float d = grid.Closest(mesh.positions[i], &face, &uv);
    const glm::vec3 n = reference.NormalAt(face, uv.x, uv.y);
    const glm::vec3 q = reference.PositionAt(face, uv.x, uv.y);
    out[i] = glm::dot(mesh.positions[i] - q, n) < 0.0f ? -d : d;
  }
  return out;
}

// Binary PLY of `mesh` with each vertex's signed distance in millimetres as `quality` (what
// MeshLab shows as a scalar field) and a colour: blue inside, white on the reference, red
// outside, saturated at `scale_mm`.
void WriteDistancePly(const std::string& path, const relume::Mesh& mesh,
                      const std::vector<float>& distance, double scale_mm) {
  std::vector<char> data;
  data.reserve(mesh.positions.size() * 19);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const float mm = distance[i] * 1e3f;
    const float t = std::clamp(float(std::abs(mm) / scale_mm), 0.0f, 1.0f);
    const auto fade = uint8_t(255.0f * (1.0f - t));
    const uint8_t rgb[3] = {mm > 0 ? uint8_t(255) : fade, fade, mm > 0 ? fade : uint8_t(255)};
    const char* p = reinterpret_cast<const char*>(&mesh.positions[i]);
    data.insert(data.end(), p, p + 12);
    const char* q = reinterpret_cast<const char*>(&mm);
    data.insert(data.end(), q, q + 4);
    data.insert(data.end(), rgb, rgb + 3);
  }
  relume::WriteTrianglePly(path, "relume signed distance, mm",
                           "property float x\nproperty float y\nproperty float z\n"
                           "property float quality\nproperty uchar red\nproperty uchar green\n"
                           "property uchar blue\n",
                           mesh.positions.size(), data, mesh.faces);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path, truth_path, out_path, distance_ply;
  size_t samples = 200000;
  double colour_scale_mm = 2.0;
  return relume::StageMain(
      "evaluate-geometry", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--mesh", mesh_path, "Reconstructed mesh (OBJ or PLY, metres)")->required();
        app.add_option("--truth", truth_path,
                       "Reference mesh, or a dataset's truth/ folder (uses its mesh.obj)")
            ->required();
        app.add_option("--out", out_path, "Write the numbers to this JSON file");
        app.add_option("--samples", samples, "Samples on each surface")->capture_default_str();
        app.add_option("--distance-ply", distance_ply,
                       "Write the mesh with each vertex's signed distance to the reference (mm, "
                       "as `quality`; positive outside) and a colour for it");
        app.add_option("--colour-scale", colour_scale_mm,
                       "Distance (mm) at which --distance-ply's colours saturate")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
      },
      [&] {
        relume::fs::path truth = truth_path;
        if (relume::fs::is_directory(truth)) truth /= "mesh.obj";
        const relume::Mesh mesh = relume::ReadMesh(mesh_path);
        mesh.Check(mesh_path);
        const relume::Mesh reference = relume::ReadMesh(truth);
        reference.Check(truth.string());
        if (samples < 100) relume::Fail("--samples {}: use at least 100", samples);
        spdlog::info("[1/1] {} samples on each surface", samples);
        const relume::ChamferResult r = relume::MeasureChamfer(mesh, reference, samples);
        const relume::Json json = {{"mesh", mesh_path},
                                   {"truth", truth.string()},
                                   {"mesh_faces", mesh.FaceCount()},
                                   {"truth_faces", reference.FaceCount()},
                                   {"chamfer_mm", r.chamfer * 1e3},
                                   {"mesh_to_truth", ToJson(r.a_to_b)},
                                   {"truth_to_mesh", ToJson(r.b_to_a)},
                                   {"normal_error_deg",
                                    {{"mesh_to_truth", AnglesToJson(r.normal_deg_a_to_b)},
                                     {"truth_to_mesh", AnglesToJson(r.normal_deg_b_to_a)}}}};
        std::cout << fmt::format(
            "chamfer {:.3f} mm\nmesh -> truth: mean {:.3f} median {:.3f} p95 {:.3f} max {:.2f} mm\n"
            "truth -> mesh: mean {:.3f} median {:.3f} p95 {:.3f} max {:.2f} mm\n"
            "normals, mesh -> truth: mean {:.2f} median {:.2f} p95 {:.2f} deg\n",
            r.chamfer * 1e3, r.a_to_b.mean * 1e3, r.a_to_b.median * 1e3, r.a_to_b.p95 * 1e3,
            r.a_to_b.max * 1e3, r.b_to_a.mean * 1e3, r.b_to_a.median * 1e3, r.b_to_a.p95 * 1e3,
            r.b_to_a.max * 1e3, r.normal_deg_a_to_b.mean, r.normal_deg_a_to_b.median,
            r.normal_deg_a_to_b.p95);
        if (!distance_ply.empty()) {
          relume::fs::path out = distance_ply;
          if (out.has_parent_path()) relume::fs::create_directories(out.parent_path());
          WriteDistancePly(distance_ply, mesh, SignedVertexDistances(mesh, reference),
                           colour_scale_mm);
          spdlog::info("wrote {}", distance_ply);
        }
        if (!out_path.empty()) {
          relume::fs::path out = out_path;
          if (out.has_parent_path()) relume::fs::create_directories(out.parent_path());
          relume::WriteJsonFileAtomic(out, json);
          spdlog::info("wrote {}", out.string());
        }
      });
}
