// Interpolation between keys (click-session-v1 "Keys and interpolation"): per-frame weights of
// at most four keys, and the sparse merge that applies them to the keys' entries only.
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/vec3.hpp>

#include <pointanim/names.hpp>
#include <pointanim/spline.hpp>

namespace pa::spline {

// The spline's modes are the C ABI's values (names.hpp's table is keyed by those).
static_assert(static_cast<int>(Interpolation::step) == PA_INTERPOLATION_STEP &&
              static_cast<int>(Interpolation::linear) == PA_INTERPOLATION_LINEAR &&
              static_cast<int>(Interpolation::catmull_rom) == PA_INTERPOLATION_CATMULL_ROM);

std::optional<Interpolation> parse_interpolation(std::string_view name) {
  const auto mode = names::parse(names::interpolations, name);
  return mode ? std::optional(static_cast<Interpolation>(*mode)) : std::nullopt;
}

std::string_view interpolation_name(Interpolation mode) {
  const std::string_view name =
      names::name_of(names::interpolations, static_cast<pa_interpolation>(mode));
  return name.empty() ? "unknown" : name;
}

KeyTrack::Weights KeyTrack::weights(double frame, Interpolation mode) const {
  if (!std::isfinite(frame)) {
    throw std::invalid_argument("key track: frame is not a finite number");
  }
  Weights result;
  if (keys_.empty())
    return result;
  const auto single = [&result](uint32_t key_index) {
    result.terms[0] = Term{key_index, 1.0};
    result.count = 1;
    return result;
  };
  const auto last = static_cast<uint32_t>(keys_.size() - 1);
  // Hold before the first and from the last key on (this also covers a single key).
  if (frame <= static_cast<double>(keys_.front().frame))
    return single(0);
  if (frame >= static_cast<double>(keys_.back().frame))
    return single(last);

  // k_i <= frame < k_(i+1), with 0 <= i < last.
  const auto after = std::upper_bound(keys_.begin(), keys_.end(), frame,
                                      [](double f, const Key& key) { return f < key.frame; });
  const auto i = static_cast<uint32_t>(after - keys_.begin()) - 1;
  const auto k = [this](uint32_t index) { return static_cast<double>(keys_[index].frame); };
  const double h = k(i + 1) - k(i);
  const double s = (frame - k(i)) / h;
  if (s == 0.0 || mode == Interpolation::step)
    return single(i);

  // Coefficients of keys i-1, i, i+1, i+2 (slot 0..3).
  std::array<double, 4> w{0.0, 0.0, 0.0, 0.0};
  if (mode == Interpolation::linear) {
    w[1] = 1.0 - s;
    w[2] = s;
  } else {
    const double s2 = s * s;
    const double s3 = s2 * s;
    const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    const double h10 = s3 - 2.0 * s2 + s;
    const double h01 = -2.0 * s3 + 3.0 * s2;
    const double h11 = s3 - s2;
    w[1] = h00;
    w[2] = h01;
    // h * m_i with m_i = (p_(i+1) - p_(i-1)) / (k_(i+1) - k_(i-1)); m = 0 at the first key.
    if (i > 0) {
      const double a = h10 * h / (k(i + 1) - k(i - 1));
      w[2] += a;
      w[0] -= a;
    }
    // h * m_(i+1) with m_(i+1) = (p_(i+2) - p_i) / (k_(i+2) - k_i); m = 0 at the last key.
    if (i + 1 < last) {
      const double b = h11 * h / (k(i + 2) - k(i));
      w[3] += b;
      w[1] -= b;
    }
  }
  for (uint32_t slot = 0; slot < 4; ++slot) {
    if (w[slot] == 0.0)
      continue;
    result.terms[result.count++] = Term{i + slot - 1, w[slot]};
  }
  return result;
}

SparseOffsets KeyTrack::evaluate(double frame, Interpolation mode) const {
  SparseOffsets result;
  evaluate_into(frame, mode, result);
  return result;
}

void KeyTrack::evaluate_into(double frame, Interpolation mode, SparseOffsets& out) const {
  const Weights w = weights(frame, mode);
  out.vertices.clear();
  out.values.clear();
  if (w.count == 0)
    return;
  if (w.count == 1 && w.terms[0].weight == 1.0) {
    const SparseOffsets& key = keys_[w.terms[0].key_index].offsets;
    out.vertices.assign(key.vertices.begin(), key.vertices.end());
    out.values.assign(key.values.begin(), key.values.end());
    return;
  }

  std::array<const SparseOffsets*, 4> offsets{};
  size_t largest = 0;
  bool same_vertices = true;
  for (uint32_t t = 0; t < w.count; ++t) {
    offsets[t] = &keys_[w.terms[t].key_index].offsets;
    largest = std::max(largest, offsets[t]->size());
    same_vertices = same_vertices && offsets[t]->vertices == offsets[0]->vertices;
  }

  // Every vertex's terms are summed in double, in key order, and rounded to float once, so the
  // result depends on nothing but the keys and the frame (and both paths below agree).
  if (same_vertices) {
    // Keys over the same vertices (a dense layer, or keys of one region): no merge needed.
    const size_t n = offsets[0]->size();
    out.vertices.assign(offsets[0]->vertices.begin(), offsets[0]->vertices.end());
    out.values.resize(n);
    for (size_t e = 0; e < n; ++e) {
      glm::dvec3 sum(0.0);
      for (uint32_t t = 0; t < w.count; ++t) {
        sum += w.terms[t].weight * glm::dvec3(offsets[t]->values[e]);
      }
      out.values[e] = Vec3(sum);
    }
    return;
  }

  // k-way merge of the influencing keys' sorted entries.
  std::array<size_t, 4> next{0, 0, 0, 0};
  out.vertices.reserve(largest);
  out.values.reserve(largest);
  for (;;) {
    uint32_t vertex = UINT32_MAX;
    bool any = false;
    for (uint32_t t = 0; t < w.count; ++t) {
      if (next[t] < offsets[t]->size()) {
        vertex = std::min(vertex, offsets[t]->vertices[next[t]]);
        any = true;
      }
    }
    if (!any)
      break;
    glm::dvec3 sum(0.0);
    for (uint32_t t = 0; t < w.count; ++t) {
      if (next[t] < offsets[t]->size() && offsets[t]->vertices[next[t]] == vertex) {
        sum += w.terms[t].weight * glm::dvec3(offsets[t]->values[next[t]]);
        ++next[t];
      }
    }
    out.vertices.push_back(vertex);
    out.values.push_back(Vec3(sum));
  }
}

void KeyTrack::evaluate_dense(double frame, Interpolation mode, std::span<Vec3> out) const {
  const SparseOffsets sparse = evaluate(frame, mode);
  if (!sparse.empty() && sparse.vertices.back() >= out.size()) {
    throw std::invalid_argument("key track: vertex " + std::to_string(sparse.vertices.back()) +
                                " does not fit a dense array of " + std::to_string(out.size()) +
                                " vertices");
  }
  std::fill(out.begin(), out.end(), Vec3(0.0f));
  for (size_t e = 0; e < sparse.size(); ++e)
    out[sparse.vertices[e]] = sparse.values[e];
}

}  // namespace pa::spline
