// COLMAP sparse models, text and binary. The binary layout follows COLMAP's
// src/base/reconstruction.cc (Read*Binary): little-endian, no header, no padding. Every read is
// bounds-checked and every count is capped by the bytes left, so a hostile or truncated file
// ends in a relume::Error that names the file, never in a crash or a huge allocation.
#include "relume/colmap_model.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {
namespace {

static_assert(std::endian::native == std::endian::little,
              "COLMAP binary models are little-endian; add byte swapping for this host");

// Camera models as numbered in COLMAP's src/base/camera_models.h.
struct CameraModelInfo {
  int id;
  const char* name;
  int num_params;
  bool supported;
};
constexpr CameraModelInfo kCameraModels[] = {
    {0, "SIMPLE_PINHOLE", 3, true},
    {1, "PINHOLE", 4, true},
    {2, "SIMPLE_RADIAL", 4, true},
    {3, "RADIAL", 5, true},
    {4, "OPENCV", 8, true},
    {5, "OPENCV_FISHEYE", 8, false},
    {6, "FULL_OPENCV", 12, true},
    {7, "FOV", 5, false},
    {8, "SIMPLE_RADIAL_FISHEYE", 4, false},
    {9, "RADIAL_FISHEYE", 5, false},
    {10, "THIN_PRISM_FISHEYE", 12, false},
};

const CameraModelInfo* FindModel(int id) {
  for (const auto& m : kCameraModels) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

const CameraModelInfo* FindModel(std::string_view name) {
  for (const auto& m : kCameraModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

// `where` is "file" or "file:line" for messages.
Intrinsics MakeIntrinsics(const CameraModelInfo& model, uint64_t width, uint64_t height,
                          const std::vector<double>& p, const std::string& where) {
  if (!model.supported) {
    Fail(
        "{}: camera model {} is not supported (use SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
        "RADIAL, OPENCV or FULL_OPENCV)",
        where, model.name);
  }
  if (static_cast<int>(p.size()) != model.num_params) {
    Fail("{}: camera model {} needs {} parameters, got {}", where, model.name, model.num_params,
         p.size());
  }
  for (double v : p) {
    if (!std::isfinite(v)) Fail("{}: non-finite camera parameter", where);
  }
  constexpr uint64_t kMaxSide = 1 << 20;
  if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide) {
    Fail("{}: implausible image size {}x{}", where, width, height);
  }
  Intrinsics in;
  in.width = static_cast<int>(width);
  in.height = static_cast<int>(height);
  switch (model.id) {
    case 0:  // f, cx, cy
    case 2:  // f, cx, cy, k
    case 3:  // f, cx, cy, k1, k2
      in.fx = in.fy = p[0];
      in.cx = p[1];
      in.cy = p[2];
      if (model.id >= 2) in.k1 = p[3];
      if (model.id == 3) in.k2 = p[4];
      break;
    case 1:  // fx, fy, cx, cy
    case 4:  // fx, fy, cx, cy, k1, k2, p1, p2
    case 6:  // ... + k3, k4, k5, k6 (rational: k4..k6 divide, so they must vanish)
      in.fx = p[0];
      in.fy = p[1];
      in.cx = p[2];
      in.cy = p[3];
      if (model.id >= 4) {
        in.k1 = p[4];
        in.k2 = p[5];
        in.p1 = p[6];
        in.p2 = p[7];
      }
      if (model.id == 6) {
        in.k3 = p[8];
        if (p[9] != 0 || p[10] != 0 || p[11] != 0) {
          Fail("{}: FULL_OPENCV with rational coefficients k4..k6 ({}, {}, {}) is not supported",
               where, p[9], p[10], p[11]);
        }
      }
      break;
    default:
      Fail("{}: unhandled camera model {}", where, model.name);
  }
  in.Check(where);
  return in;
}

glm::dmat3 QuaternionToRotation(glm::dvec4 q, const std::string& where) {
  const double n = std::sqrt(glm::dot(q, q));
  if (!std::isfinite(n) || n < 1e-12) Fail("{}: invalid quaternion", where);
  const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  glm::dmat3 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[j][i] = r[i][j];
  }
  return m;
}

// (w, x, y, z) with w >= 0, as COLMAP writes them.
glm::dvec4 RotationToQuaternion(const glm::dmat3& m) {
  auto r = [&](int i, int j) { return m[j][i]; };
  const double trace = r(0, 0) + r(1, 1) + r(2, 2);
  glm::dvec4 q;  // (w, x, y, z) in components 0..3
  if (trace > 0) {
    const double s = 2 * std::sqrt(1 + trace);
    q = {s / 4, (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s};
  } else if (r(0, 0) > r(1, 1) && r(0, 0) > r(2, 2)) {
    const double s = 2 * std::sqrt(1 + r(0, 0) - r(1, 1) - r(2, 2));
    q = {(r(2, 1) - r(1, 2)) / s, s / 4, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s};
  } else if (r(1, 1) > r(2, 2)) {
    const double s = 2 * std::sqrt(1 + r(1, 1) - r(0, 0) - r(2, 2));
    q = {(r(0, 2) - r(2, 0)) / s, (r(0, 1) + r(1, 0)) / s, s / 4, (r(1, 2) + r(2, 1)) / s};
  } else {
    const double s = 2 * std::sqrt(1 + r(2, 2) - r(0, 0) - r(1, 1));
    q = {(r(1, 0) - r(0, 1)) / s, (r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, s / 4};
  }
  q /= std::sqrt(glm::dot(q, q));
  return q[0] < 0 ? -q : q;
}

// What both formats yield before assembly.
struct RawCamera {
  uint32_t id;
  Intrinsics intrinsics;
};
struct RawImage {
  uint32_t id;
  glm::dvec4 qvec;  // w, x, y, z
  glm::dvec3 tvec;
  uint32_t camera_id;
  std::string name;
  std::string where;
};

// ---------------------------------------------------------------------------------------------
// Text format.

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

template <typename T>
T ParseNumber(std::string_view token, const std::string& where, const char* what) {
  T value{};
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end) Fail("{}: bad {} '{}'", where, what, token);
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) Fail("{}: non-finite {} '{}'", where, what, token);
  }
  return value;
}

// Calls `fn(line, where)` for every line, numbered from 1; `where` is "file:line".
template <typename Fn>
void ForEachLine(const fs::path& path, const std::string& text, Fn&& fn) {
  size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    fn(std::string_view(text).substr(start, end - start),
       fmt::format("{}:{}", path.string(), number));
    start = end + 1;
  }
}

