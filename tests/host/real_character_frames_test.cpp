// Issue 13 on real characters: sample_scenes/Fox (every face unwelded; clips Survey, Walk and Run)
// and sample_scenes/CesiumMan (a welded body whose head is small pieces), skinned by pa::io at
// 24 fps over each clip's default range, with the layer's own frames (pa::deformer::Layer).
//
// What must hold (the limits, pa::host::max_*):
// - unit offsets along the frame's z, x and diagonal, keyed at frame 0 at every vertex, never
//   turn more than 90 degrees from the reference (the polar rotation of the vertex's blended
//   skinning matrix B(f) B(0)^-1) and never jump more than 25 degrees between consecutive frames
//   beyond what the reference itself turns between them (the excess jump). The raw jump is
//   printed too but cannot be the test here: the Fox's front paws turn up to 54 degrees from one
//   frame to the next in Walk and Run at 24 fps (RealCharacterOracle prints it), so even a
//   perfect frame jumps that much;
// - no crack: vertices that share a rest position and their skinning (weld groups), keyed as one
//   point by a stroke at frame 0, stay within 1e-6 of the size (bounding-box diagonal at frame 0)
//   of each other at every frame;
// - continuity: perturbing the skinned positions by 1e-7 of the size (pa::host::perturbed) moves
//   no displayed position by more than 1e-5 of it.
// The strokes are 2 % of the size long (as `pointanim bench`'s synthetic layer). An ideal frame
// (the reference applied to the frame-0 frame) passes: RealCharacterOracle. Label `frames`.
#include <cstdio>
#include <cstring>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/deformer.hpp>
#include <pointanim/io.hpp>

#include "frames_report.hpp"
#include "layer_frame_source.hpp"

namespace {

using pa::deformer::Layer;
using pa::deformer::WorldEdit;
using pa::host::FrameMeasurement;
using pa::host::FrameSource;
using pa::host::SkinnedSequence;
using pa::host::TangentFrame;
using pa::host::Vec3;
using pa::test::layer_frames;

constexpr double fps = 24.0;
constexpr double stroke_fraction = 0.02;  // of the size

struct Clip {
  const char* scene;  // under sample_scenes/
  uint32_t animation;
  const char* name;  // for test names and the table
};

void PrintTo(const Clip& clip, std::ostream* out) {
  *out << clip.name;
}

std::vector<Clip> clips() {
  return {Clip{"Fox/Fox.glb", 0, "fox_survey"}, Clip{"Fox/Fox.glb", 1, "fox_walk"},
          Clip{"Fox/Fox.glb", 2, "fox_run"}, Clip{"CesiumMan/CesiumMan.glb", 0, "cesiumman"}};
}

std::string param_name(const ::testing::TestParamInfo<Clip>& info) {
  return info.param.name;
}

// A scene, its clip's poses, its layer and its weld groups.
struct Character {
  explicit Character(const Clip& clip)
      : scene(pa::io::load_scene(std::string(PA_SOURCE_DIR "/sample_scenes/") + clip.scene)),
        poses(scene, clip.animation, fps, 0, pa::io::last_frame(scene, clip.animation, fps)),
        topology(pa::mesh::make_topology(scene.vertex_count, scene.polygon_sizes,
                                         scene.polygon_indices)),
        welded(
            pa::host::weld_representatives(scene.rest_positions, pa::host::skin_move_keys(scene))) {
    std::vector<Vec3> first(scene.vertex_count);
    poses.skin(0, first);
    size = pa::host::bbox_diagonal(first);
  }
  Layer bound_layer() const {
    Layer layer(topology);
    // As the reference host binds: with the skin as the fold guard's hint.
    const pa::io::SkinHint skin = pa::io::skin_hint(scene);
    layer.set_skin_hint(skin.influences, skin.joints, skin.weights);
    layer.bind(scene.rest_positions);
    return layer;
  }

