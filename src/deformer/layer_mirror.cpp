// Mirrored edits (docs/picking.md, "Mirror"): every vertex's partner across a rest plane, and an
// edit's changes reflected onto the partners through the rest frames.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {
namespace {

int axis_index(MirrorAxis axis) {
  return axis == MirrorAxis::x ? 0 : axis == MirrorAxis::y ? 1 : 2;
}

// Per vertex the vertex nearest its reflection across the plane coordinate[axis] = 0, within
// `tolerance` (the lowest index among equally near ones: a weld group's representative), else
// Layer::no_partner. A grid of cells `tolerance` wide finds the candidates.
std::vector<uint32_t> partners(std::span<const Vec3> rest, int axis, double tolerance) {
  const auto n = static_cast<uint32_t>(rest.size());
  std::vector<uint32_t> partner(n, Layer::no_partner);
  if (n == 0 || !(tolerance > 0.0))
    return partner;
  auto cell_of = [tolerance](const glm::dvec3& p) {
    return glm::i64vec3(static_cast<int64_t>(std::floor(p.x / tolerance)),
                        static_cast<int64_t>(std::floor(p.y / tolerance)),
                        static_cast<int64_t>(std::floor(p.z / tolerance)));
  };
  auto key_of = [](const glm::i64vec3& c) {
    // A hash of the cell (collisions only cost a distance test).
    return static_cast<uint64_t>(c.x) * 0x9E3779B97F4A7C15ull ^
           static_cast<uint64_t>(c.y) * 0xC2B2AE3D27D4EB4Full ^
           static_cast<uint64_t>(c.z) * 0x165667B19E3779F9ull;
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  grid.reserve(n);
  for (uint32_t v = 0; v < n; ++v)
    grid[key_of(cell_of(glm::dvec3(rest[v])))].push_back(v);
  const double tolerance2 = tolerance * tolerance;
  for (uint32_t v = 0; v < n; ++v) {
    glm::dvec3 reflected(rest[v]);
    reflected[axis] = -reflected[axis];
    const glm::i64vec3 centre = cell_of(reflected);
    double best = tolerance2;
    uint32_t found = Layer::no_partner;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto at = grid.find(key_of(centre + glm::i64vec3(dx, dy, dz)));
          if (at == grid.end())
            continue;
          for (const uint32_t u : at->second) {
            const glm::dvec3 d = glm::dvec3(rest[u]) - reflected;
            const double distance2 = glm::dot(d, d);
            if (distance2 < best || (distance2 == best && u < found)) {
              best = distance2;
              found = u;
            }
          }
        }
      }
    }
    partner[v] = found;
  }
  return partner;
}

// R^T r and R t for a frame R = [x y z].
Vec3 to_frame(const tangent_space::Frame& f, const glm::dvec3& r) {
  return Vec3(glm::dot(glm::dvec3(f.x), r), glm::dot(glm::dvec3(f.y), r),
              glm::dot(glm::dvec3(f.z), r));
}
glm::dvec3 from_frame(const tangent_space::Frame& f, const Vec3& t) {
  return glm::dvec3(f.x) * double(t.x) + glm::dvec3(f.y) * double(t.y) +
         glm::dvec3(f.z) * double(t.z);
}

}  // namespace

void Layer::set_mirror(MirrorAxis axis) {
  if (axis != MirrorAxis::none && axis != MirrorAxis::x && axis != MirrorAxis::y &&
      axis != MirrorAxis::z) {
    detail::fail(LayerError::Kind::invalid_argument,
                 "mirror axis " + std::to_string(static_cast<int>(axis)) + " (none, x, y or z)");
  }
  mirror_ = axis;
  build_mirror();
}

void Layer::build_mirror() {
  mirror_partner_.clear();
  if (mirror_ == MirrorAxis::none || !bound_)
    return;
  glm::dvec3 low(INFINITY), high(-INFINITY);
  for (const Vec3& p : rest_) {
    low = glm::min(low, glm::dvec3(p));
    high = glm::max(high, glm::dvec3(p));
  }
  const double size = rest_.empty() ? 0.0 : glm::length(high - low);
  mirror_partner_ = partners(rest_, axis_index(mirror_), mirror_tolerance * size);
}

