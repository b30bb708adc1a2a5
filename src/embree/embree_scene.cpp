// The Embree device and triangle scene of embree_scene.hpp.
#include "embree_scene.hpp"

#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include <tbb/task_arena.h>

namespace pa::embree {
namespace {

void on_error(void* user, RTCError /*code*/, const char* message) {
  *static_cast<std::string*>(user) = message != nullptr ? message : "";
}

}  // namespace

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error code";
}

Device::Device() : device_(rtcNewDevice(nullptr)) {
  if (device_ == nullptr) {
    throw std::runtime_error(std::string("Embree: cannot create a device: ") +
                             error_name(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(device_, on_error, &last_message_);
}

Device::~Device() {
  rtcReleaseDevice(device_);
}

void Device::check(const char* what) const {
  const RTCError code = rtcGetDeviceError(device_);
  if (code == RTC_ERROR_NONE)
    return;
  if (code == RTC_ERROR_OUT_OF_MEMORY)
    throw std::bad_alloc();
  std::string message = std::string("Embree: ") + error_name(code) + " while " + what;
  if (!last_message_.empty())
    message += ": " + last_message_;
  throw std::runtime_error(message);
}

TriangleScene::TriangleScene(const Device& device, const SceneSettings& settings,
                             std::span<const glm::uvec3> triangles,
                             std::span<const glm::vec3> positions)
    : device_(device), settings_(settings), vertex_count_(positions.size()) {
  static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
  try {
    scene_ = rtcNewScene(device.get());
    device.check("creating the scene");
    rtcSetSceneFlags(scene_, settings.flags);
    rtcSetSceneBuildQuality(scene_, settings.scene_quality);
    device.check("setting the scene flags");
    if (!triangles.empty()) {
      geometry_ = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
      device.check("creating the triangle geometry");
      rtcSetGeometryBuildQuality(geometry_, settings.geometry_quality);
      auto* indices = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(uint32_t), triangles.size()));
      device.check("allocating the index buffer");
      for (size_t t = 0; t < triangles.size(); ++t) {
        indices[3 * t + 0] = triangles[t].x;
        indices[3 * t + 1] = triangles[t].y;
        indices[3 * t + 2] = triangles[t].z;
      }
      // Embree pads a buffer it allocates itself, as its 16-byte vertex loads need.
      vertices_ = static_cast<float*>(rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              vertex_count_));
      device.check("allocating the vertex buffer");
      std::memcpy(vertices_, positions.data(), vertex_count_ * 3 * sizeof(float));
      rtcCommitGeometry(geometry_);
      device.check("committing the triangle geometry");
      rtcAttachGeometryByID(scene_, geometry_, 0);
      device.check("attaching the triangle geometry");
    }
    commit("building the BVH");
  } catch (...) {
    release();
    throw;
  }
}

TriangleScene::~TriangleScene() {
  release();
}

void TriangleScene::release() {
  if (geometry_ != nullptr)
    rtcReleaseGeometry(geometry_);
  if (scene_ != nullptr)
    rtcReleaseScene(scene_);
  geometry_ = nullptr;
  scene_ = nullptr;
  vertices_ = nullptr;
}

void TriangleScene::commit(const char* what) {
  if (settings_.one_thread_build) {
    tbb::task_arena one_thread(1);
    one_thread.execute([&] { rtcCommitScene(scene_); });
  } else {
    rtcCommitScene(scene_);
  }
  device_.check(what);
}

void TriangleScene::refit(std::span<const glm::vec3> positions) {
  if (positions.size() != vertex_count_)
    throw std::invalid_argument("Embree scene: " + std::to_string(positions.size()) +
                                " positions for a mesh of " + std::to_string(vertex_count_) +
                                " vertices");
  if (geometry_ != nullptr) {
    std::memcpy(vertices_, positions.data(), vertex_count_ * 3 * sizeof(float));
    rtcUpdateGeometryBuffer(geometry_, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geometry_);
    device_.check("committing the moved vertices");
  }
  commit("refitting the BVH");
}

RTCBounds TriangleScene::bounds() const {
  RTCBounds bounds;
  rtcGetSceneBounds(scene_, &bounds);
  device_.check("reading the scene bounds");
  return bounds;
}

std::optional<RayHit> TriangleScene::intersect(const glm::vec3& origin, const glm::vec3& direction,
                                               RTCIntersectContext& context) const {
  RTCRayHit query{};
  query.ray.org_x = origin.x;
  query.ray.org_y = origin.y;
  query.ray.org_z = origin.z;
  query.ray.dir_x = direction.x;
  query.ray.dir_y = direction.y;
  query.ray.dir_z = direction.z;
  query.ray.tnear = 0.0f;
  query.ray.tfar = std::numeric_limits<float>::infinity();
  query.ray.mask = ~0u;
  query.ray.flags = 0;
  query.ray.time = 0.0f;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  query.hit.primID = RTC_INVALID_GEOMETRY_ID;
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &query);
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID)
    return std::nullopt;
  return RayHit{query.hit.primID, query.hit.u, query.hit.v, query.ray.tfar};
}

}  // namespace pa::embree
