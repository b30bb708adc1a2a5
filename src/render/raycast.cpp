// Embree primary rays: one scene per picture, built single-threaded inside a one-thread TBB
// arena (the BVH then never depends on the machine's thread count), traced in parallel rows.
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <pointanim/picker.hpp>
#include <pointanim/render.hpp>

#include "rays.hpp"
#include "shading.hpp"

namespace pa::render {

namespace {

// Releases an Embree object at scope exit.
template <class T, void (*Release)(T)>
class Held {
 public:
  explicit Held(T object) : object_(object) {}
  Held(const Held&) = delete;
  Held& operator=(const Held&) = delete;
  ~Held() {
    if (object_ != nullptr)
      Release(object_);
  }
  T get() const { return object_; }

 private:
  T object_;
};

}  // namespace

struct Raycaster::Device {
  RTCDevice device = nullptr;

  void check(const char* what) const {
    const RTCError code = rtcGetDeviceError(device);
    if (code != RTC_ERROR_NONE)
      throw std::runtime_error(std::string("Embree: ") + picker::embree_error_name(code) +
                               " while " + what);
  }
};

Raycaster::Raycaster() : device_(std::make_unique<Device>()) {
  device_->device = rtcNewDevice(nullptr);
  if (device_->device == nullptr) {
    throw std::runtime_error(std::string("Embree: cannot create a device: ") +
                             picker::embree_error_name(rtcGetDeviceError(nullptr)));
  }
}

Raycaster::~Raycaster() {
  rtcReleaseDevice(device_->device);
}

namespace {

// One surface in Embree, built for one picture.
class EmbreeScene {
 public:
  EmbreeScene(RTCDevice device, const Surface& surface,
              const std::function<void(const char*)>& check)
      : scene_(rtcNewScene(device)) {
    check("creating a scene");
    const size_t vertex_count = surface.positions.size();
    for (const glm::uvec3& t : surface.triangles) {
      if (t.x >= vertex_count || t.y >= vertex_count || t.z >= vertex_count)
        throw std::invalid_argument("ray casting: a triangle index is past the vertex count");
    }
    // Robust: watertight triangle tests, so rays do not slip between neighbours.
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_MEDIUM);
    if (!surface.triangles.empty()) {
      Held<RTCGeometry, rtcReleaseGeometry> geometry(
          rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
      check("creating the triangle geometry");
      auto* indices = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(uint32_t), surface.triangles.size()));
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                  3 * sizeof(float), vertex_count));
      check("allocating the geometry buffers");
      for (size_t i = 0; i < surface.triangles.size(); ++i) {
        indices[3 * i] = surface.triangles[i].x;
        indices[3 * i + 1] = surface.triangles[i].y;
        indices[3 * i + 2] = surface.triangles[i].z;
      }
      for (size_t i = 0; i < vertex_count; ++i) {
        vertices[3 * i] = surface.positions[i].x;
        vertices[3 * i + 1] = surface.positions[i].y;
        vertices[3 * i + 2] = surface.positions[i].z;
      }
      rtcCommitGeometry(geometry.get());
      rtcAttachGeometryByID(scene_.get(), geometry.get(), 0);
      check("attaching the geometry");
    }
    tbb::task_arena one_thread(1);
    one_thread.execute([&] { rtcCommitScene(scene_.get()); });
    check("building the BVH");
  }

  SampleHit trace(const Ray& ray, RTCIntersectContext& context) const {
    RTCRayHit query{};
    query.ray.org_x = static_cast<float>(ray.origin.x);
    query.ray.org_y = static_cast<float>(ray.origin.y);
    query.ray.org_z = static_cast<float>(ray.origin.z);
    query.ray.dir_x = static_cast<float>(ray.direction.x);
    query.ray.dir_y = static_cast<float>(ray.direction.y);
    query.ray.dir_z = static_cast<float>(ray.direction.z);
    query.ray.tnear = 0.0f;
    query.ray.tfar = std::numeric_limits<float>::infinity();
    query.ray.mask = 0xFFFFFFFFu;
    query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    query.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_.get(), &context, &query);
    if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      return SampleHit{no_hit, 0.0f, 0.0f, std::numeric_limits<float>::infinity()};
    return SampleHit{query.hit.primID, query.hit.u, query.hit.v, query.ray.tfar};
  }

 private:
  Held<RTCScene, rtcReleaseScene> scene_;
};

