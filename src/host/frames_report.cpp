// Flip, jump and weld measurements of tangent frames over an animation (frames_report.hpp).
// Everything in double, one vertex after the other: the numbers are the same on every run.
#include "frames_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

namespace pa::host {

namespace {

constexpr double degrees_per_radian = 57.295779513082320876798154814105;

double frobenius(const glm::dmat3& m) {
  double sum = 0.0;
  for (int c = 0; c < 3; ++c)
    sum += glm::dot(m[c], m[c]);
  return std::sqrt(sum);
}

bool finite(const glm::dmat3& m) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(m[c][r]))
        return false;
  return true;
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A float's value as a sortable key where -0 equals +0 (the same rest position).
float canonical(float value) {
  return value == 0.0f ? 0.0f : value;
}

// cos of the angle between a and b; 1 (no angle) when either is zero, as angle_degrees.
double cosine(const glm::dvec3& a, const glm::dvec3& b) {
  const double lengths = std::sqrt(glm::dot(a, a) * glm::dot(b, b));
  const double c = glm::dot(a, b) / lengths;
  return lengths > 0.0 && std::isfinite(c) ? std::clamp(c, -1.0, 1.0) : 1.0;
}

void keep_worse(Worst& worst, const Worst& candidate) {
  if (candidate.degrees > worst.degrees)
    worst = candidate;
}

}  // namespace

const std::array<OffsetDirection, offset_direction_count>& offset_directions() {
  static const std::array<OffsetDirection, offset_direction_count> directions = {
      OffsetDirection{"z", glm::dvec3(0, 0, 1)},
      OffsetDirection{"x", glm::dvec3(1, 0, 0)},
      OffsetDirection{"diagonal", glm::dvec3(1, 1, 1) / std::sqrt(3.0)},
  };
  return directions;
}

double angle_degrees(const glm::dvec3& a, const glm::dvec3& b) {
  const double across = glm::length(glm::cross(a, b));
  const double along = glm::dot(a, b);
  if (!(across > 0.0) && !(along != 0.0))
    return 0.0;  // a or b is zero (or not finite)
  const double angle = std::atan2(across, along) * degrees_per_radian;
  return std::isfinite(angle) ? angle : 0.0;
}

glm::dmat3 polar_rotation(const glm::dmat3& a) {
  const double det = glm::determinant(a);
  if (!finite(a) || !(std::fabs(det) > 0.0) || !std::isfinite(det))
    return glm::dmat3(1.0);
  glm::dmat3 x = a;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const glm::dmat3 inverse_transpose = glm::transpose(glm::inverse(x));
    // Higham's scaling: converges in a handful of steps even for strongly scaled A.
    const double gamma = std::sqrt(frobenius(inverse_transpose) / frobenius(x));
    const glm::dmat3 next = 0.5 * (gamma * x + inverse_transpose / gamma);
    const double change = frobenius(next - x);
    x = next;
    if (!finite(x))
      return glm::dmat3(1.0);
    if (change <= 1e-15 * frobenius(x))
      break;
  }
  return x;
}

glm::dvec3 to_world(const TangentFrame& m, const glm::dvec3& t) {
  return glm::dvec3(m.x) * t.x + glm::dvec3(m.y) * t.y + glm::dvec3(m.z) * t.z;
}

glm::dvec3 to_tangent(const TangentFrame& m, const glm::dvec3& w) {
  return glm::dvec3(glm::dot(glm::dvec3(m.x), w), glm::dot(glm::dvec3(m.y), w),
                    glm::dot(glm::dvec3(m.z), w));
}

