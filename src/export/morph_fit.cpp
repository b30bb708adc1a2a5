// Pre-skin morph targets for post-skin offsets. Linear blend skinning is linear in the rest
// position, so a pre-skin delta d shows as A_v(f) d after skinning (A_v: the linear part of the
// vertex's blended joint matrix); the exact pre-skin delta at frame f is A_v(f)^-1 (bake - skin).
// One target per key starts the fit (its weight the key's interpolation basis times the layer's
// weight, or for a pose layer the key's RBF coefficient at the frame's pose times the weight);
// because the offset lives in the deformed tangent frame, a key's pre-skin delta changes from
// frame to frame, and residual targets take up that difference where it is largest.
#include "morph_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include <glm/mat3x3.hpp>

namespace pa::exporter::detail {
namespace {

using deformer::Quat;
using glm::dmat3;
using glm::dvec3;

constexpr uint32_t no_slot = 0xFFFFFFFFu;
// |det A| below this fraction of a rotation-and-uniform-scale matrix of the same norm's: the
// matrix squashes some direction by about a million and its inverse is not trusted.
constexpr double singular_ratio = 1e-6;
constexpr size_t singular_examples = 100;

double frobenius(const dmat3& a) {
  double sum = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      sum += a[c][r] * a[c][r];
  return std::sqrt(sum);
}

// The pre-skin delta that skins to `post`; `singular` when A was near-singular and the delta is
// the regularised least-squares one instead.
dvec3 pull_back(const dmat3& a, const dvec3& post, bool& singular) {
  const double norm = frobenius(a);
  const double scale = norm / std::sqrt(3.0);
  if (norm > 0.0 && std::abs(glm::determinant(a)) > singular_ratio * scale * scale * scale) {
    singular = false;
    return glm::inverse(a) * post;
  }
  singular = true;
  const dmat3 at = glm::transpose(a);
  dmat3 normal = at * a;
  const double lambda = 1e-12 * std::max(norm * norm, 1e-300);
  for (int i = 0; i < 3; ++i)
    normal[i][i] += lambda;
  return glm::inverse(normal) * (at * post);
}

// The spectral norm of A (the most it stretches a delta): sqrt of the largest eigenvalue of
// A^T A, by the closed form for symmetric 3x3 matrices.
double spectral_norm(const dmat3& a) {
  const dmat3 m = glm::transpose(a) * a;
  const double p1 = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
  const double q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
  double largest = 0.0;
  if (p1 == 0.0) {
    largest = std::max({m[0][0], m[1][1], m[2][2]});
  } else {
    const double p2 = (m[0][0] - q) * (m[0][0] - q) + (m[1][1] - q) * (m[1][1] - q) +
                      (m[2][2] - q) * (m[2][2] - q) + 2.0 * p1;
    const double p = std::sqrt(p2 / 6.0);
    dmat3 b = m;
    for (int i = 0; i < 3; ++i)
      b[i][i] -= q;
    b *= 1.0 / p;
    const double r = std::clamp(glm::determinant(b) / 2.0, -1.0, 1.0);
    largest = q + 2.0 * p * std::cos(std::acos(r) / 3.0);
  }
  return std::sqrt(std::max(largest, 0.0));
}

// One exported frame: its clip, its frame number and the bound it is held to.
struct FrameSlot {
  size_t clip = 0;
  int32_t frame = 0;
  bool key_frame = false;
  double tolerance = 0.0;
};

std::optional<uint32_t> animation_of(const io::Scene& scene, const Clip& clip) {
  if (scene.animations.empty())
    return std::nullopt;
  return clip.animation;
}

class MorphFitter {
 public:
  MorphFitter(const deformer::Layer& layer, const io::Scene& scene, const std::vector<Clip>& clips,
              double fps, std::span<const uint32_t> layer_vertex_of)
      : layer_(layer), scene_(scene), clips_(clips), fps_(fps), layer_vertex_of_(layer_vertex_of) {
    if (!mapped())
      return;
    // Every layer vertex has at least one scene copy (export_gltf checks it): its scene copies,
    // ascending, and the first of them, whose skinned position the layer is evaluated with.
    const uint32_t n = layer_.vertex_count();
    copy_offsets_.assign(size_t{n} + 1, 0);
    for (const uint32_t u : layer_vertex_of_)
      ++copy_offsets_[size_t{u} + 1];
    for (uint32_t u = 0; u < n; ++u)
      copy_offsets_[size_t{u} + 1] += copy_offsets_[u];
    copies_.resize(layer_vertex_of_.size());
    std::vector<uint32_t> next(copy_offsets_.begin(), copy_offsets_.end() - 1);
    for (uint32_t v = 0; v < layer_vertex_of_.size(); ++v)
      copies_[next[layer_vertex_of_[v]]++] = v;
  }