void check_samples(const View& view, uint32_t samples) {
  validate_view(view);
  if (samples < 1 || samples > 4)
    throw std::invalid_argument("ray casting: samples per axis must be 1..4");
}

// Calls row(y, context) for every picture row, in parallel; each row writes only its own data.
template <class Row>
void for_each_row(uint32_t height, const Row& row) {
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, height), [&](const auto& rows) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (uint32_t y = rows.begin(); y != rows.end(); ++y)
      row(y, context);
  });
}

}  // namespace

Hits Raycaster::cast(const Surface& surface, const View& view, uint32_t samples) const {
  check_samples(view, samples);
  if (uint64_t{view.width} * view.height * samples * samples > 4 * max_image_pixels)
    throw std::invalid_argument("ray casting: the picture is too large");
  const EmbreeScene scene(device_->device, surface,
                          [this](const char* what) { device_->check(what); });
  const RayGenerator rays(view);
  Hits hits;
  hits.width = view.width * samples;
  hits.height = view.height * samples;
  hits.samples = samples;
  const size_t n = size_t{hits.width} * hits.height;
  hits.triangle.resize(n);
  hits.u.resize(n);
  hits.v.resize(n);
  hits.distance.resize(n);
  const double step = 1.0 / samples;
  for_each_row(hits.height, [&](uint32_t sy, RTCIntersectContext& context) {
    for (uint32_t sx = 0; sx < hits.width; ++sx) {
      const SampleHit hit = scene.trace(rays((sx + 0.5) * step, (sy + 0.5) * step), context);
      const size_t i = size_t{sy} * hits.width + sx;
      hits.triangle[i] = hit.triangle;
      hits.u[i] = hit.u;
      hits.v[i] = hit.v;
      hits.distance[i] = hit.distance;
    }
  });
  return hits;
}

ShadedView Raycaster::render(const Surface& surface, const View& view,
                             const SurfaceStyle& style) const {
  check_samples(view, style.samples);
  const PixelShader shader(surface, view, style);
  const EmbreeScene scene(device_->device, surface,
                          [this](const char* what) { device_->check(what); });
  const RayGenerator rays(view);
  const uint32_t s = style.samples;
  const double step = 1.0 / s;
  ShadedView out{Image(view.width, view.height),
                 std::vector<float>(size_t{view.width} * view.height)};
  for_each_row(view.height, [&](uint32_t y, RTCIntersectContext& context) {
    SampleHit samples[16];
    for (uint32_t x = 0; x < view.width; ++x) {
      for (uint32_t j = 0; j < s; ++j) {
        for (uint32_t i = 0; i < s; ++i) {
          // The same sample positions as cast(): sample (x*s+i, y*s+j) of the sample grid.
          samples[j * s + i] =
              scene.trace(rays((x * s + i + 0.5) * step, (y * s + j + 0.5) * step), context);
        }
      }
      const auto [colour, depth] = shader.pixel(x, y, std::span(samples, size_t{s} * s));
      out.image.set(x, y, colour);
      out.depth[size_t{y} * view.width + x] = depth;
    }
  });
  return out;
}

std::vector<glm::uvec3> fan_triangles(uint32_t vertex_count, std::span<const uint32_t> sizes,
                                      std::span<const uint32_t> indices) {
  std::vector<glm::uvec3> triangles;
  size_t corner = 0;
  for (size_t p = 0; p < sizes.size(); ++p) {
    const uint32_t size = sizes[p];
    if (size < 3)
      throw std::invalid_argument("polygon " + std::to_string(p) + " has fewer than 3 corners");
    if (size > indices.size() - corner)
      throw std::invalid_argument("polygon sizes add up to more than the corner indices");
    for (uint32_t k = 0; k < size; ++k) {
      if (indices[corner + k] >= vertex_count) {
        throw std::invalid_argument("polygon " + std::to_string(p) + ": index " +
                                    std::to_string(indices[corner + k]) +
                                    " is past the vertex count " + std::to_string(vertex_count));
      }
    }
    for (uint32_t k = 1; k + 1 < size; ++k)
      triangles.emplace_back(indices[corner], indices[corner + k], indices[corner + k + 1]);
    corner += size;
  }
  if (corner != indices.size())
    throw std::invalid_argument("polygon sizes add up to fewer than the corner indices");
  return triangles;
}

}  // namespace pa::render
