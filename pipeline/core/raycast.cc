// Embree 3 ray queries. One device and one committed scene per RayScene; rtcIntersect1 and
// rtcOccluded1 on a committed scene are thread-safe, so queries need no locking.
#include "relume/raycast.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "relume/error.h"

namespace relume {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Embree reports errors through a C callback, where throwing is not allowed: the message is
  // kept here and turned into an Error after each setup call.
  std::mutex error_mutex;
  std::string error_message;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  static void OnError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->error_message.empty()) {
      self->error_message = fmt::format("Embree error {}: {}", int(code), message ? message : "");
    }
  }

  void ThrowIfError(const char* step) {
    const RTCError code = rtcGetDeviceError(device);
    std::lock_guard<std::mutex> lock(error_mutex);
    if (code != RTC_ERROR_NONE || !error_message.empty()) {
      Fail("ray scene: {} failed: {}", step,
           error_message.empty() ? fmt::format("Embree error {}", int(code)) : error_message);
    }
  }
};

RayScene::RayScene(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.Check("given to the ray scene");  // out-of-range indices would make Embree read wild
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) {
    Fail("ray scene: cannot create an Embree device (error {})", int(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(impl_->device, &Impl::OnError, impl_.get());
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  if (!mesh.faces.empty()) {
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Copied buffers: Embree pads them as it needs, and the scene outlives the caller's mesh.
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.positions.size()));
    auto* indices = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), mesh.faces.size()));
    impl_->ThrowIfError("allocating geometry buffers");
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float) && sizeof(glm::uvec3) == 12);
    std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
    std::memcpy(indices, mesh.faces.data(), mesh.faces.size() * sizeof(glm::uvec3));
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(impl_->scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl_->scene);
  impl_->ThrowIfError("building the scene");

  RTCBounds bounds;
  rtcGetSceneBounds(impl_->scene, &bounds);
  const float dx = bounds.upper_x - bounds.lower_x, dy = bounds.upper_y - bounds.lower_y,
              dz = bounds.upper_z - bounds.lower_z;
  const float diagonal = mesh.faces.empty() ? 0.0f : std::sqrt(dx * dx + dy * dy + dz * dz);
  epsilon_ = std::max(1e-5f * (std::isfinite(diagonal) ? diagonal : 0.0f), 1e-7f);
}

RayScene::~RayScene() = default;

namespace {
// Per thread, so counting costs no synchronisation; see ThreadRayCount().
thread_local uint64_t t_rays_traced = 0;
}  // namespace

uint64_t ThreadRayCount() { return t_rays_traced; }

RayHit RayScene::Intersect(const glm::vec3& origin, const glm::vec3& direction, float t_near,
                           float t_far) const {
  ++t_rays_traced;
  RTCRayHit query;
  query.ray.org_x = origin.x;
  query.ray.org_y = origin.y;
  query.ray.org_z = origin.z;
  query.ray.dir_x = direction.x;
  query.ray.dir_y = direction.y;
  query.ray.dir_z = direction.z;
  query.ray.tnear = t_near;
  query.ray.tfar = t_far;
  query.ray.time = 0.0f;
  query.ray.mask = 0xffffffffu;
  query.ray.id = 0;
  query.ray.flags = 0;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  query.hit.primID = RTC_INVALID_GEOMETRY_ID;
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(impl_->scene, &context, &query);
  RayHit hit;
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.face = query.hit.primID;
  hit.u = query.hit.u;
  hit.v = query.hit.v;
  hit.distance = query.ray.tfar;  // the ray parameter: a distance for unit directions
  return hit;
}

bool RayScene::Occluded(const glm::vec3& origin, const glm::vec3& direction, float t_near,
                        float t_far) const {
  ++t_rays_traced;
  RTCRay ray;
  ray.org_x = origin.x;
  ray.org_y = origin.y;
  ray.org_z = origin.z;
  ray.dir_x = direction.x;
  ray.dir_y = direction.y;
  ray.dir_z = direction.z;
  ray.tnear = t_near;
  ray.tfar = t_far;
  ray.time = 0.0f;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();  // Embree's "hit something"
}

bool RayScene::Visible(const glm::vec3& surface_point, const glm::vec3& normal,
                       const glm::vec3& target) const {
  // A target behind the surface's tangent plane cannot be seen from it.
  if (!(glm::dot(normal, target - surface_point) > 0.0f)) return false;
  const glm::vec3 origin = surface_point + glm::normalize(normal) * (4.0f * epsilon_);
  const glm::vec3 to_target = target - origin;
  const float distance = glm::length(to_target);
  if (!(distance > 0.0f)) return true;
  return !Occluded(origin, to_target / distance, 0.0f, distance * (1.0f - 1e-4f));
}

}  // namespace relume