  Fit run(std::optional<double> tolerance) {
    collect_layers();
    collect_frames();
    collect_poses();
    evaluate_frames();
    report_.tolerance = tolerance.value_or(default_tolerance_fraction * report_.size);
    report_.key_frame_tolerance = key_frame_tolerance_fraction * report_.size;
    if (!(report_.tolerance > 0.0) || !std::isfinite(report_.tolerance))
      report_.tolerance = report_.key_frame_tolerance = 0.0;  // a mesh of size 0: exact only
    for (FrameSlot& slot : frames_)
      slot.tolerance = slot.key_frame ? std::min(report_.tolerance, report_.key_frame_tolerance)
                                      : report_.tolerance;
    build_support();
    pull_back_frames();
    add_key_targets();
    add_residual_targets();
    keep_weights_in_unit_range();
    measure();
    return Fit{std::move(targets_), std::move(report_)};
  }

 private:
  // The layers that show (active, with keys), the frames of time layers' keys and the nodes of
  // every pose layer's drivers (in the order of the stack's pose, as the host gives it to bake).
  void collect_layers() {
    bool every_layer_steps = true;
    for (size_t l = 0; l < layer_.layer_count(); ++l) {
      const deformer::StackLayer& stacked = layer_.stack_layer(l);
      switch (stacked.driver) {
        case deformer::Driver::time:
          for (const spline::Key& key : stacked.track.keys())
            key_frames_.push_back(key.frame);
          break;
        case deformer::Driver::pose:
          for (const std::string& joint : stacked.drivers)
            driver_nodes_.push_back(driver_node(stacked, joint));
          break;
      }
      if (!layer_.is_active(l) || stacked.track.empty())
        continue;
      shown_.push_back(l);
      // A pose layer's weights follow the pose, which moves between frames: never STEP.
      every_layer_steps = every_layer_steps && !stacked.is_pose_driven() &&
                          stacked.interpolation == spline::Interpolation::step;
    }
    report_.step_weights = !shown_.empty() && every_layer_steps;
    std::sort(key_frames_.begin(), key_frames_.end());
  }

  uint32_t driver_node(const deformer::StackLayer& stacked, const std::string& joint) const {
    if (const std::optional<uint32_t> node = io::find_skin_joint(scene_, joint))
      return *node;
    std::string joints;
    if (scene_.skin)
      for (const uint32_t j : scene_.skin->joints)
        if (j < scene_.nodes.size())
          joints += (joints.empty() ? "" : ", ") + scene_.nodes[j].name;
    throw io::InputError(scene_.source + ": layer '" + stacked.name + "' is driven by '" + joint +
                         "', which is not a joint of its skin (joints: " + joints + ")");
  }

  void collect_frames() {
    for (size_t c = 0; c < clips_.size(); ++c)
      for (int32_t f = 0; f <= clips_[c].last_frame; ++f)
        frames_.push_back(
            {c, f, std::binary_search(key_frames_.begin(), key_frames_.end(), f), 0.0});
    report_.frames = static_cast<uint32_t>(frames_.size());
  }

