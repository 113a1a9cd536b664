// relume_export: a bundle's fitted model as glTF 2.0 binary (.glb) and/or OBJ + MTL + PNG maps
// (`relume export BUNDLE --gltf OUT.glb [--obj OUT.obj]`).
#include <spdlog/spdlog.h>

#include "relume/bundle.h"
#include "relume/error.h"
#include "relume/gltf_export.h"
#include "relume/stage.h"

int main(int argc, char** argv) {
  std::string bundle_dir, gltf_out, obj_out;
  return relume::StageMain("export", argc, argv, [&](CLI::App& app) {
    app.add_option("bundle", bundle_dir, "Bundle folder")->required();
    app.add_option("--gltf", gltf_out, "Output glTF 2.0 binary (.glb)");
    app.add_option("--obj", obj_out, "Output OBJ (+ .mtl and PNG maps beside it)");
  }, [&] {
    if (gltf_out.empty() && obj_out.empty()) relume::Fail("give --gltf OUT.glb and/or --obj OUT.obj");
    const relume::Bundle bundle = relume::ReadBundle(bundle_dir);  // refuses invalid bundles
    auto prepare = [](const std::string& out) {
      const relume::fs::path parent = relume::fs::absolute(out).parent_path();
      std::error_code ec;
      relume::fs::create_directories(parent, ec);
      if (!relume::fs::is_directory(parent)) {
        relume::Fail("{}: cannot create the output folder {}", out, parent.string());
      }
    };
    if (!gltf_out.empty()) {
      prepare(gltf_out);
      try {
        relume::WriteGlb(gltf_out, bundle);
      } catch (const relume::Error& e) {
        relume::Fail("{}: {}", gltf_out, e.what());
      }
    }
    if (!obj_out.empty()) {
      prepare(obj_out);
      try {
        relume::WriteObjExport(obj_out, bundle);
      } catch (const relume::Error& e) {
        relume::Fail("{}: {}", obj_out, e.what());
      }
    }
  });
}