bool IsSkippable(std::string_view line) {
  line = Trim(line);
  return line.empty() || line.front() == '#';
}

std::vector<RawCamera> ReadCamerasText(const fs::path& path) {
  std::vector<RawCamera> cameras;
  ForEachLine(path, ReadTextFile(path), [&](std::string_view line, const std::string& where) {
    if (IsSkippable(line)) return;
    const auto tok = SplitWhitespace(line);
    if (tok.size() < 4) Fail("{}: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]", where);
    const CameraModelInfo* model = FindModel(tok[1]);
    if (model == nullptr) Fail("{}: unknown camera model '{}'", where, tok[1]);
    std::vector<double> params;
    for (size_t i = 4; i < tok.size(); ++i) {
      params.push_back(ParseNumber<double>(tok[i], where, "camera parameter"));
    }
    cameras.push_back(
        {ParseNumber<uint32_t>(tok[0], where, "camera id"),
         MakeIntrinsics(*model, ParseNumber<uint64_t>(tok[2], where, "width"),
                        ParseNumber<uint64_t>(tok[3], where, "height"), params, where)});
  });
  return cameras;
}

// Two lines per image; the second (POINTS2D) may be empty and is not needed here.
std::vector<RawImage> ReadImagesText(const fs::path& path) {
  std::vector<RawImage> images;
  bool expect_points = false;
  ForEachLine(path, ReadTextFile(path), [&](std::string_view line, const std::string& where) {
    if (expect_points) {
      expect_points = false;
      return;
    }
    if (IsSkippable(line)) return;
    const auto tok = SplitWhitespace(line);
    if (tok.size() < 10) {
      Fail("{}: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got {} fields", where,
           tok.size());
    }
    RawImage image;
    image.id = ParseNumber<uint32_t>(tok[0], where, "image id");
    for (int i = 0; i < 4; ++i) image.qvec[i] = ParseNumber<double>(tok[1 + i], where, "qvec");
    for (int i = 0; i < 3; ++i) image.tvec[i] = ParseNumber<double>(tok[5 + i], where, "tvec");
    image.camera_id = ParseNumber<uint32_t>(tok[8], where, "camera id");
    // The rest of the line, so that a name with spaces survives.
    image.name = std::string(Trim(line.substr(tok[9].data() - line.data())));
    image.where = where;
    images.push_back(std::move(image));
    expect_points = true;
  });
  return images;
}

