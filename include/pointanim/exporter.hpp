// Export of a layer stack to glTF morph targets (docs/export.md): the input glTF scene written
// back as .glb with, on its skinned mesh, morph targets whose POSITION deltas are pre-skin deltas
// and, per exported clip, a `weights` channel, so that any glTF viewer shows
// skin(rest + sum_t w_t(f) d_t) = what `pointanim bake` shows, within a tolerance at every frame.
// Used by the C ABI's pa_export_gltf (the plugin); knows nothing of hosts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <pointanim/deformer.hpp>

namespace pa::exporter {

// The default tolerance, as a fraction of the size (the largest bounding-box diagonal of the
// skinned mesh at an exported frame), and the bound every key frame is held to.
inline constexpr double default_tolerance_fraction = 1e-3;
inline constexpr double key_frame_tolerance_fraction = 1e-5;

struct Options {
  std::vector<uint32_t> animations;  // animation indices to export; empty: every animation
  double fps = 24.0;                 // frame f is at time f / fps, as for bake
  std::optional<double> tolerance;   // scene units (> 0, finite); nullopt: the default fraction
  // Empty: the layer is on the scene's mesh. Else, per scene vertex, the layer vertex it shows:
  // the layer lives on a host's mesh of which the scene's mesh holds split, renumbered copies
  // (Blender's glTF exporter splits vertices at UV seams and sharp edges). The layer is
  // evaluated on its own mesh with each vertex skinned as its first scene copy, and every copy
  // gets its layer vertex's offset; every layer vertex must have a copy.
  std::vector<uint32_t> layer_vertex_of;
};

// One exported clip: its frames 0..last_frame (bake's default range) and how close it came.
struct ClipReport {
  uint32_t animation = 0;
  std::string name;
  int32_t last_frame = 0;
  double max_error = 0.0;  // largest distance to bake over its frames and vertices
  int32_t worst_frame = 0;
  uint32_t worst_vertex = 0;
};

struct Report {
  uint32_t existing_targets = 0;  // morph targets the mesh already had (kept, first)
  uint32_t key_targets = 0;       // one per key of the stack's active layers (time or pose)
  uint32_t residual_targets = 0;  // added where the key targets' error was largest
  // Of those, targets stored twice so that every weight is in [0, 1] (players such as Blender
  // clamp weights): the negated copy takes a target's negative weights.
  uint32_t negated_copies = 0;
  uint32_t sparse_targets = 0;    // of the added ones, stored as sparse accessors
  uint32_t frames = 0;            // frames checked, summed over the clips
  uint32_t support_vertices = 0;  // vertices any added target moves
  // Vertices whose blended skin matrix is near-singular at some frame (a 180-degree elbow
  // blended half and half): there the pull-back is a regularised least-squares solve and some
  // post-skin offsets cannot be reached by any pre-skin delta (ascending, the first 100).
  uint32_t singular_vertices = 0;
  std::vector<uint32_t> singular_examples;
  uint64_t singular_samples = 0;  // (vertex, frame) pairs where it is near-singular
  double size = 0.0;
  double tolerance = 0.0;            // every frame, scene units
  double key_frame_tolerance = 0.0;  // key frames, scene units
  // The largest distance to bake over every frame and vertex, and where it is.
  double max_error = 0.0;
  uint32_t worst_clip = 0;  // index into clips
  int32_t worst_frame = 0;
  uint32_t worst_vertex = 0;
  // The same leaving out the near-singular (vertex, frame) pairs: what the tolerance holds.
  double max_regular_error = 0.0;
  double max_key_frame_error = 0.0;  // over the key frames, near-singular pairs left out
  bool step_weights = false;         // STEP samplers (every active layer steps), else LINEAR
  uint64_t file_bytes = 0;
  std::vector<ClipReport> clips;
  std::vector<std::string> notes;  // what was approximated or left as it was (never an error)
};

struct Result {
  std::vector<char> glb;
  Report report;
};

// Exports `layer` (bound to the scene's rest positions, as bake binds it) on the glTF scene at
// `scene_path`; throws io::InputError naming the file or option for bad input (not a skinned glTF,
// unreadable, a bad tolerance or fps, a pose layer driven by a joint the scene's skin lacks) and
// deformer::LayerError for a layer that does not fit it (topology_mismatch: another mesh;
// not_bound; invalid_argument: an animation index past the scene's, a vertex map of the wrong
// size, naming a vertex past the layer's or leaving a layer vertex without a copy).
Result export_gltf(const deformer::Layer& layer, const std::filesystem::path& scene_path,
                   const Options& options);

}  // namespace pa::exporter