  // The stack's pose at every exported frame, as the reference host gives it to bake: each
  // driver's rotation relative to its rest (io::rotation_from_rest) rounded to float32. A frame
  // whose pose is within pose_match_distance of a shown pose key's (where a stroke would edit
  // that key) is a key frame: the clip reaches the key's pose there.
  void collect_poses() {
    const size_t p = driver_nodes_.size();
    poses_.assign(frames_.size() * p, Quat(1.0f, 0.0f, 0.0f, 0.0f));
    for (size_t i = 0; i < frames_.size(); ++i)
      for (size_t d = 0; d < p; ++d) {
        const glm::dvec4 r = io::rotation_from_rest(scene_, driver_nodes_[d],
                                                    animation_of(scene_, clips_[frames_[i].clip]),
                                                    time_of(frames_[i].frame));
        poses_[i * p + d] = Quat(static_cast<float>(r.w), static_cast<float>(r.x),
                                 static_cast<float>(r.y), static_cast<float>(r.z));
      }
    for (const size_t l : shown_) {
      const deformer::StackLayer& stacked = layer_.stack_layer(l);
      if (!stacked.is_pose_driven())
        continue;
      for (size_t k = 0; k < stacked.track.keys().size(); ++k)
        for (size_t i = 0; i < frames_.size(); ++i)
          if (deformer::pose_distance(layer_pose(i, l), stacked.key_pose(k)) <=
              deformer::pose_match_distance)
            frames_[i].key_frame = true;
    }
  }

  std::span<const Quat> stack_pose(size_t slot) const {
    const size_t p = driver_nodes_.size();
    return std::span<const Quat>(poses_).subspan(slot * p, p);
  }

  // Layer l's part of the stack's pose at a frame (its drivers' rotations).
  std::span<const Quat> layer_pose(size_t slot, size_t l) const {
    return stack_pose(slot).subspan(layer_.pose_offset(l), layer_.stack_layer(l).drivers.size());
  }

  double time_of(int32_t frame) const { return static_cast<double>(frame) / fps_; }

  // With a vertex map the layer lives on another numbering of the mesh (a host's mesh, of which
  // the scene holds split copies): scene vertex v shows layer vertex layer_vertex(v).
  bool mapped() const { return !layer_vertex_of_.empty(); }
  uint32_t layer_vertex(uint32_t v) const { return mapped() ? layer_vertex_of_[v] : v; }
  std::span<const uint32_t> copies_of(const uint32_t& u) const {
    if (!mapped())
      return {&u, 1};
    return std::span<const uint32_t>(copies_).subspan(
        copy_offsets_[u], copy_offsets_[size_t{u} + 1] - copy_offsets_[u]);
  }
  // The scene's skinned positions as the layer's vertices (each its first copy's).
  std::span<const glm::vec3> to_layer(std::span<const glm::vec3> scene_xyz,
                                      std::vector<glm::vec3>& buffer) const {
    if (!mapped())
      return scene_xyz;
    buffer.resize(layer_.vertex_count());
    for (uint32_t u = 0; u < buffer.size(); ++u)
      buffer[u] = scene_xyz[copies_[copy_offsets_[u]]];
    return buffer;
  }

  // Bake's displayed minus skinned at every frame (kept where it is not zero), and the size.
  void evaluate_frames() {
    const uint32_t n = scene_.vertex_count;
    std::vector<glm::vec3> skinned(n), layer_skinned_buffer, displayed(layer_.vertex_count());
    offsets_.resize(frames_.size());
    for (size_t i = 0; i < frames_.size(); ++i) {
      const FrameSlot& slot = frames_[i];
      io::skin(scene_, animation_of(scene_, clips_[slot.clip]), time_of(slot.frame), skinned);
      const std::span<const glm::vec3> layer_skinned = to_layer(skinned, layer_skinned_buffer);
      layer_.evaluate(slot.frame, layer_skinned, displayed, stack_pose(i));
      dvec3 low(std::numeric_limits<double>::max()), high(std::numeric_limits<double>::lowest());
      for (uint32_t v = 0; v < n; ++v) {
        low = glm::min(low, dvec3(skinned[v]));
        high = glm::max(high, dvec3(skinned[v]));
        // A split copy shows its layer vertex's offset (bake of the layer's mesh).
        const uint32_t u = layer_vertex(v);
        const dvec3 offset = dvec3(displayed[u]) - dvec3(layer_skinned[u]);
        if (offset != dvec3(0.0))
          offsets_[i].emplace_back(v, offset);
      }
      // The model's size, not the ground a walk covers: the largest diagonal of one frame.
      if (n > 0)
        report_.size = std::max(report_.size, glm::length(high - low));
    }
  }

