// The Embree side of the picker. Robust traversal (rays do not slip between triangles sharing
// an edge) plus neighbouring rays for the cracks robust mode leaves at vertices; a dynamic
// two-level scene (build quality LOW) so that the geometry's REFIT quality is honoured and a
// frame change only refits the BVH.
#include "triangle_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include <glm/geometric.hpp>

#include <pointanim/picker.hpp>

namespace pa::picker::detail {
namespace {

void on_embree_error(void* user, RTCError /*code*/, const char* message) {
  *static_cast<std::string*>(user) = message != nullptr ? message : "";
}

// Collects the primitive ids Embree reports; never lets an exception unwind through Embree.
struct NearCollector {
  std::vector<uint32_t>* out = nullptr;
  bool out_of_memory = false;
};

bool collect_near(RTCPointQueryFunctionArguments* args) {
  auto* collector = static_cast<NearCollector*>(args->userPtr);
  try {
    collector->out->push_back(args->primID);
  } catch (const std::bad_alloc&) {
    collector->out_of_memory = true;
  }
  return false;  // the query radius is unchanged
}

}  // namespace

TriangleBvh::TriangleBvh() {
  device_ = rtcNewDevice(nullptr);
  if (device_ == nullptr) {
    const RTCError code = rtcGetDeviceError(nullptr);
    throw std::runtime_error(std::string("Embree: cannot create a device: ") +
                             embree_error_name(code));
  }
  rtcSetDeviceErrorFunction(device_, on_embree_error, &last_message_);
}

TriangleBvh::~TriangleBvh() {
  release_scene();
  rtcReleaseDevice(device_);
}

void TriangleBvh::check(const char* what) const {
  const RTCError code = rtcGetDeviceError(device_);
  if (code == RTC_ERROR_NONE)
    return;
  if (code == RTC_ERROR_OUT_OF_MEMORY)
    throw std::bad_alloc();
  std::string message = std::string("Embree: ") + embree_error_name(code) + " while " + what;
  if (!last_message_.empty())
    message += ": " + last_message_;
  throw std::runtime_error(message);
}

void TriangleBvh::release_scene() {
  if (geometry_ != nullptr)
    rtcReleaseGeometry(geometry_);
  if (scene_ != nullptr)
    rtcReleaseScene(scene_);
  geometry_ = nullptr;
  scene_ = nullptr;
  vertex_buffer_ = nullptr;
}

void TriangleBvh::set_triangles(std::span<const glm::uvec3> triangles, uint32_t vertex_count) {
  release_scene();
  triangles_.assign(triangles.begin(), triangles.end());
  vertex_count_ = vertex_count;
}

void TriangleBvh::build(std::span<const glm::vec3> positions) {
  scene_ = rtcNewScene(device_);
  check("creating the scene");
  // DYNAMIC is what makes Embree 3 honour the geometry's REFIT quality: without it a commit
  // after rtcUpdateGeometryBuffer rebuilds (measured ten times slower at 1M triangles).
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
  check("setting the scene flags");
  if (!triangles_.empty()) {
    geometry_ = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    check("creating the triangle geometry");
    rtcSetGeometryBuildQuality(geometry_, RTC_BUILD_QUALITY_REFIT);
    auto* indices = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geometry_, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), triangles_.size()));
    check("allocating the index buffer");
    for (size_t t = 0; t < triangles_.size(); ++t) {
      indices[3 * t + 0] = triangles_[t].x;
      indices[3 * t + 1] = triangles_[t].y;
      indices[3 * t + 2] = triangles_[t].z;
    }
    // Embree pads a buffer it allocates itself, as its 16-byte vertex loads need.
    vertex_buffer_ = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry_, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count_));
    check("allocating the vertex buffer");
    std::memcpy(vertex_buffer_, positions.data(), positions.size() * 3 * sizeof(float));
    rtcCommitGeometry(geometry_);
    check("committing the triangle geometry");
    rtcAttachGeometryByID(scene_, geometry_, 0);
    check("attaching the triangle geometry");
  }
  rtcCommitScene(scene_);
  check("building the BVH");
  update_extent();
  ++builds_;
}

void TriangleBvh::update_extent() {
  extent_ = 0.0;
  if (geometry_ == nullptr)
    return;
  RTCBounds bounds;
  rtcGetSceneBounds(scene_, &bounds);
  check("reading the scene bounds");
  for (float c : {bounds.lower_x, bounds.lower_y, bounds.lower_z, bounds.upper_x, bounds.upper_y,
                  bounds.upper_z}) {
    extent_ = std::max(extent_, static_cast<double>(std::abs(c)));
  }
}

