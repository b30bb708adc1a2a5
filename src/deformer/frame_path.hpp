// Where a Layer gets its frames (private to pa::deformer; tests include it): `sparse` (the
// default) builds only the offset vertices' frames, relaxed on their region (a pass that would
// cover most of the mesh runs over all of it); `dense` builds every frame of the mesh first.
// Both give the same bits, which is what the tests that switch it check.
#pragma once

#include <cstdint>

#include <pointanim/deformer.hpp>

namespace pa::deformer::detail {

enum class FramePath : uint8_t { sparse = 0, dense = 1 };

struct LayerFramePath {
  // Makes `layer` take its frames by `path` from now on.
  static void set(Layer& layer, FramePath path) { layer.frame_path_ = static_cast<uint8_t>(path); }
  // The path `layer` takes its frames by.
  static FramePath get(const Layer& layer) { return static_cast<FramePath>(layer.frame_path_); }
};

}  // namespace pa::deformer::detail
