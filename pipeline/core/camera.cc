#include "relume/camera.h"

#include <algorithm>
#include <cmath>

#include "relume/colmap_model.h"
#include "relume/error.h"
#include "relume/json_io.h"
#include "relume/metashape.h"

namespace relume {

bool Intrinsics::HasDistortion() const {
  return k1 != 0 || k2 != 0 || k3 != 0 || p1 != 0 || p2 != 0;
}

namespace {

// Brown–Conrady distortion of normalised coordinates u (OpenCV's model); with `jacobian`, also
// its derivatives: (dx/dx, dx/dy = dy/dx, dy/dy).
glm::dvec2 BrownDistort(const Intrinsics& k, glm::dvec2 u, glm::dvec3* jacobian) {
  const double x = u.x, y = u.y, r2 = x * x + y * y;
  const double radial = 1 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
  if (jacobian) {
    const double radial_dr2 = k.k1 + r2 * (2 * k.k2 + r2 * 3 * k.k3);
    *jacobian = {radial + 2 * x * x * radial_dr2 + 2 * k.p1 * y + 6 * k.p2 * x,
                 2 * x * y * radial_dr2 + 2 * k.p1 * x + 2 * k.p2 * y,
                 radial + 2 * y * y * radial_dr2 + 6 * k.p1 * y + 2 * k.p2 * x};
  }
  return {x * radial + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x),
          y * radial + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y};
}

}  // namespace

glm::dvec2 Intrinsics::Distort(glm::dvec2 u) const { return BrownDistort(*this, u, nullptr); }

glm::dvec2 Intrinsics::Undistort(glm::dvec2 d) const {
  if (!HasDistortion()) return d;
  // Newton's method on Distort(u) = d with the analytic Jacobian; converges in a few steps for
  // photographic lenses (as COLMAP's iterative undistortion does). Every camera ray of a render
  // from a photo's pose comes through here.
  glm::dvec2 u = d;
  for (int iter = 0; iter < 20; ++iter) {
    glm::dvec3 j;  // dx/dx, dx/dy = dy/dx, dy/dy
    const glm::dvec2 f = BrownDistort(*this, u, &j) - d;
    if (std::abs(f.x) + std::abs(f.y) < 1e-12) break;
    const double det = j.x * j.z - j.y * j.y;
    if (std::abs(det) < 1e-15) break;
    u -= glm::dvec2((j.z * f.x - j.y * f.y) / det, (j.x * f.y - j.y * f.x) / det);
  }
  return u;
}

Intrinsics Intrinsics::Rescaled(int new_width, int new_height) const {
  Intrinsics out = *this;
  const double sx = double(new_width) / width, sy = double(new_height) / height;
  out.width = new_width;
  out.height = new_height;
  out.fx *= sx;
  out.cx *= sx;
  out.fy *= sy;
  out.cy *= sy;
  return out;
}

void Intrinsics::Check(const std::string& what) const {
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
    Fail("{}: image size {}x{} is not valid", what, width, height);
  }
  for (double v : {fx, fy, cx, cy, k1, k2, k3, p1, p2}) {
    if (!std::isfinite(v)) Fail("{}: intrinsics hold a non-finite value", what);
  }
  if (fx <= 0 || fy <= 0) Fail("{}: focal length must be positive", what);
}

glm::dvec3 Camera::Center() const { return -glm::transpose(R) * t; }

glm::dvec3 Camera::Forward() const { return glm::transpose(R) * glm::dvec3(0, 0, 1); }

bool Camera::Project(const glm::dvec3& world, glm::dvec2* pixel, double* depth) const {
  const glm::dvec3 c = ToCamera(world);
  if (depth) *depth = c.z;
  if (c.z <= 1e-9) return false;
  const glm::dvec2 d = intrinsics.Distort({c.x / c.z, c.y / c.z});
  *pixel = {intrinsics.fx * d.x + intrinsics.cx, intrinsics.fy * d.y + intrinsics.cy};
  return pixel->x >= 0 && pixel->y >= 0 && pixel->x < intrinsics.width &&
         pixel->y < intrinsics.height;
}

