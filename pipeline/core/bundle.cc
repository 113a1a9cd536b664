#include "relume/bundle.h"

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"
#include "relume/mesh_alignment.h"

namespace relume {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "manifest.json";
constexpr const char* kFormat = "relume-bundle";
constexpr size_t kMaxFiles = 256;

struct MapRole {
  const char* role;
  Image MaterialMaps::*image;
  int channels;
};
constexpr MapRole kMapRoles[] = {
    {"diffuse_albedo", &MaterialMaps::diffuse_albedo, 3},
    {"specular_f0", &MaterialMaps::specular_f0, 3},
    {"ggx_alpha", &MaterialMaps::ggx_alpha, 1},
    {"normal", &MaterialMaps::normal, 3},
    {"fit_error", &MaterialMaps::fit_error, 1},
    {"confidence", &MaterialMaps::confidence, 1},
};

// Non-map files, by role.
constexpr const char* kMeshRole = "mesh";
constexpr const char* kCamerasRole = "cameras";
constexpr const char* kFlashRole = "flash_calibration";
constexpr const char* kAtlasRole = "texel_atlas";
constexpr const char* kIbrRole = "ibr_samples";

// True when any component of `relative` under `root` is a symbolic link.
bool ThroughSymlink(const fs::path& root, const std::string& relative) {
  fs::path p = root;
  for (const auto& part : fs::path(relative)) {
    p /= part;
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(p, ec))) return true;
  }
  return false;
}

}  // namespace

void WriteBundle(const fs::path& dir, const Bundle& bundle) {
  fs::create_directories(dir / "maps");
  Json files = Json::array();
  Json maps = Json::object();
  auto add = [&](const std::string& relative, const std::string& role) {
    const fs::path path = dir / relative;
    files.push_back({{"path", relative},
                     {"role", role},
                     {"bytes", fs::file_size(path)},
                     {"sha256", Sha256File(path)}});
  };
  WriteMeshObj(dir / "mesh.obj", bundle.mesh);
  add("mesh.obj", kMeshRole);
  WriteCamerasJson(dir / "cameras.json", bundle.cameras);
  add("cameras.json", kCamerasRole);
  WriteJsonFileAtomic(dir / "flash.json",
                      {{"offset_m", Vec3ToJson(bundle.flash.offset_camera)},
                       {"offset_frame", "camera (OpenCV: x right, y down, z forward)"},
                       {"intensity", bundle.flash.intensity}});
  add("flash.json", kFlashRole);
  WriteAtlas(dir / "atlas.bin", bundle.atlas);
  add("atlas.bin", kAtlasRole);
  for (const MapRole& map : kMapRoles) {
    const std::string relative = std::string("maps/") + map.role + ".exr";
    WriteImage(dir / relative, bundle.maps.*map.image, /*full_float=*/true);
    add(relative, map.role);
    maps[map.role] = relative;
  }
  WriteSampleStack(dir / "ibr_samples.bin", bundle.ibr_samples);
  add("ibr_samples.bin", kIbrRole);

  const Json manifest = {
      {"format", kFormat},
      {"schema_version", kBundleSchemaVersion},
      {"created_by", std::string("relume ") + RELUME_VERSION},
      {"units", "metres"},
      {"color_space", "linear, Rec.709/sRGB primaries; radiance in the shoot's linear pixel units"},
      {"up_axis", "Z"},
      {"atlas_resolution", bundle.atlas.resolution},
      {"photo_count", bundle.cameras.cameras.size()},
      {"maps", maps},
      {"files", files},
      {"provenance", bundle.provenance},
  };
  WriteJsonFileAtomic(dir / kManifest, manifest);
}

std::vector<std::string> ValidateBundle(const fs::path& dir) {
  std::vector<std::string> problems;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {dir.string() + ": bundle folder not found"};
  Json manifest;
  try {
    manifest = ReadJsonFile(dir / kManifest);
  } catch (const Error& e) {
    return {e.what()};
  }
  const std::string where = (dir / kManifest).string();
  // Type checks before every read: a hostile manifest must not get past as a json exception.
  if (!manifest.is_object() || !manifest.contains("format") || !manifest["format"].is_string() ||
      manifest["format"].get<std::string>() != kFormat) {
    return {where + ": not a relume bundle manifest (format must be \"relume-bundle\")"};
  }
  if (!manifest.contains("schema_version") || !manifest["schema_version"].is_number_integer()) {
    return {where + ": schema_version is missing"};
  }
  const int64_t version = manifest["schema_version"].get<int64_t>();  // int would wrap
  if (version != kBundleSchemaVersion) {
    return {fmt::format("{}: schema version {} is not supported (this relume reads {})", where,
                        version, kBundleSchemaVersion)};
  }
  if (!manifest.contains("files") || !manifest["files"].is_array()) {
    return {where + ": \"files\" must be an array"};
  }
  const Json& files = manifest["files"];
  if (files.size() > kMaxFiles) return {where + ": lists too many files"};
  std::vector<std::string> roles;
  for (const Json& entry : files) {
    if (!entry.is_object() || !entry.contains("path") || !entry["path"].is_string() ||
        !entry.contains("role") || !entry["role"].is_string() || !entry.contains("bytes") ||
        !entry["bytes"].is_number_unsigned() || !entry.contains("sha256") ||
        !entry["sha256"].is_string()) {
      problems.push_back(where + ": a file entry lacks path, role, bytes or sha256");
      continue;
    }
    const std::string relative = entry["path"].get<std::string>();
    if (!IsSafeRelativePath(relative)) {
      problems.push_back(
          fmt::format("{}: path \"{}\" leaves the bundle (absolute or \"..\")", where, relative));
      continue;
    }
    if (ThroughSymlink(dir, relative)) {
      problems.push_back(
          fmt::format("{}: \"{}\" is a symbolic link; bundles hold plain files", where, relative));
      continue;
    }
    const fs::path path = dir / relative;
    if (!fs::is_regular_file(path, ec)) {
      problems.push_back(fmt::format("{}: missing file", path.string()));
      continue;
    }
    const uint64_t bytes = fs::file_size(path, ec);
    if (bytes != entry["bytes"].get<uint64_t>()) {
      problems.push_back(fmt::format("{}: size {} does not match the manifest's {}", path.string(),
                                     bytes, entry["bytes"].get<uint64_t>()));
      continue;
    }
    if (Sha256File(path) != entry["sha256"].get<std::string>()) {
      problems.push_back(fmt::format("{}: checksum does not match the manifest", path.string()));
      continue;
    }
    roles.push_back(entry["role"].get<std::string>());
  }
  std::vector<std::string> required = {kMeshRole, kCamerasRole, kFlashRole, kAtlasRole, kIbrRole};
  for (const MapRole& map : kMapRoles) required.push_back(map.role);
  for (const std::string& role : required) {
    if (std::count(roles.begin(), roles.end(), role) != 1) {
      problems.push_back(
          fmt::format("{}: needs exactly one valid file with role \"{}\"", where, role));
    }
  }
  return problems;
}