std::vector<uint32_t> weld_representatives(std::span<const Vec3> rest,
                                           std::span<const uint64_t> move_keys) {
  if (!move_keys.empty() && move_keys.size() != rest.size())
    throw std::invalid_argument("weld_representatives: one move key per vertex is needed");
  const auto n = static_cast<uint32_t>(rest.size());
  std::vector<uint32_t> representative(n);
  std::iota(representative.begin(), representative.end(), 0u);
  std::vector<uint32_t> order;
  order.reserve(n);
  for (uint32_t v = 0; v < n; ++v) {
    const Vec3 p = rest[v];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      order.push_back(v);  // a non-finite position is nobody's twin
  }
  auto key_of = [&](uint32_t v) {
    const Vec3 p = rest[v];
    return std::make_tuple(canonical(p.x), canonical(p.y), canonical(p.z),
                           move_keys.empty() ? uint64_t{0} : move_keys[v], v);
  };
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return key_of(a) < key_of(b); });
  for (size_t i = 1; i < order.size(); ++i) {
    const auto previous = key_of(order[i - 1]);
    const auto current = key_of(order[i]);
    const bool same = std::get<0>(previous) == std::get<0>(current) &&
                      std::get<1>(previous) == std::get<1>(current) &&
                      std::get<2>(previous) == std::get<2>(current) &&
                      std::get<3>(previous) == std::get<3>(current);
    if (same)  // sorted by index within a group: the first is the lowest
      representative[order[i]] = representative[order[i - 1]];
  }
  return representative;
}

uint32_t welded_vertex_count(std::span<const uint32_t> representative) {
  uint32_t count = 0;
  for (uint32_t v = 0; v < representative.size(); ++v)
    count += representative[v] != v ? 1u : 0u;
  return count;
}

double bbox_diagonal(std::span<const Vec3> positions) {
  if (positions.empty())
    return 0.0;
  glm::dvec3 low(std::numeric_limits<double>::max());
  glm::dvec3 high(std::numeric_limits<double>::lowest());
  for (const Vec3 p : positions) {
    low = glm::min(low, glm::dvec3(p));
    high = glm::max(high, glm::dvec3(p));
  }
  return glm::length(high - low);
}

// ---------------------------------------------------------------- glTF skinned sequences

SkinnedSequence::SkinnedSequence(const io::Scene& scene, std::optional<uint32_t> animation,
                                 double fps, int32_t first, int32_t last)
    : scene_(scene), animation_(animation), fps_(fps), first_(first), last_(last) {
  if (scene.is_static())
    throw io::InputError(scene.source + ": the mesh has no skin (frames are measured per joint)");
  if (!(fps > 0.0) || !std::isfinite(fps) || last < first)
    throw std::invalid_argument("SkinnedSequence: needs fps > 0 and first <= last");
}

void SkinnedSequence::skin(uint32_t frame, std::span<Vec3> out) const {
  io::skin(scene_, animation_, static_cast<double>(first_ + static_cast<int32_t>(frame)) / fps_,
           out);
}

std::vector<glm::dmat3> SkinnedSequence::blended_linear(uint32_t frame) const {
  const double time = static_cast<double>(first_ + static_cast<int32_t>(frame)) / fps_;
  const std::vector<glm::mat4> world = io::node_world_transforms(scene_, animation_, time);
  const io::Skin& rig = *scene_.skin;
  std::vector<glm::dmat3> joint(rig.joints.size());
  for (size_t j = 0; j < rig.joints.size(); ++j)
    joint[j] = glm::dmat3(glm::dmat4(world.at(rig.joints[j])) * glm::dmat4(rig.inverse_bind[j]));
  const uint32_t influences = scene_.influences;
  std::vector<glm::dmat3> blended(scene_.vertex_count, glm::dmat3(0.0));
  for (uint32_t v = 0; v < scene_.vertex_count; ++v) {
    for (uint32_t i = 0; i < influences; ++i) {
      const double weight = scene_.joint_weights[size_t{v} * influences + i];
      if (weight != 0.0)
        blended[v] += weight * joint.at(scene_.joint_indices[size_t{v} * influences + i]);
    }
  }
  return blended;
}

void SkinnedSequence::reference(uint32_t frame, uint32_t key, std::span<glm::dmat3> out) const {
  const std::vector<glm::dmat3> now = blended_linear(frame);
  const std::vector<glm::dmat3> then = blended_linear(key);
  for (uint32_t v = 0; v < scene_.vertex_count; ++v) {
    const double det = glm::determinant(then[v]);
    out[v] = std::fabs(det) > 0.0 && std::isfinite(det)
                 ? polar_rotation(now[v] * glm::inverse(then[v]))
                 : glm::dmat3(1.0);
  }
}

