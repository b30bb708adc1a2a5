// A loaded scene with its chosen animation and frame rate: skinned positions by frame number,
// cached for the frames a session revisits, and the default frame range of the spec.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <pointanim/io.hpp>

#include "plugin_handles.hpp"

namespace pa::host {

// An inclusive range of frames, first <= last, at most max_frame_count frames.
struct FrameRange {
  int32_t first = 0;
  int32_t last = 0;
  uint32_t count() const { return static_cast<uint32_t>(int64_t{last} - first + 1); }
};

// A bound on one run's length (2^24 frames: eight days at 24 fps), so counts fit the caches.
inline constexpr int64_t max_frame_count = int64_t{1} << 24;
// The most output one run holds in memory before writing it (positions of every frame).
inline constexpr uint64_t max_output_bytes = uint64_t{4} << 30;

// Parses "A:B" (integers, A <= B, at most max_frame_count frames); throws
// HostError(exit_bad_input) naming --frames otherwise.
FrameRange parse_frame_range(const std::string& text);

class AnimatedScene {
 public:
  // `animation`: an index or name from --animation (nullopt: animation 0 when the scene has
  // any, the rest pose when it has none). Throws io::InputError for an unknown animation.
  AnimatedScene(io::Scene scene, const std::optional<std::string>& animation, double fps);

  const io::Scene& scene() const { return scene_; }
  const std::string& source() const { return scene_.source; }
  uint32_t vertex_count() const { return scene_.vertex_count; }
  MeshDescription mesh() const;
  std::optional<uint32_t> animation() const { return animation_; }
  double fps() const { return fps_; }

  // Frame f is at time f / fps.
  double time_of(int32_t frame) const { return static_cast<double>(frame) / fps_; }
  // 0 .. floor(duration * fps + 1e-6) of the chosen animation (0..0 without one).
  FrameRange default_range() const;

  // Skinned (world-space) positions at `frame`, kept for later calls with the same frame.
  std::span<const Vec3> skinned_cached(int32_t frame);
  // Skinned positions at `frame` into `out`, from the cache when it holds that frame.
  void skin_into(int32_t frame, std::span<Vec3> out) const;
  // Gives `layer` the pose of this animation at `frame` (LayerHandle::set_pose).
  void pose_layer(const LayerHandle& layer, int32_t frame, const std::string& context) const;
  // The stack at `frame`: its pose there, then its displayed positions.
  void evaluate_layer(const LayerHandle& layer, int32_t frame, std::span<const Vec3> skinned,
                      std::span<Vec3> displayed, const std::string& context) const;

 private:
  io::Scene scene_;
  std::optional<uint32_t> animation_;
  double fps_;
  std::map<int32_t, std::vector<Vec3>> cache_;
};

}  // namespace pa::host
