// A photo's camera: pinhole intrinsics with Brown distortion and a world-to-camera pose, in
// COLMAP's (= OpenCV's) conventions: x_cam = R x_world + t, x right, y down, z forward, and
// pixel (0,0) covers [0,1)^2 so the image centre is (W/2, H/2).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace relume {

struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // Brown–Conrady: radial k1..k3, tangential p1, p2 (OpenCV / COLMAP FULL_OPENCV order).
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;

  bool HasDistortion() const;
  // Normalised image-plane coordinates (x/z, y/z) through the distortion model and back.
  glm::dvec2 Distort(glm::dvec2 undistorted) const;
  glm::dvec2 Undistort(glm::dvec2 distorted) const;
  // Same intrinsics for an image resized to (width, height).
  Intrinsics Rescaled(int new_width, int new_height) const;
  void Check(const std::string& what) const;
};

struct Camera {
  std::string image_name;
  Intrinsics intrinsics;
  glm::dmat3 R{1.0};  // world -> camera rotation
  glm::dvec3 t{0.0};

  glm::dvec3 Center() const;
  glm::dvec3 ToCamera(const glm::dvec3& world) const { return R * world + t; }
  glm::dvec3 Forward() const;  // optical axis in world coordinates
  // Projects a world point; false when it is behind the camera or outside the image.
  bool Project(const glm::dvec3& world, glm::dvec2* pixel, double* depth = nullptr) const;
  // Unit world-space direction of the ray through a (continuous) pixel position.
  glm::dvec3 PixelRay(glm::dvec2 pixel) const;
  // Flash position in the world for a flash at `offset_camera` in this camera's frame.
  glm::dvec3 FlashPosition(const glm::dvec3& offset_camera) const;
};

// A pinhole camera at `center` looking at `target`, image y pointing away from `up`.
Camera LookAt(const glm::dvec3& center, const glm::dvec3& target, const glm::dvec3& up,
              const Intrinsics& intrinsics);

struct CameraSet {
  std::vector<Camera> cameras;
  const Camera* Find(const std::string& image_name) const;
  // The camera of photo `image_name`, also where a name lacks the extension or the folder
  // (Metashape's labels, some exports): "lens2/b.jpg" matches "lens2/b" and "b"; none when
  // that is ambiguous.
  const Camera* FindPhoto(const std::string& image_name) const;
};

// Reads relume's cameras.json, the datasets' truth/cameras.json and truth/eval/cameras.json
// (one K for all images or views), detecting the layout.
CameraSet ReadCamerasJson(const std::filesystem::path& path);
void WriteCamerasJson(const std::filesystem::path& path, const CameraSet& cameras);

// Reads cameras from any supported source: a JSON file, a COLMAP model folder (text or
// binary), or an Agisoft Metashape XML.
CameraSet ReadCameras(const std::filesystem::path& path);

}  // namespace relume