std::vector<uint32_t> dominant_joints(const io::Scene& scene) {
  std::vector<uint32_t> dominant(scene.vertex_count, 0);
  const uint32_t influences = scene.influences;
  for (uint32_t v = 0; v < scene.vertex_count; ++v) {
    float best = -1.0f;
    for (uint32_t i = 0; i < influences; ++i) {
      const float weight = scene.joint_weights[size_t{v} * influences + i];
      if (weight > best) {
        best = weight;
        dominant[v] = scene.joint_indices[size_t{v} * influences + i];
      }
    }
  }
  return dominant;
}

std::string joint_name(const io::Scene& scene, uint32_t joint) {
  if (scene.skin && joint < scene.skin->joints.size()) {
    const uint32_t node = scene.skin->joints[joint];
    if (node < scene.nodes.size() && !scene.nodes[node].name.empty())
      return scene.nodes[node].name;
  }
  return "joint " + std::to_string(joint);
}

std::vector<uint64_t> skin_move_keys(const io::Scene& scene) {
  std::vector<uint64_t> keys(scene.vertex_count, 0);
  const uint32_t influences = scene.influences;
  std::vector<std::pair<uint16_t, float>> pairs;
  for (uint32_t v = 0; v < scene.vertex_count; ++v) {
    pairs.clear();
    for (uint32_t i = 0; i < influences; ++i) {
      const float weight = scene.joint_weights[size_t{v} * influences + i];
      if (weight != 0.0f)
        pairs.emplace_back(scene.joint_indices[size_t{v} * influences + i], weight);
    }
    std::sort(pairs.begin(), pairs.end());  // the slot order does not change the motion
    uint64_t hash = 0xcbf29ce484222325ull;
    for (const auto& [joint, weight] : pairs) {
      uint32_t bits = 0;
      static_assert(sizeof bits == sizeof weight);
      std::memcpy(&bits, &weight, sizeof bits);
      hash = splitmix64(hash ^ (uint64_t{joint} << 32 | bits));
    }
    keys[v] = hash;
  }
  return keys;
}

// ---------------------------------------------------------------- the measurement