  // The vertices any target may move: those bake moves at some frame, and the keys' entries.
  void build_support() {
    std::vector<uint8_t> moved(scene_.vertex_count, 0);
    for (const auto& frame : offsets_)
      for (const auto& [v, offset] : frame)
        moved[v] = 1;
    for (const size_t l : shown_)
      for (const spline::Key& key : layer_.stack_layer(l).track.keys())
        for (const uint32_t u : key.offsets.vertices)
          for (const uint32_t v : copies_of(u))
            moved[v] = 1;
    slot_of_.assign(scene_.vertex_count, no_slot);
    for (uint32_t v = 0; v < scene_.vertex_count; ++v)
      if (moved[v]) {
        slot_of_[v] = static_cast<uint32_t>(support_.size());
        support_.push_back(v);
      }
    report_.support_vertices = static_cast<uint32_t>(support_.size());
  }

  // Per frame the exact pre-skin deltas (the fit's first residual, before the key targets) and
  // each support vertex's spectral norm, which bounds how far a pre-skin error shows.
  void pull_back_frames() {
    const size_t s = support_.size();
    residual_.assign(frames_.size() * s * 3, 0.0);
    stretch_.assign(frames_.size() * s, 0.0f);
    std::vector<uint8_t> singular(s, 0);
    std::vector<dmat3> matrices(s);
    for (size_t i = 0; i < frames_.size(); ++i) {
      const FrameSlot& slot = frames_[i];
      io::blended_skin_matrices(scene_, animation_of(scene_, clips_[slot.clip]),
                                time_of(slot.frame), support_, matrices);
      for (size_t k = 0; k < s; ++k)
        stretch_[i * s + k] = static_cast<float>(spectral_norm(matrices[k]) * (1.0 + 1e-6));
      for (const auto& [v, offset] : offsets_[i]) {
        const uint32_t k = slot_of_[v];
        bool near_singular = false;
        const dvec3 delta = pull_back(matrices[k], offset, near_singular);
        singular[k] |= near_singular ? 1 : 0;
        for (int c = 0; c < 3; ++c)
          residual_[(i * s + k) * 3 + static_cast<size_t>(c)] = delta[c];
      }
    }
    for (size_t k = 0; k < s; ++k)
      if (singular[k]) {
        ++report_.singular_vertices;
        if (report_.singular_examples.size() < singular_examples)
          report_.singular_examples.push_back(support_[k]);
      }
    if (report_.singular_vertices != 0) {
      std::string list;
      for (const uint32_t v : report_.singular_examples)
        list += (list.empty() ? "" : ", ") + std::to_string(v);
      if (report_.singular_vertices > report_.singular_examples.size())
        list += ", ...";
      report_.notes.push_back(std::to_string(report_.singular_vertices) +
                              " vertices have a near-singular skin matrix at some frame, where no "
                              "pre-skin delta reaches every offset: " +
                              list);
    }
  }