glm::dvec3 Camera::PixelRay(glm::dvec2 pixel) const {
  const glm::dvec2 d{(pixel.x - intrinsics.cx) / intrinsics.fx,
                     (pixel.y - intrinsics.cy) / intrinsics.fy};
  const glm::dvec2 u = intrinsics.Undistort(d);
  return glm::normalize(glm::transpose(R) * glm::dvec3(u.x, u.y, 1.0));
}

glm::dvec3 Camera::FlashPosition(const glm::dvec3& offset_camera) const {
  return Center() + glm::transpose(R) * offset_camera;
}

const Camera* CameraSet::Find(const std::string& image_name) const {
  for (const Camera& camera : cameras) {
    if (camera.image_name == image_name) return &camera;
  }
  return nullptr;
}

const Camera* CameraSet::FindPhoto(const std::string& image_name) const {
  if (const Camera* exact = Find(image_name)) return exact;
  // Equal without extensions; a name without a folder ("b", a Metashape label) matches by its
  // file name ("lens2/b.jpg").
  const std::filesystem::path wanted(image_name);
  const auto same_photo = [&](const std::filesystem::path& name) {
    if (!name.has_parent_path() || !wanted.has_parent_path()) return name.stem() == wanted.stem();
    return std::filesystem::path(name).replace_extension() ==
           std::filesystem::path(wanted).replace_extension();
  };
  const Camera* found = nullptr;
  for (const Camera& camera : cameras) {
    if (!same_photo(camera.image_name)) continue;
    if (found != nullptr) return nullptr;  // "a.jpg" and "a.png", or two folders: ambiguous
    found = &camera;
  }
  return found;
}

namespace {

void CheckRotation(const glm::dmat3& R, const std::string& where) {
  const glm::dmat3 should_be_identity = glm::transpose(R) * R;
  double error = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) error += std::abs(should_be_identity[i][j] - (i == j ? 1 : 0));
  }
  if (error > 1e-3 || glm::determinant(R) < 0) Fail("{}: R is not a rotation matrix", where);
}

// An image side as an int: converting an out-of-range double (1e300) to int is undefined.
int RequireSide(const Json& json, const char* key, const std::string& where) {
  const double side = RequireNumber(json, key, where);
  if (!(side >= 1 && side <= 1e6) || side != std::floor(side)) {
    Fail("{}: \"{}\" must be a whole number of pixels in [1, 1000000], not {}", where, key, side);
  }
  return int(side);
}

Intrinsics IntrinsicsFromK(const Json& json, const std::string& where) {
  Intrinsics intr;
  const glm::dmat3 K = RequireMat3(json, "K", where);
  intr.width = RequireSide(json, "width", where);
  intr.height = RequireSide(json, "height", where);
  intr.fx = K[0][0];
  intr.fy = K[1][1];
  intr.cx = K[2][0];
  intr.cy = K[2][1];
  intr.Check(where);
  return intr;
}

Camera PoseFromJson(const Json& entry, const std::string& where) {
  Camera camera;
  camera.R = RequireMat3(entry, "R", where);
  camera.t = RequireVec3(entry, "t", where);
  CheckRotation(camera.R, where);
  return camera;
}

}  // namespace