Bundle ReadBundle(const fs::path& dir) {
  const std::vector<std::string> problems = ValidateBundle(dir);
  if (!problems.empty()) {
    std::string message = fmt::format("{}: invalid bundle: {}", dir.string(), problems.front());
    if (problems.size() > 1) message += fmt::format(" (and {} more problems)", problems.size() - 1);
    throw Error(message);
  }
  const Json manifest = ReadJsonFile(dir / kManifest);
  std::map<std::string, fs::path> by_role;
  for (const Json& entry : manifest["files"]) {
    by_role[entry["role"].get<std::string>()] = dir / entry["path"].get<std::string>();
  }
  Bundle bundle;
  bundle.mesh = ReadMesh(by_role[kMeshRole]);
  bundle.cameras = ReadCamerasJson(by_role[kCamerasRole]);
  const Json flash = ReadJsonFile(by_role[kFlashRole]);
  bundle.flash.offset_camera = RequireVec3(flash, "offset_m", by_role[kFlashRole].string());
  bundle.flash.intensity = RequireNumber(flash, "intensity", by_role[kFlashRole].string());
  bundle.atlas = ReadAtlas(by_role[kAtlasRole]);
  const int res = bundle.atlas.resolution;
  for (const MapRole& map : kMapRoles) {
    Image image = ReadImage(by_role[map.role], /*assume_linear=*/true);
    if (image.width != res || image.height != res || image.channels < map.channels) {
      Fail("{}: is {}x{}x{}, expected {}x{}x{}", by_role[map.role].string(), image.width,
           image.height, image.channels, res, res, map.channels);
    }
    bundle.maps.*map.image = std::move(image);
  }
  bundle.ibr_samples = ReadSampleStack(by_role[kIbrRole], bundle.atlas.Count(),
                                       uint32_t(bundle.cameras.cameras.size()));
  bundle.provenance = manifest.value("provenance", Json::object());
  return bundle;
}

void TransformBundle(Bundle* bundle, const Similarity& s) {
  bundle->mesh = TransformMesh(bundle->mesh, s);
  for (glm::vec3& p : bundle->atlas.positions) p = glm::vec3(s.Apply(glm::dvec3(p)));
  for (glm::vec3& n : bundle->atlas.normals) n = glm::vec3(s.rotation * glm::dvec3(n));
  Image& normals = bundle->maps.normal;  // world-space: turned like the mesh's
  if (normals.channels >= 3) {
    for (int y = 0; y < normals.height; ++y) {
      for (int x = 0; x < normals.width; ++x) {
        normals.SetRgb(x, y, glm::vec3(s.rotation * glm::dvec3(normals.Rgb(x, y))));
      }
    }
  }
  bundle->cameras = TransformCameras(bundle->cameras, s);
  bundle->flash.offset_camera *= s.scale;
}

void KeepPhotoSubset(Bundle* bundle, size_t count) {
  std::vector<Camera>& cameras = bundle->cameras.cameras;
  const size_t total = cameras.size();
  if (count == 0) Fail("a photo subset needs at least one photo");
  if (count >= total) return;
  std::vector<int64_t> renumbered(total, -1);
  for (size_t k = 0; k < count; ++k) {
    const size_t photo = k * total / count;  // strictly increasing, as count < total
    renumbered[photo] = int64_t(k);
    cameras[k] = cameras[photo];
  }
  cameras.resize(count);
  // Compacted in place: the write position never passes the read position.
  SampleStack& samples = bundle->ibr_samples;
  size_t kept = 0;
  for (size_t t = 0; t < samples.TexelCount(); ++t) {
    const uint64_t begin = samples.offsets[t], end = samples.offsets[t + 1];
    samples.offsets[t] = kept;
    for (uint64_t i = begin; i < end; ++i) {
      const int64_t photo = renumbered[samples.obs[i].photo];
      if (photo < 0) continue;
      samples.obs[kept] = samples.obs[i];
      samples.obs[kept++].photo = uint32_t(photo);
    }
  }
  if (!samples.offsets.empty()) samples.offsets.back() = kept;
  samples.obs.resize(kept);
  samples.obs.shrink_to_fit();
}

}  // namespace relume