  // The frame a key's delta is taken at. A time key: its own in the first clip that has it, else
  // the nearest frame of the first clip. A pose key: the first exported frame whose pose is
  // nearest the key's (the key's own where a clip reaches it).
  std::pair<size_t, int32_t> reference_frame(size_t l, size_t key_index) const {
    const deformer::StackLayer& stacked = layer_.stack_layer(l);
    if (stacked.is_pose_driven()) {
      size_t nearest = 0;
      double distance = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < frames_.size(); ++i) {
        const double d = deformer::pose_distance(layer_pose(i, l), stacked.key_pose(key_index));
        if (d < distance) {
          distance = d;
          nearest = i;
        }
      }
      return {frames_[nearest].clip, frames_[nearest].frame};
    }
    const int32_t key_frame = stacked.track.keys()[key_index].frame;
    for (size_t c = 0; c < clips_.size(); ++c)
      if (key_frame >= 0 && key_frame <= clips_[c].last_frame)
        return {c, key_frame};
    return {0, std::clamp(key_frame, 0, clips_[0].last_frame)};
  }

  void add_key_targets() {
    // The frames of the pose last needed (keys of several layers often share a frame); one
    // whole-mesh copy at a time, not one per key.
    std::optional<std::pair<size_t, int32_t>> posed;
    std::vector<glm::vec3> skinned(scene_.vertex_count), layer_skinned_buffer;
    std::vector<tangent_space::Frame> frames(layer_.vertex_count());
    for (const size_t l : shown_) {
      const deformer::StackLayer& stacked = layer_.stack_layer(l);
      const auto keys = stacked.track.keys();
      const size_t first_target = targets_.size();
      for (size_t k = 0; k < keys.size(); ++k) {
        const auto where = reference_frame(l, k);
        if (posed != where) {
          io::skin(scene_, animation_of(scene_, clips_[where.first]), time_of(where.second),
                   skinned);
          layer_.frames(to_layer(skinned, layer_skinned_buffer), frames);
          posed = where;
        }
        const spline::SparseOffsets& offsets = keys[k].offsets;
        // Each entry (a layer vertex) for every scene copy of it, ascending by scene vertex.
        std::vector<std::pair<uint32_t, uint32_t>> copies;  // (scene vertex, entry)
        copies.reserve(offsets.size());
        for (uint32_t e = 0; e < offsets.size(); ++e)
          for (const uint32_t v : copies_of(offsets.vertices[e]))
            copies.emplace_back(v, e);
        if (mapped())
          std::sort(copies.begin(), copies.end());
        std::vector<uint32_t> scene_vertices(copies.size());
        for (size_t c = 0; c < copies.size(); ++c)
          scene_vertices[c] = copies[c].first;
        std::vector<dmat3> matrices(copies.size());
        io::blended_skin_matrices(scene_, animation_of(scene_, clips_[where.first]),
                                  time_of(where.second), scene_vertices, matrices);
        Target target;
        target.name = "pointanim " + stacked.name + " key " + std::to_string(keys[k].frame);
        for (size_t c = 0; c < copies.size(); ++c) {
          const auto [v, e] = copies[c];
          const uint32_t u = offsets.vertices[e];
          const glm::vec3 o = offsets.values[e] * stacked.mask_at(u);
          const tangent_space::Frame& m = frames[u];
          const dvec3 post =
              dvec3(m.x) * double(o.x) + dvec3(m.y) * double(o.y) + dvec3(m.z) * double(o.z);
          bool near_singular = false;
          const glm::vec3 delta(pull_back(matrices[c], post, near_singular));
          if (delta != glm::vec3(0.0f)) {
            target.vertices.push_back(v);
            target.deltas.push_back(delta);
          }
        }
        target.weights.assign(clips_.size(), {});
        for (size_t c = 0; c < clips_.size(); ++c)
          target.weights[c].assign(static_cast<size_t>(clips_[c].last_frame) + 1, 0.0f);
        targets_.push_back(std::move(target));
      }
      // The weight curves: the layer's weight times each key's basis (time) or RBF coefficient
      // at the frame's pose (pose), per frame.
      std::vector<double> coefficients(keys.size());
      for (size_t i = 0; i < frames_.size(); ++i) {
        const FrameSlot& slot = frames_[i];
        const double frame = slot.frame;
        const double weight = stacked.weight_at(frame);
        const auto add = [&](size_t key_index, double basis) {
          targets_[first_target + key_index].weights[slot.clip][static_cast<size_t>(slot.frame)] +=
              static_cast<float>(weight * basis);
        };
        if (stacked.is_pose_driven()) {
          stacked.interpolator.coefficients(layer_pose(i, l), coefficients);
          for (size_t k = 0; k < keys.size(); ++k)
            add(k, coefficients[k]);
          continue;
        }
        const spline::KeyTrack::Weights basis = stacked.track.weights(frame, stacked.interpolation);
        for (uint32_t t = 0; t < basis.count; ++t)
          add(basis.terms[t].key_index, basis.terms[t].weight);
      }
    }
    report_.key_targets = static_cast<uint32_t>(targets_.size());
    // residual = exact - sum of the key targets (as the file stores them: float32)
    const size_t s = support_.size();
    tbb::parallel_for(size_t{0}, frames_.size(), [&](size_t i) {
      const FrameSlot& slot = frames_[i];
      for (const Target& target : targets_) {
        const double w = target.weights[slot.clip][static_cast<size_t>(slot.frame)];
        if (w == 0.0)
          continue;
        for (size_t e = 0; e < target.vertices.size(); ++e) {
          double* r = &residual_[(i * s + slot_of_[target.vertices[e]]) * 3];
          for (int c = 0; c < 3; ++c)
            r[c] -= w * double(target.deltas[e][c]);
        }
      }
    });
  }