CameraSet ReadCamerasJson(const std::filesystem::path& path) {
  const Json json = ReadJsonFile(path);
  const std::string file = path.string();
  if (!json.is_object()) Fail("{}: expected a JSON object", file);
  CameraSet set;
  if (json.contains("cameras")) {  // relume's own format: intrinsics per camera
    const Json& list = json["cameras"];
    if (!list.is_array()) Fail("{}: \"cameras\" must be an array", file);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string where = fmt::format("{} (camera {})", file, i);
      Camera camera = PoseFromJson(list[i], where);
      camera.image_name = RequireString(list[i], "image_name", where);
      Intrinsics& intr = camera.intrinsics;
      intr.width = RequireSide(list[i], "width", where);
      intr.height = RequireSide(list[i], "height", where);
      intr.fx = RequireNumber(list[i], "fx", where);
      intr.fy = RequireNumber(list[i], "fy", where);
      intr.cx = RequireNumber(list[i], "cx", where);
      intr.cy = RequireNumber(list[i], "cy", where);
      for (auto [key, value] : {std::pair{"k1", &intr.k1},
                                {"k2", &intr.k2},
                                {"k3", &intr.k3},
                                {"p1", &intr.p1},
                                {"p2", &intr.p2}}) {
        if (list[i].contains(key)) *value = RequireNumber(list[i], key, where);
      }
      intr.Check(where);
      set.cameras.push_back(camera);
    }
  } else {  // the datasets' truth/cameras.json ("images") or truth/eval/cameras.json ("views")
    const Intrinsics intr = IntrinsicsFromK(json, file);
    const char* list_key = json.contains("images") ? "images" : "views";
    const Json& list = RequireField(json, list_key, file);
    if (!list.is_array()) Fail("{}: \"{}\" must be an array", file, list_key);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string where = fmt::format("{} ({} {})", file, list_key, i);
      Camera camera = PoseFromJson(list[i], where);
      camera.image_name = RequireString(list[i], "name", where);
      camera.intrinsics = intr;
      set.cameras.push_back(camera);
    }
  }
  if (set.cameras.empty()) Fail("{}: holds no cameras", file);
  return set;
}

void WriteCamerasJson(const std::filesystem::path& path, const CameraSet& set) {
  Json list = Json::array();
  for (const Camera& c : set.cameras) {
    const Intrinsics& in = c.intrinsics;
    list.push_back({{"image_name", c.image_name},
                    {"width", in.width},
                    {"height", in.height},
                    {"fx", in.fx},
                    {"fy", in.fy},
                    {"cx", in.cx},
                    {"cy", in.cy},
                    {"k1", in.k1},
                    {"k2", in.k2},
                    {"k3", in.k3},
                    {"p1", in.p1},
                    {"p2", in.p2},
                    {"R", Mat3ToJson(c.R)},
                    {"t", Vec3ToJson(c.t)}});
  }
  Json json = {{"format", "relume-cameras"},
               {"version", 1},
               {"convention", "x_cam = R x_world + t (OpenCV axes); pixel (0,0) covers [0,1)^2"},
               {"cameras", list}};
  WriteJsonFileAtomic(path, json);
}

CameraSet ReadCameras(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    Fail("{}: camera file or folder not found", path.string());
  if (std::filesystem::is_directory(path, ec)) return ReadColmapModel(path).cameras;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".xml") return ReadMetashapeXml(path);
  if (ext == ".json") return ReadCamerasJson(path);
  Fail("{}: unknown camera format (expected .json, .xml or a COLMAP model folder)", path.string());
}

Camera LookAt(const glm::dvec3& center, const glm::dvec3& target, const glm::dvec3& up,
              const Intrinsics& intrinsics) {
  const glm::dvec3 forward = glm::normalize(target - center);
  glm::dvec3 right = glm::cross(forward, up);
  if (glm::length(right) < 1e-9) right = glm::cross(forward, glm::dvec3(1, 0, 0));
  if (glm::length(right) < 1e-9) right = glm::cross(forward, glm::dvec3(0, 1, 0));
  right = glm::normalize(right);
  const glm::dvec3 down = glm::cross(forward, right);  // rows right, down, forward: det +1
  Camera camera;
  camera.intrinsics = intrinsics;
  for (int i = 0; i < 3; ++i) {
    camera.R[i][0] = right[i];
    camera.R[i][1] = down[i];
    camera.R[i][2] = forward[i];
  }
  camera.t = -camera.R * center;
  return camera;
}

}  // namespace relume
