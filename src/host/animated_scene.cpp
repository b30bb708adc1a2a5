// Frame numbers to skinned positions.
#include "animated_scene.hpp"

#include <algorithm>
#include <charconv>

#include "host_error.hpp"

namespace pa::host {

namespace {

std::optional<int32_t> parse_int(std::string_view text) {
  int32_t value = 0;
  const char* end = text.data() + text.size();
  const auto [where, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || where != end || text.empty())
    return std::nullopt;
  return value;
}

}  // namespace

FrameRange parse_frame_range(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return HostError(exit_bad_input, "--frames '" + text + "': " + why);
  };
  const size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw bad("expected A:B (two integer frames, A <= B)");
  const auto first = parse_int(std::string_view(text).substr(0, colon));
  const auto last = parse_int(std::string_view(text).substr(colon + 1));
  if (!first || !last)
    throw bad("expected A:B (two integer frames, A <= B)");
  if (*first > *last)
    throw bad("the first frame is after the last");
  if (int64_t{*last} - *first + 1 > max_frame_count) {
    throw bad("more than " + std::to_string(max_frame_count) + " frames");
  }
  return FrameRange{*first, *last};
}

AnimatedScene::AnimatedScene(io::Scene scene, const std::optional<std::string>& animation,
                             double fps)
    : scene_(std::move(scene)), fps_(fps) {
  if (animation.has_value() || !scene_.animations.empty()) {
    animation_ = io::find_animation(scene_, animation.value_or("0"));
  }
}

MeshDescription AnimatedScene::mesh() const {
  return MeshDescription{scene_.vertex_count, scene_.polygon_sizes, scene_.polygon_indices};
}

FrameRange AnimatedScene::default_range() const {
  return FrameRange{0, io::last_frame(scene_, animation_, fps_)};
}

std::span<const Vec3> AnimatedScene::skinned_cached(int32_t frame) {
  auto found = cache_.find(frame);
  if (found == cache_.end()) {
    std::vector<Vec3> positions(scene_.vertex_count);
    io::skin(scene_, animation_, time_of(frame), positions);
    found = cache_.emplace(frame, std::move(positions)).first;
  }
  return found->second;
}

void AnimatedScene::skin_into(int32_t frame, std::span<Vec3> out) const {
  const auto found = cache_.find(frame);
  if (found != cache_.end()) {
    std::copy(found->second.begin(), found->second.end(), out.begin());
  } else {
    io::skin(scene_, animation_, time_of(frame), out);
  }
}

void AnimatedScene::pose_layer(const LayerHandle& layer, int32_t frame,
                               const std::string& context) const {
  layer.set_pose(scene_, animation_, time_of(frame), context);
}

void AnimatedScene::evaluate_layer(const LayerHandle& layer, int32_t frame,
                                   std::span<const Vec3> skinned, std::span<Vec3> displayed,
                                   const std::string& context) const {
  pose_layer(layer, frame, context);
  layer.evaluate(frame, skinned, displayed, context);
}

}  // namespace pa::host