  // max over support vertices of |A r| <= stretch * |r|: a bound of the frame's error.
  double error_bound(size_t i) const {
    const size_t s = support_.size();
    double worst = 0.0;
    for (size_t k = 0; k < s; ++k) {
      const double* r = &residual_[(i * s + k) * 3];
      const double length = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
      worst = std::max(worst, length * double(stretch_[i * s + k]));
    }
    return worst;
  }

  // Greedy: the frame furthest over its bound gives a target equal to its residual (weight 1
  // there); every frame takes that target's least-squares weight. Residuals stay orthogonal to
  // every residual target, so a frame once fitted stays fitted and the loop ends after at most
  // one target per frame.
  void add_residual_targets() {
    const size_t s = support_.size();
    std::vector<double> bound(frames_.size());
    tbb::parallel_for(size_t{0}, frames_.size(), [&](size_t i) { bound[i] = error_bound(i); });
    const size_t most = frames_.size() + 8;
    while (true) {
      size_t worst = 0;
      double worst_ratio = 0.0;
      for (size_t i = 0; i < frames_.size(); ++i) {
        const double ratio = frames_[i].tolerance > 0.0
                                 ? bound[i] / frames_[i].tolerance
                                 : (bound[i] > 0.0 ? std::numeric_limits<double>::max() : 0.0);
        if (ratio > worst_ratio) {
          worst_ratio = ratio;
          worst = i;
        }
      }
      if (worst_ratio <= 1.0)
        break;
      if (report_.residual_targets >= most) {
        report_.notes.push_back("stopped after " + std::to_string(most) +
                                " residual targets with frames still over the tolerance");
        break;
      }
      Target target;
      target.name = "pointanim residual " + std::to_string(report_.residual_targets + 1);
      std::vector<double> direction(s * 3, 0.0);
      double squared = 0.0;
      for (size_t k = 0; k < s; ++k) {
        const glm::vec3 value(static_cast<float>(residual_[(worst * s + k) * 3]),
                              static_cast<float>(residual_[(worst * s + k) * 3 + 1]),
                              static_cast<float>(residual_[(worst * s + k) * 3 + 2]));
        if (value == glm::vec3(0.0f))
          continue;
        target.vertices.push_back(support_[k]);
        target.deltas.push_back(value);
        for (int c = 0; c < 3; ++c) {
          direction[k * 3 + static_cast<size_t>(c)] = value[c];
          squared += double(value[c]) * value[c];
        }
      }
      if (!(squared > 0.0))
        break;  // the residual is below float resolution: nothing more to store
      target.weights.assign(clips_.size(), {});
      for (size_t c = 0; c < clips_.size(); ++c)
        target.weights[c].assign(static_cast<size_t>(clips_[c].last_frame) + 1, 0.0f);
      std::vector<float> weights(frames_.size(), 0.0f);
      tbb::parallel_for(size_t{0}, frames_.size(), [&](size_t i) {
        double* r = &residual_[i * s * 3];
        double dot = 0.0;
        for (size_t j = 0; j < s * 3; ++j)
          dot += r[j] * direction[j];
        const float w = static_cast<float>(dot / squared);
        weights[i] = w;
        if (w != 0.0f) {
          for (size_t j = 0; j < s * 3; ++j)
            r[j] -= double(w) * direction[j];
          bound[i] = error_bound(i);
        }
      });
      for (size_t i = 0; i < frames_.size(); ++i)
        target.weights[frames_[i].clip][static_cast<size_t>(frames_[i].frame)] = weights[i];
      targets_.push_back(std::move(target));
      ++report_.residual_targets;
    }
  }

