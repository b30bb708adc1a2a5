// KeyTrack: the ordered key list (insert, replace, remove, find).
#include <algorithm>
#include <cstddef>
#include <optional>
#include <utility>

#include <pointanim/spline.hpp>

namespace pa::spline {
namespace {

bool frame_less(const Key& key, int32_t frame) {
  return key.frame < frame;
}

}  // namespace

void KeyTrack::set_key(int32_t frame, SparseOffsets offsets) {
  offsets.validate();
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), frame, frame_less);
  if (it != keys_.end() && it->frame == frame) {
    it->offsets = std::move(offsets);
    return;
  }
  keys_.insert(it, Key{frame, std::move(offsets)});
}

bool KeyTrack::remove_key(int32_t frame) {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), frame, frame_less);
  if (it == keys_.end() || it->frame != frame)
    return false;
  keys_.erase(it);
  return true;
}

const Key* KeyTrack::find_key(int32_t frame) const {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), frame, frame_less);
  if (it == keys_.end() || it->frame != frame)
    return nullptr;
  return &*it;
}

void ScalarTrack::set_key(int32_t frame, double value) {
  const auto keys = frames_.keys();
  const auto it = std::lower_bound(keys.begin(), keys.end(), frame, frame_less);
  const auto index = static_cast<size_t>(it - keys.begin());
  if (it != keys.end() && it->frame == frame) {
    values_[index] = value;
    return;
  }
  values_.reserve(values_.size() + 1);  // so that the two lists cannot fall out of step
  frames_.set_key(frame, SparseOffsets{});
  values_.insert(values_.begin() + static_cast<std::ptrdiff_t>(index), value);
}

bool ScalarTrack::remove_key(int32_t frame) {
  const auto keys = frames_.keys();
  const auto it = std::lower_bound(keys.begin(), keys.end(), frame, frame_less);
  if (it == keys.end() || it->frame != frame)
    return false;
  values_.erase(values_.begin() + (it - keys.begin()));
  frames_.remove_key(frame);
  return true;
}

std::optional<double> ScalarTrack::find_key(int32_t frame) const {
  const auto keys = frames_.keys();
  const auto it = std::lower_bound(keys.begin(), keys.end(), frame, frame_less);
  if (it == keys.end() || it->frame != frame)
    return std::nullopt;
  return values_[static_cast<size_t>(it - keys.begin())];
}

double ScalarTrack::evaluate(double frame, Interpolation mode, double without_keys) const {
  if (values_.empty())
    return without_keys;
  const KeyTrack::Weights w = frames_.weights(frame, mode);
  double sum = 0.0;
  for (uint32_t t = 0; t < w.count; ++t)
    sum += w.terms[t].weight * values_[w.terms[t].key_index];
  return sum;
}

}  // namespace pa::spline