std::vector<SparsePoint> ReadPointsText(const fs::path& path) {
  std::vector<SparsePoint> points;
  ForEachLine(path, ReadTextFile(path), [&](std::string_view line, const std::string& where) {
    if (IsSkippable(line)) return;
    const auto tok = SplitWhitespace(line);
    if (tok.size() < 8 || (tok.size() - 8) % 2 != 0) {
      Fail("{}: expected POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs", where);
    }
    ParseNumber<uint64_t>(tok[0], where, "point id");
    SparsePoint p;
    for (int i = 0; i < 3; ++i) p.position[i] = ParseNumber<double>(tok[1 + i], where, "xyz");
    for (int i = 0; i < 3; ++i) {
      const int c = ParseNumber<int>(tok[4 + i], where, "colour");
      if (c < 0 || c > 255) Fail("{}: colour {} outside 0..255", where, c);
      p.color[i] = c;
    }
    p.error = ParseNumber<double>(tok[7], where, "error");
    p.track_length = static_cast<int>((tok.size() - 8) / 2);
    for (size_t k = 8; k < tok.size(); k += 2) {
      p.track_images.push_back(ParseNumber<uint32_t>(tok[k], where, "track image id"));
    }
    points.push_back(std::move(p));
  });
  return points;
}

// ---------------------------------------------------------------------------------------------
// Binary format.

class ByteReader {
 public:
  explicit ByteReader(const fs::path& path) : path_(path.string()), data_(ReadBinaryFile(path)) {}

  size_t Remaining() const { return data_.size() - pos_; }

