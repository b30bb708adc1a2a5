// Animation sampling (LINEAR with shortest-path slerp, STEP, CUBICSPLINE), node hierarchy
// evaluation, animation selection and the default frame range.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include <pointanim/io.hpp>

#include "node_transforms.hpp"

namespace pa::io {
namespace {

uint32_t channel_width(const Channel& channel) {
  return channel.path == Path::rotation ? 4u : 3u;
}

glm::dvec4 key_value(const Channel& channel, size_t key, size_t slot) {
  // slot: 0 = value (LINEAR/STEP); for CUBICSPLINE 0 = in-tangent, 1 = value, 2 = out-tangent.
  const uint32_t width = channel_width(channel);
  const size_t per_key = channel.interpolation == Interpolation::cubic_spline ? 3u : 1u;
  const float* v = channel.values.data() + (key * per_key + slot) * width;
  return {v[0], v[1], v[2], width == 4 ? v[3] : 0.0};
}

size_t value_slot(const Channel& channel) {
  return channel.interpolation == Interpolation::cubic_spline ? 1u : 0u;
}

glm::dvec4 normalized_quaternion(glm::dvec4 q) {
  const double length = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(length > 0.0))
    return {0.0, 0.0, 0.0, 1.0};  // a zero quaternion: identity, never NaN
  return q / length;
}

// Spherical interpolation on the shortest arc; nearly parallel quaternions fall back to a
// normalised lerp (the slerp formula divides by sin(angle)).
glm::dvec4 slerp(glm::dvec4 a, glm::dvec4 b, double s) {
  a = normalized_quaternion(a);
  b = normalized_quaternion(b);
  double cosine = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (cosine < 0.0) {
    b = -b;
    cosine = -cosine;
  }
  if (cosine > 0.9995)
    return normalized_quaternion(a + (b - a) * s);
  const double angle = std::acos(std::min(cosine, 1.0));
  const double sine = std::sin(angle);
  return normalized_quaternion(a * (std::sin((1.0 - s) * angle) / sine) +
                               b * (std::sin(s * angle) / sine));
}

glm::dmat4 trs_matrix(glm::dvec3 t, glm::dvec4 q_xyzw, glm::dvec3 s) {
  const glm::dvec4 q = normalized_quaternion(q_xyzw);
  const glm::dquat rotation(q.w, q.x, q.y, q.z);
  glm::dmat4 m = glm::mat4_cast(rotation);
  m[0] *= s.x;
  m[1] *= s.y;
  m[2] *= s.z;
  m[3] = glm::dvec4(t, 1.0);
  return m;
}

bool parse_index(const std::string& text, uint64_t& value) {
  if (text.empty() ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

glm::dvec4 sample_channel(const Channel& channel, double time) {
  const size_t keys = channel.times.size();
  if (keys == 0)
    throw std::invalid_argument("sample_channel: channel without keys");
  const bool rotation = channel.path == Path::rotation;
  auto finish = [&](glm::dvec4 v) { return rotation ? normalized_quaternion(v) : v; };

  // Clamp outside the key range; exactly at a key time, that key's value.
  if (!(time > channel.times.front()))
    return finish(key_value(channel, 0, value_slot(channel)));
  if (time >= channel.times.back())
    return finish(key_value(channel, keys - 1, value_slot(channel)));

  // Interval [k, k+1] with times[k] <= time < times[k+1], compared in double (equal key times
  // give an empty interval that no time falls into: the later key wins).
  const auto upper =
      std::upper_bound(channel.times.begin(), channel.times.end(), time,
                       [](double t, float key) { return t < static_cast<double>(key); });
  const size_t k = static_cast<size_t>(upper - channel.times.begin()) - 1;
  const double t0 = channel.times[k];
  const double interval = static_cast<double>(channel.times[k + 1]) - t0;
  const double s = (time - t0) / interval;

  switch (channel.interpolation) {
    case Interpolation::step:
      return finish(key_value(channel, k, 0));
    case Interpolation::linear: {
      const glm::dvec4 a = key_value(channel, k, 0);
      const glm::dvec4 b = key_value(channel, k + 1, 0);
      return rotation ? slerp(a, b, s) : a + (b - a) * s;
    }
    case Interpolation::cubic_spline: {
      // glTF 2.0 Appendix C: tangents are scaled by the key interval.
      const glm::dvec4 v0 = key_value(channel, k, 1);
      const glm::dvec4 out0 = key_value(channel, k, 2);
      const glm::dvec4 in1 = key_value(channel, k + 1, 0);
      const glm::dvec4 v1 = key_value(channel, k + 1, 1);
      const double s2 = s * s;
      const double s3 = s2 * s;
      const glm::dvec4 value = (2.0 * s3 - 3.0 * s2 + 1.0) * v0 +
                               interval * (s3 - 2.0 * s2 + s) * out0 + (-2.0 * s3 + 3.0 * s2) * v1 +
                               interval * (s3 - s2) * in1;
      return finish(value);
    }
  }
  return finish(key_value(channel, k, value_slot(channel)));
}

namespace detail {

std::vector<glm::dmat4> node_world_transforms_double(const Scene& scene,
                                                     std::optional<uint32_t> animation,
                                                     double time) {
  if (animation && *animation >= scene.animations.size())
    throw std::out_of_range("node_world_transforms: animation " + std::to_string(*animation) +
                            " of " + std::to_string(scene.animations.size()));
  if (!std::isfinite(time))
    throw std::invalid_argument("node_world_transforms: time is not finite");
  const size_t n = scene.nodes.size();

  // Local TRS, then the animated channels override their property (a later channel on the same
  // property wins).
  std::vector<glm::dvec3> translation(n), scale(n);
  std::vector<glm::dvec4> rotation(n);
  for (size_t i = 0; i < n; ++i) {
    const Node& node = scene.nodes[i];
    translation[i] = node.translation;
    rotation[i] = {node.rotation.x, node.rotation.y, node.rotation.z, node.rotation.w};
    scale[i] = node.scale;
  }
  std::vector<uint8_t> animated(n, 0);
  if (animation) {
    for (const Channel& channel : scene.animations[*animation].channels) {
      if (channel.node >= n)
        throw std::out_of_range("node_world_transforms: channel targets a missing node");
      const glm::dvec4 v = sample_channel(channel, time);
      animated[channel.node] = 1;
      switch (channel.path) {
        case Path::translation:
          translation[channel.node] = glm::dvec3(v);
          break;
        case Path::rotation:
          rotation[channel.node] = v;
          break;
        case Path::scale:
          scale[channel.node] = glm::dvec3(v);
          break;
      }
    }
  }

  // Parents before children: breadth-first from the roots, in index order (the loader has
  // rejected cycles and nodes with two parents).
  std::vector<glm::dmat4> world(n, glm::dmat4(1.0));
  std::vector<uint32_t> order;
  order.reserve(n);
  for (uint32_t i = 0; i < n; ++i)
    if (scene.nodes[i].parent < 0)
      order.push_back(i);
  for (size_t head = 0; head < order.size(); ++head)
    for (const uint32_t child : scene.nodes[order[head]].children)
      order.push_back(child);
  if (order.size() != n)
    throw std::logic_error("node_world_transforms: the node hierarchy is not a forest");

  for (const uint32_t i : order) {
    const Node& node = scene.nodes[i];
    const glm::dmat4 local = node.matrix && !animated[i]
                                 ? glm::dmat4(*node.matrix)
                                 : trs_matrix(translation[i], rotation[i], scale[i]);
    world[i] = node.parent < 0 ? local : world[static_cast<size_t>(node.parent)] * local;
  }
  return world;
}

}  // namespace detail

std::vector<glm::mat4> node_world_transforms(const Scene& scene, std::optional<uint32_t> animation,
                                             double time) {
  const std::vector<glm::dmat4> world =
      detail::node_world_transforms_double(scene, animation, time);
  return {world.begin(), world.end()};
}

glm::dvec4 rotation_from_rest(const Scene& scene, uint32_t node, std::optional<uint32_t> animation,
                              double time) {
  if (node >= scene.nodes.size())
    throw std::out_of_range("rotation_from_rest: node " + std::to_string(node) + " of " +
                            std::to_string(scene.nodes.size()));
  const glm::quat& stored = scene.nodes[node].rotation;
  const glm::dquat rest(stored.w, stored.x, stored.y, stored.z);
  glm::dquat now = rest;
  if (animation) {
    // The last channel on the rotation wins, as in node_world_transforms.
    for (const Channel& channel : scene.animations.at(*animation).channels) {
      if (channel.node == node && channel.path == Path::rotation) {
        const glm::dvec4 v = sample_channel(channel, time);
        now = glm::dquat(v.w, v.x, v.y, v.z);
      }
    }
  }
  const glm::dquat relative = glm::normalize(glm::inverse(glm::normalize(rest)) * now);
  return {relative.x, relative.y, relative.z, relative.w};
}

std::optional<uint32_t> find_skin_joint(const Scene& scene, std::string_view name) {
  if (!scene.skin)
    return std::nullopt;
  for (const uint32_t joint : scene.skin->joints)
    if (joint < scene.nodes.size() && scene.nodes[joint].name == name)
      return joint;
  return std::nullopt;
}

uint32_t find_animation(const Scene& scene, const std::string& index_or_name) {
  auto choices = [&] {
    if (scene.animations.empty())
      return std::string("the scene has no animations");
    std::string list = "choices:";
    for (size_t i = 0; i < scene.animations.size(); ++i)
      list += (i ? ", " : " ") + std::to_string(i) + " \"" + scene.animations[i].name + "\"";
    return list;
  };
  uint64_t index = 0;
  if (parse_index(index_or_name, index)) {
    if (index < scene.animations.size())
      return static_cast<uint32_t>(index);
    throw InputError(scene.source + ": no animation " + index_or_name + " (" + choices() + ")");
  }
  for (size_t i = 0; i < scene.animations.size(); ++i)
    if (scene.animations[i].name == index_or_name)
      return static_cast<uint32_t>(i);
  throw InputError(scene.source + ": no animation named \"" + index_or_name + "\" (" + choices() +
                   ")");
}

int32_t last_frame(const Scene& scene, std::optional<uint32_t> animation, double fps) {
  if (!std::isfinite(fps) || fps <= 0.0)
    throw InputError("fps must be a positive finite number, got " + std::to_string(fps));
  if (!animation)
    return 0;
  if (*animation >= scene.animations.size())
    throw std::out_of_range("last_frame: animation " + std::to_string(*animation) + " of " +
                            std::to_string(scene.animations.size()));
  const double frames =
      std::floor(static_cast<double>(scene.animations[*animation].end_time) * fps + 1e-6);
  if (frames < 0.0)
    return 0;
  if (frames > std::numeric_limits<int32_t>::max())
    throw InputError(scene.source + ": animation " + std::to_string(*animation) +
                     " is too long for " + std::to_string(fps) + " fps");
  return static_cast<int32_t>(frames);
}

}  // namespace pa::io