  pa::io::Scene scene;
  SkinnedSequence poses;
  pa::mesh::Topology topology;
  std::vector<uint32_t> welded;
  double size = 0.0;
};

// A layer keyed at frame 0 with a stroke of 2 % of the size along `tangent` of each weld group's
// representative frame (the same world offset for all vertices of a group).
Layer stroked_layer(const Character& c, const glm::dvec3& tangent) {
  Layer layer = c.bound_layer();
  const uint32_t n = c.scene.vertex_count;
  std::vector<Vec3> skinned(n);
  std::vector<TangentFrame> frames(n);
  c.poses.skin(0, skinned);
  layer_frames(layer)(skinned, frames);
  const std::vector<Vec3> offsets =
      pa::host::keyed_world_offsets(frames, c.welded, tangent, stroke_fraction * c.size);
  WorldEdit edit{0, std::vector<uint32_t>(n), std::vector<Vec3>(n)};
  std::iota(edit.vertices.begin(), edit.vertices.end(), 0u);
  for (uint32_t v = 0; v < n; ++v)
    edit.displayed[v] = skinned[v] + offsets[v];
  layer.apply_edit(edit, skinned);
  return layer;
}

std::string where(const pa::host::Worst& worst) {
  char text[96];
  std::snprintf(text, sizeof text, "%6.1f deg at vertex %u, frame %u (%s)", worst.degrees,
                worst.vertex, worst.frame,
                std::string(pa::host::offset_directions()[worst.direction].name).c_str());
  return text;
}

class RealCharacter : public ::testing::TestWithParam<Clip> {};

// The clip's frame measurement (measured once per clip: two tests read it).
const FrameMeasurement& measurement(const Clip& clip) {
  static std::vector<std::pair<std::string, FrameMeasurement>> measured;
  for (const auto& [name, m] : measured)
    if (name == clip.name)
      return m;
  const Character c(clip);
  const Layer layer = c.bound_layer();
  const uint32_t keys[] = {0};
  measured.emplace_back(clip.name,
                        pa::host::measure_frames(c.poses, layer_frames(layer), c.welded, keys));
  return measured.back().second;
}

TEST_P(RealCharacter, OffsetsDoNotFlip) {
  const FrameMeasurement& m = measurement(GetParam());
  const uint64_t pairs = m.samples - uint64_t{m.vertex_count} * pa::host::offset_direction_count;
  std::printf(
      "%-11s %4u vertices x %3u frames: flip %s; excess jump %s; raw jump %s; %.1f %% "
      "of frame pairs jump over 25 deg beyond the skeleton (%.1f %% raw), %.2f %% of "
      "samples flip over 90; the skeleton turns at most %.1f deg per frame\n",
      GetParam().name, m.vertex_count, m.frame_count, where(m.flip).c_str(),
      where(m.excess_jump).c_str(), where(m.jump).c_str(),
      100.0 * static_cast<double>(m.excess_jumps_over_limit) / pairs,
      100.0 * static_cast<double>(m.jumps_over_limit) / pairs,
      100.0 * static_cast<double>(m.flips_over_limit) / m.samples, m.reference_turn.degrees);
  EXPECT_LE(m.flip.degrees, pa::host::max_flip_degrees) << where(m.flip);
}

// Apart from the flips (above) because Fox Walk and Run and CesiumMan still jump by 33-39
// degrees beyond the skeleton (docs/frame-checks.md): this one alone carries the label `frames`
// (tests/host/CMakeLists.txt), out of the default verdict while issue 13 is open.
TEST_P(RealCharacter, OffsetsDoNotJumpBeyondTheSkeleton) {
  const FrameMeasurement& m = measurement(GetParam());
  std::printf("%-11s excess jump %s\n", GetParam().name, where(m.excess_jump).c_str());
  EXPECT_LE(m.excess_jump.degrees, pa::host::max_jump_degrees) << where(m.excess_jump);
}

TEST_P(RealCharacter, CoLocatedVerticesNeverSeparate) {
  const Character c(GetParam());
  const uint32_t n = c.scene.vertex_count;
  const std::vector<uint32_t> by_position = pa::host::weld_representatives(c.scene.rest_positions);
  std::printf(
      "%-11s %u vertices share a rest position with a lower one; %u of them also their "
      "skinning (checked), %u not (they may part)\n",
      GetParam().name, pa::host::welded_vertex_count(by_position),
      pa::host::welded_vertex_count(c.welded),
      pa::host::welded_vertex_count(by_position) - pa::host::welded_vertex_count(c.welded));
  ASSERT_GT(pa::host::welded_vertex_count(c.welded), 0u);
  const double limit = pa::host::max_crack_fraction * c.size;
  std::vector<Vec3> skinned(n), displayed(n);
  for (const pa::host::OffsetDirection& direction : pa::host::offset_directions()) {
    const Layer layer = stroked_layer(c, direction.tangent);
    pa::host::Separation worst;
    uint32_t worst_frame = 0;
    for (uint32_t f = 0; f < c.poses.frame_count(); ++f) {
      c.poses.skin(f, skinned);
      layer.evaluate(f, skinned, displayed);
      const pa::host::Separation s = pa::host::largest_separation(displayed, c.welded);
      if (s.distance > worst.distance) {
        worst = s;
        worst_frame = f;
      }
    }
    std::printf(
        "%-11s stroke along %-8s: widest crack %.3g of the size (vertices %u and %u, "
        "frame %u)\n",
        GetParam().name, std::string(direction.name).c_str(), worst.distance / c.size, worst.vertex,
        worst.other, worst_frame);
    EXPECT_LE(worst.distance, limit) << direction.name << ": vertices " << worst.vertex << " and "
                                     << worst.other << " at frame " << worst_frame;
  }
}

TEST_P(RealCharacter, DisplayedPositionsAreContinuousInTheSkinnedOnes) {
  const Character c(GetParam());
  const uint32_t n = c.scene.vertex_count;
  const Layer layer = stroked_layer(c, pa::host::offset_directions()[2].tangent);
  std::vector<Vec3> skinned(n), displayed(n), displayed_perturbed(n);
  pa::host::Separation worst;
  uint32_t worst_frame = 0;
  uint32_t vertices_over = 0;  // summed over frames
  const double limit = pa::host::max_continuity_fraction * c.size;
  for (uint32_t f = 0; f < c.poses.frame_count(); ++f) {
    c.poses.skin(f, skinned);
    const std::vector<Vec3> noisy =
        pa::host::perturbed(skinned, pa::host::perturbation_fraction * c.size, 1000 + f);
    layer.evaluate(f, skinned, displayed);
    layer.evaluate(f, noisy, displayed_perturbed);
    for (uint32_t v = 0; v < n; ++v)
      vertices_over +=
          glm::length(glm::dvec3(displayed[v]) - glm::dvec3(displayed_perturbed[v])) > limit;
    const pa::host::Separation s = pa::host::largest_difference(displayed, displayed_perturbed);
    if (s.distance > worst.distance) {
      worst = s;
      worst_frame = f;
    }
  }
  std::printf(
      "%-11s noise of 1e-7 of the size moves a displayed vertex by up to %.3g of it "
      "(vertex %u, frame %u); %u vertex-frames over 1e-5\n",
      GetParam().name, worst.distance / c.size, worst.vertex, worst_frame, vertices_over);
  EXPECT_LE(worst.distance, limit) << "vertex " << worst.vertex << " at frame " << worst_frame;
}

INSTANTIATE_TEST_SUITE_P(SampleScenes, RealCharacter, ::testing::ValuesIn(clips()), param_name);

// The limits can be met on these clips: frames that turn with the reference (applied to the
// layer's frame-0 frames) neither flip nor jump beyond the skeleton (their raw jump is the
// skeleton's own turn, printed).
class RealCharacterOracle : public ::testing::TestWithParam<Clip> {};

TEST_P(RealCharacterOracle, IdealFramesPass) {
  const Character c(GetParam());
  const Layer layer = c.bound_layer();
  const uint32_t n = c.scene.vertex_count;
  std::vector<std::vector<Vec3>> posed(c.poses.frame_count(), std::vector<Vec3>(n));
  for (uint32_t f = 0; f < c.poses.frame_count(); ++f)
    c.poses.skin(f, posed[f]);
  std::vector<TangentFrame> first(n);
  layer_frames(layer)(posed[0], first);
  const FrameSource ideal = [&](std::span<const Vec3> skinned, std::span<TangentFrame> out) {
    uint32_t frame = 0;  // the first frame with exactly these positions
    while (frame < posed.size() &&
           std::memcmp(posed[frame].data(), skinned.data(), n * sizeof(Vec3)) != 0)
      ++frame;
    ASSERT_LT(frame, posed.size());
    std::vector<glm::dmat3> turn(n);
    c.poses.reference(frame, 0, turn);
    for (uint32_t v = 0; v < n; ++v)
      out[v] = TangentFrame{Vec3(turn[v] * glm::dvec3(first[v].x)),
                            Vec3(turn[v] * glm::dvec3(first[v].y)),
                            Vec3(turn[v] * glm::dvec3(first[v].z))};
  };
  const uint32_t keys[] = {0};
  const FrameMeasurement m = pa::host::measure_frames(c.poses, ideal, c.welded, keys);
  std::printf("ideal frames, %-11s flip %s; excess jump %s; raw jump %s\n", GetParam().name,
              where(m.flip).c_str(), where(m.excess_jump).c_str(), where(m.jump).c_str());
  EXPECT_LE(m.flip.degrees, 1e-3);
  EXPECT_LE(m.excess_jump.degrees, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(SampleScenes, RealCharacterOracle, ::testing::ValuesIn(clips()),
                         param_name);

}  // namespace