  template <typename T>
  T Read(const char* what) {
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  double ReadDouble(const char* what) {
    const double v = Read<double>(what);
    if (!std::isfinite(v)) Fail("{}: non-finite {} at byte {}", path_, what, pos_ - 8);
    return v;
  }

  void Skip(uint64_t bytes, const char* what) {
    Need(bytes, what);
    pos_ += bytes;
  }

  std::string ReadCString(const char* what) {
    const auto* begin = data_.data() + pos_;
    const auto* nul = static_cast<const uint8_t*>(std::memchr(begin, 0, Remaining()));
    if (nul == nullptr) Fail("{}: truncated: {} has no terminating NUL", path_, what);
    std::string s(reinterpret_cast<const char*>(begin), nul - begin);
    pos_ += s.size() + 1;
    return s;
  }

  // A record count, refused when `count` records of at least `min_record_bytes` cannot fit.
  uint64_t ReadCount(const char* what, uint64_t min_record_bytes) {
    const uint64_t n = Read<uint64_t>(what);
    if (n > Remaining() / min_record_bytes) {
      Fail(
          "{}: corrupt or truncated: {} {} claimed at byte {}, but only {} bytes remain ({} each "
          "at least)",
          path_, n, what, pos_ - 8, Remaining(), min_record_bytes);
    }
    return n;
  }

  void ExpectEnd() const {
    if (Remaining() != 0) {
      Fail("{}: {} unexpected bytes after the last record (not a COLMAP model?)", path_,
           Remaining());
    }
  }

  const std::string& path() const { return path_; }
  size_t pos() const { return pos_; }

 private:
  void Need(uint64_t bytes, const char* what) const {
    if (bytes > Remaining()) {
      Fail("{}: truncated at byte {} while reading {} ({} bytes needed, {} left)", path_, pos_,
           what, bytes, Remaining());
    }
  }

  std::string path_;
  std::vector<uint8_t> data_;
  size_t pos_ = 0;
};

std::vector<RawCamera> ReadCamerasBinary(const fs::path& path) {
  ByteReader in(path);
  const uint64_t n = in.ReadCount("cameras", 24);
  std::vector<RawCamera> cameras;
  for (uint64_t i = 0; i < n; ++i) {
    const std::string where = fmt::format("{} (camera {} at byte {})", in.path(), i, in.pos());
    const auto id = in.Read<uint32_t>("camera_id");
    const auto model_id = in.Read<int32_t>("model_id");
    const auto width = in.Read<uint64_t>("width");
    const auto height = in.Read<uint64_t>("height");
    const CameraModelInfo* model = FindModel(model_id);
    if (model == nullptr) Fail("{}: unknown camera model id {}", where, model_id);
    std::vector<double> params(model->num_params);
    for (double& p : params) p = in.ReadDouble("camera params");
    cameras.push_back({id, MakeIntrinsics(*model, width, height, params, where)});
  }
  in.ExpectEnd();
  return cameras;
}

std::vector<RawImage> ReadImagesBinary(const fs::path& path) {
  ByteReader in(path);
  // id, qvec, tvec, camera_id, at least a NUL, num_points2D.
  const uint64_t n = in.ReadCount("images", 4 + 32 + 24 + 4 + 1 + 8);
  std::vector<RawImage> images;
  for (uint64_t i = 0; i < n; ++i) {
    RawImage image;
    image.where = fmt::format("{} (image {} at byte {})", in.path(), i, in.pos());
    image.id = in.Read<uint32_t>("image_id");
    for (int k = 0; k < 4; ++k) image.qvec[k] = in.ReadDouble("qvec");
    for (int k = 0; k < 3; ++k) image.tvec[k] = in.ReadDouble("tvec");
    image.camera_id = in.Read<uint32_t>("camera_id");
    image.name = in.ReadCString("image name");
    const uint64_t num_points2d = in.ReadCount("points2D", 24);  // x, y, point3D_id
    in.Skip(num_points2d * 24, "points2D");
    images.push_back(std::move(image));
  }
  in.ExpectEnd();
  return images;
}

std::vector<SparsePoint> ReadPointsBinary(const fs::path& path) {
  ByteReader in(path);
  // id, xyz, rgb, error, track_length.
  const uint64_t n = in.ReadCount("points3D", 8 + 24 + 3 + 8 + 8);
  std::vector<SparsePoint> points;
  points.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    SparsePoint p;
    in.Read<uint64_t>("point3D_id");
    for (int k = 0; k < 3; ++k) p.position[k] = in.ReadDouble("xyz");
    for (int k = 0; k < 3; ++k) p.color[k] = in.Read<uint8_t>("rgb");
    p.error = in.ReadDouble("error");
    const uint64_t track = in.ReadCount("track elements", 8);  // image_id, point2D_idx
    p.track_length = static_cast<int>(std::min<uint64_t>(track, INT32_MAX));
    p.track_images.reserve(track);
    for (uint64_t k = 0; k < track; ++k) {
      p.track_images.push_back(in.Read<uint32_t>("track image_id"));
      in.Read<uint32_t>("track point2D_idx");
    }
    points.push_back(std::move(p));
  }
  in.ExpectEnd();
  return points;
}

ColmapModel Assemble(const fs::path& folder, const std::vector<RawCamera>& raw_cameras,
                     const std::vector<RawImage>& raw_images, std::vector<SparsePoint> points) {
  std::map<uint32_t, const Intrinsics*> cameras;
  for (const auto& c : raw_cameras) {
    if (!cameras.emplace(c.id, &c.intrinsics).second) {
      Fail("{}: camera id {} appears twice", folder.string(), c.id);
    }
  }
  std::set<uint32_t> image_ids;
  std::set<std::string> names;
  ColmapModel model;
  for (const auto& im : raw_images) {
    if (!image_ids.insert(im.id).second) Fail("{}: image id {} appears twice", im.where, im.id);
    if (im.name.empty()) Fail("{}: empty image name", im.where);
    if (!names.insert(im.name).second) Fail("{}: image '{}' appears twice", im.where, im.name);
    const auto it = cameras.find(im.camera_id);
    if (it == cameras.end()) {
      Fail("{}: image '{}' refers to camera {}, which is not in the model", im.where, im.name,
           im.camera_id);
    }
    Camera cam;
    cam.image_name = im.name;
    cam.intrinsics = *it->second;
    cam.R = QuaternionToRotation(im.qvec, im.where);
    cam.t = im.tvec;
    model.cameras.cameras.push_back(std::move(cam));
  }
  // File order is unordered_map order in COLMAP's writer; names are the stable key.
  std::vector<size_t> order(raw_images.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return model.cameras.cameras[a].image_name < model.cameras.cameras[b].image_name;
  });
  CameraSet sorted;
  for (size_t i : order) {
    sorted.cameras.push_back(std::move(model.cameras.cameras[i]));
    model.image_ids.push_back(raw_images[i].id);
  }
  model.cameras = std::move(sorted);
  model.points = std::move(points);
  return model;
}