void TriangleBvh::set_positions(std::span<const glm::vec3> positions) {
  static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
  if (positions.size() != vertex_count_) {
    throw std::invalid_argument("picker: " + std::to_string(positions.size()) +
                                " positions for a mesh of " + std::to_string(vertex_count_) +
                                " vertices");
  }
  if (scene_ == nullptr) {
    try {
      build(positions);
    } catch (...) {
      release_scene();
      throw;
    }
    return;
  }
  if (geometry_ != nullptr) {
    std::memcpy(vertex_buffer_, positions.data(), positions.size() * 3 * sizeof(float));
    rtcUpdateGeometryBuffer(geometry_, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geometry_);
    check("committing the moved vertices");
  }
  rtcCommitScene(scene_);
  check("refitting the BVH");
  update_extent();
  ++refits_;
}

std::optional<BvhHit> TriangleBvh::cast(const glm::vec3& origin, const glm::vec3& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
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
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &query);
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID)
    return std::nullopt;
  return BvhHit{query.hit.primID, query.hit.u, query.hit.v, query.ray.tfar, false};
}

BvhHit TriangleBvh::exact_hit(uint32_t triangle, const glm::dvec3& origin,
                              const glm::dvec3& direction, const BvhHit& fallback) const {
  const glm::uvec3& tri = triangles_[triangle];
  auto corner = [&](uint32_t v) {
    return glm::dvec3(vertex_buffer_[3 * v], vertex_buffer_[3 * v + 1], vertex_buffer_[3 * v + 2]);
  };
  const glm::dvec3 a = corner(tri.x);
  const glm::dvec3 edge1 = corner(tri.y) - a;
  const glm::dvec3 edge2 = corner(tri.z) - a;
  const glm::dvec3 normal = glm::cross(edge1, edge2);
  const double facing = glm::dot(normal, direction);
  const double d00 = glm::dot(edge1, edge1), d01 = glm::dot(edge1, edge2);
  const double d11 = glm::dot(edge2, edge2);
  const double area = d00 * d11 - d01 * d01;
  // A ray in the triangle's plane or a sliver triangle: keep what the neighbouring ray found.
  if (!(std::abs(facing) > 1e-30) || !(area > 0.0))
    return BvhHit{triangle, fallback.u, fallback.v, fallback.distance, true};
  const double t = std::max(0.0, glm::dot(normal, a - origin) / facing);
  const glm::dvec3 offset = origin + t * direction - a;
  const double d20 = glm::dot(offset, edge1), d21 = glm::dot(offset, edge2);
  double u = std::max(0.0, (d11 * d20 - d01 * d21) / area);
  double v = std::max(0.0, (d00 * d21 - d01 * d20) / area);
  if (u + v > 1.0) {
    const double sum = u + v;
    u /= sum;
    v /= sum;
  }
  return BvhHit{triangle, static_cast<float>(u), static_cast<float>(v), static_cast<float>(t),
                true};
}

std::optional<BvhHit> TriangleBvh::intersect(const glm::dvec3& origin,
                                             const glm::dvec3& direction) const {
  if (scene_ == nullptr)
    throw std::logic_error("picker: the BVH has not been built");
  if (geometry_ == nullptr)
    return std::nullopt;
  const glm::vec3 float_direction(direction);
  std::optional<BvhHit> best = cast(glm::vec3(origin), float_direction);
  // Parallel rays 2^-20 of the largest coordinate in play away: a few float ulps at the
  // surface, far more than Embree's vertex cracks, far less than any feature of a mesh.
  const double scale =
      std::max({extent_, std::abs(origin.x), std::abs(origin.y), std::abs(origin.z)});
  const double offset = scale * 0x1p-20;
  const glm::dvec3 unit = glm::normalize(direction);
  const glm::dvec3 helper = std::abs(unit.x) < 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 side1 = glm::normalize(glm::cross(unit, helper));
  const glm::dvec3 side2 = glm::cross(unit, side1);
  const glm::dvec3 shifts[] = {side1, -side1, side2, -side2};
  std::optional<BvhHit> neighbour;
  for (const glm::dvec3& shift : shifts) {
    const auto found = cast(glm::vec3(origin + offset * shift), float_direction);
    if (found && (!neighbour || found->distance < neighbour->distance))
      neighbour = found;
  }
  if (!neighbour)
    return best;
  // Nearer by more than the offset could explain on any surface not seen edge-on: the exact
  // ray went through a crack (to a surface behind, or to nothing).
  const double length = glm::length(direction);
  const bool slipped = !best || (best->distance - neighbour->distance) * length >
                                    64.0 * offset + 1e-5 * best->distance * length;
  if (!slipped)
    return best;
  ++recoveries_;
  return exact_hit(neighbour->triangle, origin, direction, *neighbour);
}

void TriangleBvh::triangles_near(const glm::vec3& centre, float radius,
                                 std::vector<uint32_t>& out) const {
  if (scene_ == nullptr)
    throw std::logic_error("picker: the BVH has not been built");
  RTCPointQuery query{};
  query.x = centre.x;
  query.y = centre.y;
  query.z = centre.z;
  query.radius = radius;
  query.time = 0.0f;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  NearCollector collector{&out, false};
  rtcPointQuery(scene_, &query, &context, collect_near, &collector);
  if (collector.out_of_memory)
    throw std::bad_alloc();
}

}  // namespace pa::picker::detail
