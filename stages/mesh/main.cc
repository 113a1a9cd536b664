// relume_mesh: the object's surface with a UV atlas. Imports a mesh made elsewhere (OBJ or
// PLY, keeping its UVs). Writes WS/mesh/mesh.obj.
#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/mesh.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string workspace, import_mesh;
  bool force = false;
  return relume::StageMain("mesh", argc, argv, [&](CLI::App& app) {
    app.add_option("--workspace,-w", workspace, "Workspace folder")->required();
    app.add_option("--import-mesh", import_mesh, "Mesh made elsewhere, with UVs (OBJ or PLY)")
        ->type_name("PATH");
    app.add_flag("--force", force, "Rerun even when up to date");
  }, [&] {
    if (import_mesh.empty()) {
      relume::Fail("building the surface from the photos (CPU multi-view stereo) is not "
                   "available yet; pass --import-mesh FILE with a mesh that has UVs");
    }
    relume::StageRun run(workspace, "mesh", {{"import_mesh", true}}, {import_mesh});
    if (!force && run.UpToDate()) {
      spdlog::info("mesh is up to date; skipping (use --force to rerun)");
      return;
    }
    spdlog::info("[1/1] importing {}", import_mesh);
    relume::Mesh mesh = relume::ReadMesh(import_mesh);
    mesh.Check(import_mesh);
    if (!mesh.HasUVs()) {
      relume::Fail("{}: the mesh has no UV coordinates; relume's own atlas builder is not "
                   "available yet, so import a mesh with UVs", import_mesh);
    }
    relume::fs::create_directories(run.Output());
    relume::WriteMeshObj(run.Output() / "mesh.obj", mesh);
    run.Commit({{"faces", mesh.FaceCount()}, {"vertices", mesh.positions.size()}});
  });
}
