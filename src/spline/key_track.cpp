// KeyTrack: the ordered key list (insert, replace, remove, find).
#include <algorithm>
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

}  // namespace pa::spline