FrameMeasurement measure_frames(const PoseSequence& poses, const FrameSource& frames,
                                std::span<const uint32_t> representative,
                                std::span<const uint32_t> key_frames) {
  const uint32_t n = poses.vertex_count();
  const uint32_t frame_count = poses.frame_count();
  if (representative.size() != n)
    throw std::invalid_argument("measure_frames: one weld representative per vertex is needed");
  for (const uint32_t key : key_frames)
    if (key >= frame_count)
      throw std::invalid_argument("measure_frames: key frame " + std::to_string(key) +
                                  " is past the sequence's " + std::to_string(frame_count) +
                                  " frames");
  for (const uint32_t rep : representative)
    if (rep >= n)
      throw std::invalid_argument("measure_frames: a weld representative is not a vertex");

  const auto& directions = offset_directions();
  const size_t series = key_frames.size() * directions.size();  // one per (key, direction)
  FrameMeasurement result;
  result.vertex_count = n;
  result.frame_count = frame_count;
  result.key_frames.assign(key_frames.begin(), key_frames.end());
  result.vertex_flip.resize(n);
  result.vertex_jump.resize(n);
  result.vertex_excess_jump.resize(n);
  for (uint32_t v = 0; v < n; ++v)
    result.vertex_flip[v].vertex = result.vertex_jump[v].vertex =
        result.vertex_excess_jump[v].vertex = v;
  result.welded_vertices = welded_vertex_count(representative);

  std::vector<Vec3> skinned(n);
  std::vector<TangentFrame> frame(n);
  // Per series s = key index * directions + direction, per vertex: the keyed world offset, the
  // stored tangent offset, and the world offset and reference of the previous frame.
  // `settled` is the world offset turned back by the reference (into the key frame's space):
  // consecutive settled offsets differ by the excess jump.
  std::vector<glm::dvec3> keyed(series * n), tangent(series * n), world(series * n),
      previous_world(series * n), reference_world(series * n), previous_reference(series * n),
      settled(series * n), previous_settled(series * n);
  for (size_t k = 0; k < key_frames.size(); ++k) {
    poses.skin(key_frames[k], skinned);
    frames(skinned, frame);
    for (size_t d = 0; d < directions.size(); ++d) {
      const size_t s = k * directions.size() + d;
      for (uint32_t v = 0; v < n; ++v) {
        keyed[s * n + v] = to_world(frame[representative[v]], directions[d].tangent);
        tangent[s * n + v] = to_tangent(frame[v], keyed[s * n + v]);
      }
    }
  }

  // Angles are compared by their cosines (cheap) and computed exactly (atan2) only for a
  // candidate that may beat the worst so far: the limits' counts come from the cosines.
  const double cos_flip_limit = std::cos(max_flip_degrees / degrees_per_radian);
  const double cos_aim = std::cos(aim_flip_degrees / degrees_per_radian);
  const double cos_jump_limit = std::cos(max_jump_degrees / degrees_per_radian);
  constexpr double slack = 1e-9;  // cosines within this of the worst get the exact angle
  // 2: nothing measured yet.
  std::vector<double> flip_cosine(n, 2.0), jump_cosine(n, 2.0), excess_cosine(n, 2.0);
  double turn_cosine = 2.0;
  // Over a limit: decided by the cosine, or by the exact angle when the cosine is too close to
  // the limit's to tell (offsets exactly perpendicular to their reference are common).
  auto over = [](double c, double cos_limit, double limit_degrees, const glm::dvec3& a,
                 const glm::dvec3& b) -> uint64_t {
    if (std::fabs(c - cos_limit) > 1e-12)
      return c < cos_limit ? 1u : 0u;
    return angle_degrees(a, b) > limit_degrees ? 1u : 0u;
  };
  auto track = [](double c, double& worst_cosine, Worst& worst, const Worst& candidate_where,
                  const glm::dvec3& a, const glm::dvec3& b) {
    if (!(c <= worst_cosine + slack))
      return;
    worst_cosine = std::min(worst_cosine, c);
    Worst candidate = candidate_where;
    candidate.degrees = angle_degrees(a, b);
    keep_worse(worst, candidate);
  };

  std::vector<glm::dmat3> rotation(n);
  for (uint32_t f = 0; f < frame_count; ++f) {
    poses.skin(f, skinned);
    frames(skinned, frame);
    for (size_t k = 0; k < key_frames.size(); ++k) {
      poses.reference(f, key_frames[k], rotation);
      for (size_t d = 0; d < directions.size(); ++d) {
        const size_t s = k * directions.size() + d;
        Worst where{0.0, 0, f, key_frames[k], static_cast<uint32_t>(d)};
        for (uint32_t v = 0; v < n; ++v) {
          const size_t i = s * n + v;
          where.vertex = v;
          world[i] = to_world(frame[v], tangent[i]);
          reference_world[i] = rotation[v] * keyed[i];
          settled[i] = glm::transpose(rotation[v]) * world[i];
          const double flip = cosine(world[i], reference_world[i]);
          ++result.samples;
          result.flips_over_limit +=
              over(flip, cos_flip_limit, max_flip_degrees, world[i], reference_world[i]);
          result.flips_over_aim +=
              over(flip, cos_aim, aim_flip_degrees, world[i], reference_world[i]);
          track(flip, flip_cosine[v], result.vertex_flip[v], where, world[i], reference_world[i]);
          if (f > 0) {
            const double jump = cosine(world[i], previous_world[i]);
            result.jumps_over_limit +=
                over(jump, cos_jump_limit, max_jump_degrees, world[i], previous_world[i]);
            track(jump, jump_cosine[v], result.vertex_jump[v], where, world[i], previous_world[i]);
            const double excess = cosine(settled[i], previous_settled[i]);
            result.excess_jumps_over_limit +=
                over(excess, cos_jump_limit, max_jump_degrees, settled[i], previous_settled[i]);
            track(excess, excess_cosine[v], result.vertex_excess_jump[v], where, settled[i],
                  previous_settled[i]);
            track(cosine(reference_world[i], previous_reference[i]), turn_cosine,
                  result.reference_turn, where, reference_world[i], previous_reference[i]);
          }
        }
        for (uint32_t v = 0; v < n; ++v) {
          const uint32_t rep = representative[v];
          if (rep == v)
            continue;
          const double gap = glm::length(world[s * n + v] - world[s * n + rep]);
          if (gap > result.weld_gap) {
            result.weld_gap = gap;
            result.weld_gap_vertex = v;
            result.weld_gap_frame = f;
          }
        }
      }
    }
    std::swap(world, previous_world);
    std::swap(reference_world, previous_reference);
    std::swap(settled, previous_settled);
  }
  for (uint32_t v = 0; v < n; ++v) {
    keep_worse(result.flip, result.vertex_flip[v]);
    keep_worse(result.jump, result.vertex_jump[v]);
    keep_worse(result.excess_jump, result.vertex_excess_jump[v]);
  }
  return result;
}