  // Blender's shape keys (and other players) clamp weights to [0, 1]: each target is scaled so
  // that its largest weight is 1, and one whose weights go negative is stored twice, the
  // negated copy taking the negative part. The residual takes up the float32 rounding of the
  // rescaled deltas and weights, so that measure() sees what the file holds.
  void keep_weights_in_unit_range() {
    const size_t s = support_.size();
    std::vector<Target> kept;
    uint32_t key_targets = 0, copies = 0;
    for (size_t t = 0; t < targets_.size(); ++t) {
      Target& target = targets_[t];
      float most = 0.0f, least = 0.0f;
      for (const auto& clip : target.weights)
        for (const float w : clip) {
          most = std::max(most, w);
          least = std::min(least, w);
        }
      const size_t before = kept.size();
      for (const float scale : {most, least}) {
        if (scale == 0.0f)
          continue;
        Target part;
        part.name = target.name + (scale < 0.0f ? " (negative)" : "");
        part.vertices = target.vertices;
        part.deltas.reserve(target.deltas.size());
        for (const glm::vec3& d : target.deltas)
          part.deltas.push_back(d * scale);
        part.weights = target.weights;
        for (auto& clip : part.weights)
          for (float& w : clip)
            w = (scale > 0.0f ? std::max(w, 0.0f) : std::min(w, 0.0f)) / scale;
        kept.push_back(std::move(part));
      }
      // Residual += sum of the old target - sum of its parts (float32 rounding only).
      tbb::parallel_for(size_t{0}, frames_.size(), [&](size_t i) {
        const FrameSlot& slot = frames_[i];
        const auto f = static_cast<size_t>(slot.frame);
        const double w = target.weights[slot.clip][f];
        for (size_t e = 0; e < target.vertices.size(); ++e) {
          double* r = &residual_[(i * s + slot_of_[target.vertices[e]]) * 3];
          for (int c = 0; c < 3; ++c) {
            double parts = 0.0;
            for (size_t k = before; k < kept.size(); ++k)
              parts += double(kept[k].weights[slot.clip][f]) * double(kept[k].deltas[e][c]);
            r[c] += w * double(target.deltas[e][c]) - parts;
          }
        }
      });
      if (kept.size() == before)
        kept.push_back(std::move(target));  // never weighted: kept as it is (weights 0)
      copies += static_cast<uint32_t>(kept.size() - before - 1);
      if (t + 1 == report_.key_targets)
        key_targets = static_cast<uint32_t>(kept.size());
    }
    if (report_.key_targets == 0)
      key_targets = 0;
    report_.residual_targets = static_cast<uint32_t>(kept.size()) - key_targets;
    report_.key_targets = key_targets;
    report_.negated_copies = copies;
    targets_ = std::move(kept);
  }