bool SameIntrinsics(const Intrinsics& a, const Intrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 && a.k3 == b.k3 &&
         a.p1 == b.p1 && a.p2 == b.p2;
}

}  // namespace

ColmapModel ReadColmapModel(const fs::path& folder) {
  if (!fs::is_directory(folder))
    Fail("{}: not a folder (expected a COLMAP model)", folder.string());
  auto has = [&](const char* name) { return fs::is_regular_file(folder / name); };
  if (has("cameras.txt") && has("images.txt")) {
    const auto cameras = ReadCamerasText(folder / "cameras.txt");
    const auto images = ReadImagesText(folder / "images.txt");
    auto points =
        has("points3D.txt") ? ReadPointsText(folder / "points3D.txt") : std::vector<SparsePoint>{};
    return Assemble(folder, cameras, images, std::move(points));
  }
  if (has("cameras.bin") && has("images.bin")) {
    const auto cameras = ReadCamerasBinary(folder / "cameras.bin");
    const auto images = ReadImagesBinary(folder / "images.bin");
    auto points = has("points3D.bin") ? ReadPointsBinary(folder / "points3D.bin")
                                      : std::vector<SparsePoint>{};
    return Assemble(folder, cameras, images, std::move(points));
  }
  Fail("{}: no COLMAP model here (need cameras.txt + images.txt or cameras.bin + images.bin{})",
       folder.string(), fs::is_directory(folder / "0") ? "; try the sub-model folder 0/" : "");
}

void WriteColmapTextModel(const fs::path& folder, const ColmapModel& model) {
  std::vector<const Intrinsics*> distinct;
  std::string images =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (size_t i = 0; i < model.cameras.cameras.size(); ++i) {
    const Camera& cam = model.cameras.cameras[i];
    // COLMAP splits image lines at spaces, so such a name would not read back there.
    if (cam.image_name.empty() ||
        std::any_of(cam.image_name.begin(), cam.image_name.end(),
                    [](char c) { return std::isspace(static_cast<unsigned char>(c)); })) {
      Fail("{}: image name '{}' cannot be written to COLMAP's text format (empty or has spaces)",
           folder.string(), cam.image_name);
    }
    size_t camera_index = 0;
    while (camera_index < distinct.size() &&
           !SameIntrinsics(*distinct[camera_index], cam.intrinsics)) {
      ++camera_index;
    }
    if (camera_index == distinct.size()) distinct.push_back(&cam.intrinsics);
    const glm::dvec4 q = RotationToQuaternion(cam.R);
    images += fmt::format("{} {} {} {} {} {} {} {} {} {}\n\n", i + 1, q[0], q[1], q[2], q[3],
                          cam.t.x, cam.t.y, cam.t.z, camera_index + 1, cam.image_name);
  }

  std::string cameras =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  for (size_t i = 0; i < distinct.size(); ++i) {
    const Intrinsics& in = *distinct[i];
    cameras += fmt::format("{} {} {} {} {} {} {} {} {} {} {} {}", i + 1,
                           in.k3 == 0 ? "OPENCV" : "FULL_OPENCV", in.width, in.height, in.fx, in.fy,
                           in.cx, in.cy, in.k1, in.k2, in.p1, in.p2);
    // OPENCV has no k3; FULL_OPENCV keeps it (its rational k4..k6 stay zero).
    cameras += in.k3 == 0 ? "\n" : fmt::format(" {} 0 0 0\n", in.k3);
  }

  std::string points =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  for (size_t i = 0; i < model.points.size(); ++i) {
    const SparsePoint& p = model.points[i];
    auto channel = [](double c) { return static_cast<int>(std::clamp(std::round(c), 0.0, 255.0)); };
    points +=
        fmt::format("{} {} {} {} {} {} {} {}\n", i + 1, p.position.x, p.position.y, p.position.z,
                    channel(p.color.x), channel(p.color.y), channel(p.color.z), p.error);
  }

  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) Fail("{}: cannot create folder: {}", folder.string(), ec.message());
  WriteTextFileAtomic(folder / "cameras.txt", cameras);
  WriteTextFileAtomic(folder / "images.txt", images);
  WriteTextFileAtomic(folder / "points3D.txt", points);
}

}  // namespace relume