std::vector<Vec3> keyed_world_offsets(std::span<const TangentFrame> frames_at_key,
                                      std::span<const uint32_t> representative,
                                      const glm::dvec3& tangent, double length) {
  if (representative.size() != frames_at_key.size())
    throw std::invalid_argument("keyed_world_offsets: one representative per frame is needed");
  std::vector<Vec3> offsets(frames_at_key.size());
  for (size_t v = 0; v < offsets.size(); ++v)
    offsets[v] = Vec3(length * to_world(frames_at_key[representative[v]], tangent));
  return offsets;
}

Separation largest_separation(std::span<const Vec3> positions,
                              std::span<const uint32_t> representative) {
  Separation worst;
  for (uint32_t v = 0; v < positions.size(); ++v) {
    const uint32_t rep = representative[v];
    if (rep == v)
      continue;
    const double distance = glm::length(glm::dvec3(positions[v]) - glm::dvec3(positions[rep]));
    if (distance > worst.distance || !std::isfinite(distance))
      worst = Separation{
          std::isfinite(distance) ? distance : std::numeric_limits<double>::infinity(), v, rep};
  }
  return worst;
}

Separation largest_difference(std::span<const Vec3> a, std::span<const Vec3> b) {
  if (a.size() != b.size())
    throw std::invalid_argument("largest_difference: the arrays differ in size");
  Separation worst;
  for (uint32_t v = 0; v < a.size(); ++v) {
    const double distance = glm::length(glm::dvec3(a[v]) - glm::dvec3(b[v]));
    if (distance > worst.distance || !std::isfinite(distance))
      worst = Separation{
          std::isfinite(distance) ? distance : std::numeric_limits<double>::infinity(), v, v};
  }
  return worst;
}

std::vector<Vec3> perturbed(std::span<const Vec3> positions, double amount, uint64_t seed) {
  std::vector<Vec3> out(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    glm::dvec3 u;
    for (int c = 0; c < 3; ++c) {
      const uint64_t bits =
          splitmix64(seed ^ splitmix64(3 * uint64_t{v} + static_cast<uint64_t>(c)));
      u[c] = static_cast<double>(bits >> 11) * 0x1p-53 * 2.0 - 1.0;  // [-1, 1)
    }
    out[v] = Vec3(glm::dvec3(positions[v]) + amount * u);
  }
  return out;
}

std::vector<RegionWorst> worst_by_region(const FrameMeasurement& measurement,
                                         std::span<const uint32_t> region_of,
                                         uint32_t region_count) {
  if (region_of.size() != measurement.vertex_count)
    throw std::invalid_argument("worst_by_region: one region per vertex is needed");
  std::vector<RegionWorst> regions(region_count);
  for (uint32_t v = 0; v < measurement.vertex_count; ++v) {
    if (region_of[v] >= region_count)
      throw std::invalid_argument("worst_by_region: a region index is out of range");
    RegionWorst& region = regions[region_of[v]];
    if (region.vertices++ == 0) {
      region.flip = measurement.vertex_flip[v];
      region.jump = measurement.vertex_jump[v];
      region.excess_jump = measurement.vertex_excess_jump[v];
    } else {
      keep_worse(region.flip, measurement.vertex_flip[v]);
      keep_worse(region.jump, measurement.vertex_jump[v]);
      keep_worse(region.excess_jump, measurement.vertex_excess_jump[v]);
    }
  }
  return regions;
}

}  // namespace pa::host
