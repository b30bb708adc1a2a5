// The fit of a stack's post-skin offsets by pre-skin morph targets (private to src/export):
// what every exported frame needs, the targets and their per-frame weights. No glTF here.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <pointanim/deformer.hpp>
#include <pointanim/exporter.hpp>
#include <pointanim/io.hpp>

namespace pa::exporter::detail {

// One exported clip: an animation of the scene and its frames 0..last_frame.
struct Clip {
  uint32_t animation = 0;
  int32_t last_frame = 0;
};

// A morph target: its non-zero pre-skin deltas (float32, as the file stores them) and, per clip,
// one weight per frame.
struct Target {
  std::string name;
  std::vector<uint32_t> vertices;           // ascending scene vertex indices
  std::vector<glm::vec3> deltas;            // one per entry of vertices
  std::vector<std::vector<float>> weights;  // [clip][frame]
};

struct Fit {
  std::vector<Target> targets;  // key targets first (stack order, key order), then residuals
  Report report;                // everything but the file's fields
};

// Fits targets to the stack `layer` (bound to `scene`'s rest positions) over `clips` at `fps`,
// adding residual targets until every frame is within `tolerance` (nullopt: the default fraction
// of the size) and every key frame (a time key's frame, a frame at a pose key's pose) within
// key_frame_tolerance_fraction of the size. Pose layers are posed per frame as the reference
// host poses them for bake. With `layer_vertex_of` (one entry per scene vertex, every layer
// vertex among them; empty: the scene's vertices are the layer's) the layer is evaluated on its
// own mesh and each scene vertex shows its layer vertex's offset. Throws io::InputError for a
// tolerance or fps that is not positive and finite, or a pose layer's driver that is not a joint of
// the scene's skin.
Fit fit_morph_targets(const deformer::Layer& layer, const io::Scene& scene,
                      const std::vector<Clip>& clips, double fps, std::optional<double> tolerance,
                      std::span<const uint32_t> layer_vertex_of = {});

}  // namespace pa::exporter::detail