std::vector<Vec3> Layer::stack_offsets_at(int32_t frame, std::span<const uint32_t> vertices,
                                          std::span<const Quat> pose) const {
  std::vector<glm::dvec3> sum(vertices.size(), glm::dvec3(0.0));
  for (size_t l = 0; l < layers_.size(); ++l) {
    if (layers_[l].track.empty() || !is_active(l))
      continue;
    const double weight = layers_[l].weight_at(frame);
    if (weight == 0.0)
      continue;
    const spline::SparseOffsets offsets = layer_offsets(l, frame, pose);
    for (size_t i = 0; i < vertices.size(); ++i)
      sum[i] += weight * static_cast<double>(layers_[l].mask_at(vertices[i])) *
                glm::dvec3(offsets.at(vertices[i]));
  }
  std::vector<Vec3> out(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i)
    out[i] = Vec3(sum[i]);
  return out;
}

void Layer::mirror_edit(spline::SparseOffsets& edited, int32_t frame,
                        std::span<const Quat> pose) const {
  if (mirror_partner_.empty() || edited.size() == 0)
    return;
  const int axis = axis_index(mirror_);
  // The rest frames of the edited vertices and their partners (with the layer's current relax).
  std::vector<uint32_t> involved(edited.vertices);
  for (const uint32_t v : edited.vertices)
    if (mirror_partner_[v] != no_partner)
      involved.push_back(mirror_partner_[v]);
  std::sort(involved.begin(), involved.end());
  involved.erase(std::unique(involved.begin(), involved.end()), involved.end());
  std::vector<tangent_space::Frame> rest_frames(involved.size());
  frames_of(involved, rest_, rest_frames);
  auto rest_frame = [&](uint32_t v) -> const tangent_space::Frame& {
    return rest_frames[std::lower_bound(involved.begin(), involved.end(), v) - involved.begin()];
  };
  // The change each edited vertex asks for, in its frame at `frame`.
  const std::vector<Vec3> before = stack_offsets_at(frame, edited.vertices, pose);
  struct Change {
    uint32_t vertex;
    glm::dvec3 value;  // in the vertex's frame
  };
  std::vector<Change> changes;
  changes.reserve(2 * edited.size());
  for (size_t i = 0; i < edited.size(); ++i) {
    const uint32_t v = edited.vertices[i];
    const glm::dvec3 own = glm::dvec3(edited.values[i]) - glm::dvec3(before[i]);
    const uint32_t p = mirror_partner_[v];
    if (p == no_partner) {
      changes.push_back({v, own});
      continue;
    }
    // Into the rest pose through v's rest frame, reflected, out through p's rest frame.
    glm::dvec3 rest = from_frame(rest_frame(v), Vec3(own));
    rest[axis] = -rest[axis];
    const glm::dvec3 reflected(to_frame(rest_frame(p), rest));
    if (p == v) {
      changes.push_back({v, 0.5 * (own + reflected)});
    } else {
      changes.push_back({v, own});
      changes.push_back({p, reflected});
    }
  }
  std::stable_sort(changes.begin(), changes.end(),
                   [](const Change& a, const Change& b) { return a.vertex < b.vertex; });
  spline::SparseOffsets merged;
  for (const Change& c : changes) {
    if (!merged.vertices.empty() && merged.vertices.back() == c.vertex) {
      merged.values.back() = Vec3(glm::dvec3(merged.values.back()) + c.value);
    } else {
      merged.vertices.push_back(c.vertex);
      merged.values.push_back(Vec3(c.value));
    }
  }
  // The new stack offsets: what each vertex showed plus its changes.
  const std::vector<Vec3> shown = stack_offsets_at(frame, merged.vertices, pose);
  for (size_t i = 0; i < merged.size(); ++i)
    merged.values[i] = Vec3(glm::dvec3(shown[i]) + glm::dvec3(merged.values[i]));
  edited = std::move(merged);
}

}  // namespace pa::deformer
