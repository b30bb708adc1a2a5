// Embree primary rays: one scene per picture, built single-threaded inside a one-thread TBB
// arena (the BVH then never depends on the machine's thread count), traced in parallel rows.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <pointanim/render.hpp>

#include "embree_scene.hpp"
#include "shading.hpp"

namespace pa::render {

struct Raycaster::Device {
  embree::Device embree;
};

Raycaster::Raycaster() : device_(std::make_unique<Device>()) {}

Raycaster::~Raycaster() = default;

namespace {

// Robust: watertight triangle tests, so rays do not slip between neighbours; built on one
// thread, so the BVH never depends on the machine's thread count.
const embree::SceneSettings picture_scene{RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_MEDIUM,
                                          RTC_BUILD_QUALITY_MEDIUM, true};

// One surface in Embree, built for one picture.
class PictureScene {
 public:
  PictureScene(const embree::Device& device, const Surface& surface)
      : scene_(device, picture_scene, checked(surface).triangles, surface.positions) {}

  SampleHit trace(const Ray& ray, RTCIntersectContext& context) const {
    const auto hit = scene_.intersect(glm::vec3(ray.origin), glm::vec3(ray.direction), context);
    if (!hit)
      return SampleHit{no_hit, 0.0f, 0.0f, std::numeric_limits<float>::infinity()};
    return SampleHit{hit->triangle, hit->u, hit->v, hit->distance};
  }

 private:
  static const Surface& checked(const Surface& surface) {
    const size_t vertex_count = surface.positions.size();
    for (const glm::uvec3& t : surface.triangles) {
      if (t.x >= vertex_count || t.y >= vertex_count || t.z >= vertex_count)
        throw std::invalid_argument("ray casting: a triangle index is past the vertex count");
    }
    return surface;
  }

  embree::TriangleScene scene_;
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
  const PictureScene scene(device_->embree, surface);
  const camera::Rays rays(view);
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
  const PictureScene scene(device_->embree, surface);
  const camera::Rays rays(view);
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
