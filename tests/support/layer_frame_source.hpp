// The frames a deformer::Layer gives, as the FrameSource of pa::host's frame measurement (the
// fold sweep and the real-character checks measure the layer through it). Header only: the
// support library itself links neither the deformer nor the host code.
#pragma once

#include <span>
#include <vector>

#include <pointanim/deformer.hpp>

#include "frames_report.hpp"

namespace pa::test {

// A FrameSource that asks `layer` (which must outlive it) for its frames at each pose.
inline host::FrameSource layer_frames(const deformer::Layer& layer) {
  return [&layer, frames = std::vector<tangent_space::Frame>()](
             std::span<const host::Vec3> skinned, std::span<host::TangentFrame> out) mutable {
    frames.resize(skinned.size());
    layer.frames(skinned, frames);
    for (size_t v = 0; v < out.size(); ++v)
      out[v] = host::TangentFrame{frames[v].x, frames[v].y, frames[v].z};
  };
}

}  // namespace pa::test