  // The real error of every frame and vertex: |A_v(f) sum_t w_t d_t - (bake - skin)|, from the
  // stored float32 targets and weights (sum_t w_t d_t = exact pre-skin delta - residual). Where
  // A is near-singular no pre-skin delta reaches some post-skin offsets: those (vertex, frame)
  // pairs are measured apart, since the tolerance cannot hold there.
  void measure() {
    const size_t s = support_.size();
    report_.clips.resize(clips_.size());
    for (size_t c = 0; c < clips_.size(); ++c) {
      report_.clips[c].animation = clips_[c].animation;
      report_.clips[c].last_frame = clips_[c].last_frame;
      if (!scene_.animations.empty())
        report_.clips[c].name = scene_.animations[clips_[c].animation].name;
    }
    std::vector<dmat3> matrices(s);
    std::vector<dvec3> offsets(s);
    for (size_t i = 0; i < frames_.size(); ++i) {
      const FrameSlot& slot = frames_[i];
      io::blended_skin_matrices(scene_, animation_of(scene_, clips_[slot.clip]),
                                time_of(slot.frame), support_, matrices);
      std::fill(offsets.begin(), offsets.end(), dvec3(0.0));
      for (const auto& [v, offset] : offsets_[i])
        offsets[slot_of_[v]] = offset;
      ClipReport& clip = report_.clips[slot.clip];
      for (size_t k = 0; k < s; ++k) {
        const double* r = &residual_[(i * s + k) * 3];
        bool near_singular = false;
        const dvec3 exact = pull_back(matrices[k], offsets[k], near_singular);
        const dvec3 played = matrices[k] * (exact - dvec3(r[0], r[1], r[2]));
        const double error = glm::length(played - offsets[k]);
        if (error > clip.max_error) {
          clip.max_error = error;
          clip.worst_frame = slot.frame;
          clip.worst_vertex = support_[k];
        }
        if (error > report_.max_error) {
          report_.max_error = error;
          report_.worst_clip = static_cast<uint32_t>(slot.clip);
          report_.worst_frame = slot.frame;
          report_.worst_vertex = support_[k];
        }
        if (near_singular) {
          ++report_.singular_samples;
          continue;
        }
        report_.max_regular_error = std::max(report_.max_regular_error, error);
        if (slot.key_frame)
          report_.max_key_frame_error = std::max(report_.max_key_frame_error, error);
      }
    }
  }

  const deformer::Layer& layer_;
  const io::Scene& scene_;
  const std::vector<Clip>& clips_;
  double fps_;
  std::span<const uint32_t> layer_vertex_of_;  // empty: the scene's vertices are the layer's
  std::vector<uint32_t> copy_offsets_;         // per layer vertex, into copies_
  std::vector<uint32_t> copies_;               // scene vertices grouped by layer vertex
  std::vector<size_t> shown_;
  std::vector<int32_t> key_frames_;     // of time layers
  std::vector<uint32_t> driver_nodes_;  // per rotation of the stack's pose
  std::vector<Quat> poses_;             // [frame][driver]
  std::vector<FrameSlot> frames_;
  std::vector<std::vector<std::pair<uint32_t, dvec3>>> offsets_;  // per frame, non-zero only
  std::vector<uint32_t> support_;
  std::vector<uint32_t> slot_of_;
  std::vector<double> residual_;  // [frame][support slot][xyz]
  std::vector<float> stretch_;    // [frame][support slot]
  std::vector<Target> targets_;
  Report report_;
};

}  // namespace

Fit fit_morph_targets(const deformer::Layer& layer, const io::Scene& scene,
                      const std::vector<Clip>& clips, double fps, std::optional<double> tolerance,
                      std::span<const uint32_t> layer_vertex_of) {
  if (tolerance && !(std::isfinite(*tolerance) && *tolerance > 0.0))
    throw io::InputError("--tolerance " + std::to_string(*tolerance) +
                         ": must be a positive finite number");
  if (!(std::isfinite(fps) && fps > 0.0))
    throw io::InputError("--fps " + std::to_string(fps) + ": must be a positive number");
  if (clips.empty())
    throw std::invalid_argument("fit_morph_targets: no clip");
  return MorphFitter(layer, scene, clips, fps, layer_vertex_of).run(tolerance);
}

}  // namespace pa::exporter::detail
