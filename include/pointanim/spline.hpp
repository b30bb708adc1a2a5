// Key tracks: sparse per-vertex offsets at integer frames, interpolated in time exactly as
// click-session-v1 "Keys and interpolation" defines (step, linear, Catmull-Rom Hermite; written
// out in docs/spline.md and docs/session-format.md).
// Pure: no I/O, no knowledge of meshes beyond vertex indices.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace pa::spline {

using Vec3 = glm::vec3;

enum class Interpolation : uint8_t { step = 0, linear = 1, catmull_rom = 2 };

// Parses a name of pointanim/names.hpp's interpolations table ("step", "linear",
// "catmull-rom"); nullopt for anything else.
std::optional<Interpolation> parse_interpolation(std::string_view name);
// The spec's spelling of a mode ("catmull-rom", ...).
std::string_view interpolation_name(Interpolation mode);

// A sparse set of per-vertex 3-vectors; absent vertices are zero.
// Invariant: `vertices` strictly ascending, `values.size() == vertices.size()`.
struct SparseOffsets {
  std::vector<uint32_t> vertices;
  std::vector<Vec3> values;

  size_t size() const { return vertices.size(); }
  bool empty() const { return vertices.empty(); }
  // The value of vertex v (zero when absent); O(log n).
  Vec3 at(uint32_t v) const;
  // Builds a sparse set from a dense array, dropping exact zeros.
  static SparseOffsets from_dense(std::span<const Vec3> dense);
  // Throws std::invalid_argument when the invariant does not hold.
  void validate() const;
};

struct Key {
  int32_t frame = 0;
  SparseOffsets offsets;
};

// An ordered list of keys, at most one per frame.
class KeyTrack {
 public:
  // Inserts a key at `frame`, or replaces the one already there.
  void set_key(int32_t frame, SparseOffsets offsets);
  // Removes the key at `frame`; false when there is none.
  bool remove_key(int32_t frame);
  // The key at `frame`, or nullptr.
  const Key* find_key(int32_t frame) const;
  // All keys, ascending by frame.
  std::span<const Key> keys() const { return keys_; }
  bool empty() const { return keys_.empty(); }
  void clear() { keys_.clear(); }

  // The interpolated offsets at `frame` (may be fractional), as a sparse set over the union
  // of the vertices of the keys that influence that frame (at most four for Catmull-Rom).
  // Touches only those keys' entries, never the whole mesh.
  SparseOffsets evaluate(double frame, Interpolation mode) const;
  // The same, written into `out` (its previous content is replaced, its capacity reused, so a
  // per-thread `out` makes per-frame evaluation allocation-free).
  void evaluate_into(double frame, Interpolation mode, SparseOffsets& out) const;
  // The same, written into a dense array of the mesh's size (zeros elsewhere).
  void evaluate_dense(double frame, Interpolation mode, std::span<Vec3> out) const;

  // A key's per-vertex weight and the keys it applies to: value = sum_i weight_i * p_(key_i).
  // At most four terms. Exposed so that callers can evaluate only the vertices they need.
  struct Term {
    uint32_t key_index;
    double weight;
  };
  struct Weights {
    Term terms[4];
    uint32_t count = 0;
  };
  Weights weights(double frame, Interpolation mode) const;

 private:
  std::vector<Key> keys_;
};

// A scalar value per key frame (a layer's weight track), interpolated by exactly KeyTrack's
// formulas (the same weights() over the same frames), holding outside the key range.
class ScalarTrack {
 public:
  // Inserts a key at `frame`, or replaces the value already there.
  void set_key(int32_t frame, double value);
  // Removes the key at `frame`; false when there is none.
  bool remove_key(int32_t frame);
  // The value of the key at `frame`, or nullopt.
  std::optional<double> find_key(int32_t frame) const;
  size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  // Key `index` (ascending by frame): its frame and value.
  int32_t frame(size_t index) const { return frames_.keys()[index].frame; }
  double value(size_t index) const { return values_[index]; }
  // `without_keys` when there is no key, else the interpolated value at `frame` (summed in
  // double in key order, as KeyTrack sums offsets).
  double evaluate(double frame, Interpolation mode, double without_keys) const;

 private:
  KeyTrack frames_;  // keys without offsets: only their frames, for KeyTrack::weights
  std::vector<double> values_;
};

}  // namespace pa::spline
