// relume_evaluate_geometry: how far a reconstructed surface is from a reference one. Samples
// both surfaces uniformly by area and measures each sample's distance to the other surface
// (exact point-to-triangle), reporting mean / median / 95th percentile / max both ways and
// the Chamfer distance (mean of the two means), in millimetres for meshes in metres; and the
// angle between the two surfaces' normals at each sample and its closest point.
#include <iostream>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/mesh.h"
#include "relume/mesh_distance.h"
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

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path, truth_path, out_path;
  size_t samples = 200000;
  return relume::StageMain(
      "evaluate-geometry", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--mesh", mesh_path, "Reconstructed mesh (OBJ or PLY, metres)")->required();
        app.add_option("--truth", truth_path,
                       "Reference mesh, or a dataset's truth/ folder (uses its mesh.obj)")
            ->required();
        app.add_option("--out", out_path, "Write the numbers to this JSON file");
        app.add_option("--samples", samples, "Samples on each surface")->capture_default_str();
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
        if (!out_path.empty()) {
          relume::fs::path out = out_path;
          if (out.has_parent_path()) relume::fs::create_directories(out.parent_path());
          relume::WriteJsonFileAtomic(out, json);
          spdlog::info("wrote {}", out.string());
        }
      });
}
