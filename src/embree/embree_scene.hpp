// Embree for the modules that cast rays or query points (picker, render, transfer): one device
// wrapper that words every failure alike, and one triangle scene over float positions, built
// once and refitted when only the positions change.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

namespace pa::embree {

// Embree's error codes in words ("invalid argument"); "unrecognised error code" otherwise.
const char* error_name(RTCError code);

// An Embree device. Its error callback keeps Embree's last message for check().
class Device {
 public:
  // Throws std::runtime_error ("Embree: cannot create a device: ...") when Embree cannot.
  Device();
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  RTCDevice get() const { return device_; }
  // After an Embree call: std::bad_alloc for out of memory, std::runtime_error
  // ("Embree: invalid argument while <what>: <Embree's message>") for any other error.
  void check(const char* what) const;

 private:
  RTCDevice device_ = nullptr;
  std::string last_message_;  // written by Embree's error callback
};

// How a scene is built.
struct SceneSettings {
  RTCSceneFlags flags = RTC_SCENE_FLAG_NONE;
  RTCBuildQuality scene_quality = RTC_BUILD_QUALITY_MEDIUM;
  RTCBuildQuality geometry_quality = RTC_BUILD_QUALITY_MEDIUM;
  // Build inside a one-thread task arena, so that the BVH (and which of two triangles sharing an
  // edge a ray reports) never depends on the thread count.
  bool one_thread_build = false;
};

// Where a ray first met a triangle: Embree's barycentrics (p = (1-u-v) A + u B + v C) and the
// distance in units of the ray direction's length.
struct RayHit {
  uint32_t triangle = 0;
  float u = 0.0f;
  float v = 0.0f;
  float distance = 0.0f;
};

// One triangle geometry (id 0) in a scene; no geometry when there are no triangles.
class TriangleScene {
 public:
  // Copies the triangles (indices must be < positions.size(); the caller checks) and the
  // positions into Embree's padded buffers and builds the BVH. Throws like Device::check.
  TriangleScene(const Device& device, const SceneSettings& settings,
                std::span<const glm::uvec3> triangles, std::span<const glm::vec3> positions);
  ~TriangleScene();
  TriangleScene(const TriangleScene&) = delete;
  TriangleScene& operator=(const TriangleScene&) = delete;

  // New positions (as many as at construction): the BVH is refitted (honoured when the
  // settings ask for RTC_SCENE_FLAG_DYNAMIC and geometry quality REFIT, rebuilt otherwise).
  void refit(std::span<const glm::vec3> positions);

  RTCScene get() const { return scene_; }
  bool has_triangles() const { return geometry_ != nullptr; }
  // The positions Embree holds (3 floats per vertex); null without triangles.
  const float* vertices() const { return vertices_; }
  // The scene's bounding box.
  RTCBounds bounds() const;

  // The nearest hit along origin + t direction, t in [0, inf), or nullopt.
  std::optional<RayHit> intersect(const glm::vec3& origin, const glm::vec3& direction,
                                  RTCIntersectContext& context) const;

 private:
  void commit(const char* what);
  void release();

  const Device& device_;
  SceneSettings settings_;
  RTCScene scene_ = nullptr;
  RTCGeometry geometry_ = nullptr;
  float* vertices_ = nullptr;  // owned by geometry_
  size_t vertex_count_ = 0;
};

}  // namespace pa::embree
