// Pose-driven layers (docs/poses.md): the distance of two poses, the Gaussian RBF over the rest
// pose and the key poses, the drivers and radius of a layer, and how a stroke finds or makes the
// key of the pose it is made at.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include <pointanim/deformer.hpp>

#include "layer_checks.hpp"

namespace pa::deformer {
namespace {

using detail::fail;
using spline::SparseOffsets;

glm::dvec4 unit_components(const Quat& q) {
  const glm::dvec4 v(q.x, q.y, q.z, q.w);
  return v / glm::length(v);
}

// The rotation angle between two rotations: 2 acos(|a . b|) for unit a and b, computed as
// 4 atan2(|a - b|, |a + b|) with b on a's side, which is the same number but keeps its precision
// near 0 (acos loses half the digits there: a pose compared with itself would be 1e-8 away).
double rotation_angle(const Quat& a, const Quat& b) {
  const glm::dvec4 ua = unit_components(a);
  glm::dvec4 ub = unit_components(b);
  if (glm::dot(ua, ub) < 0.0)
    ub = -ub;
  return 4.0 * std::atan2(glm::length(ua - ub), glm::length(ua + ub));
}

double gaussian(double distance, double radius) {
  const double r = distance / radius;
  return std::exp(-r * r);
}

std::string describe_pose_problem(std::span<const Quat> pose, size_t expected) {
  if (pose.size() != expected) {
    return "the pose holds " + std::to_string(pose.size()) +
           " rotations, the stack's pose layers " + "have " + std::to_string(expected) + " drivers";
  }
  for (size_t j = 0; j < pose.size(); ++j) {
    const Quat& q = pose[j];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
      return "rotation " + std::to_string(j) + " of the pose is not finite";
    const double norm = glm::length(glm::dvec4(q.x, q.y, q.z, q.w));
    if (std::abs(norm - 1.0) > unit_quaternion_tolerance) {
      return "rotation " + std::to_string(j) + " of the pose is not a unit quaternion (its norm " +
             "is " + std::to_string(norm) + ")";
    }
  }
  return {};
}

}  // namespace

double pose_distance(std::span<const Quat> a, std::span<const Quat> b) {
  double sum = 0.0;
  for (size_t j = 0; j < a.size() && j < b.size(); ++j) {
    const double theta = rotation_angle(a[j], b[j]);
    sum += theta * theta;
  }
  return std::sqrt(sum);
}

void PoseInterpolator::rebuild(std::span<const Quat> key_poses, size_t drivers, double radius) {
  drivers_ = drivers;
  key_count_ = drivers == 0 ? 0 : key_poses.size() / drivers;
  radius_ = radius;
  key_poses_.assign(key_poses.begin(), key_poses.end());
  const size_t m = key_count_ + 1;  // the rest node, then the keys
  const std::vector<Quat> rest(drivers, Quat(1.0f, 0.0f, 0.0f, 0.0f));
  const auto node = [&](size_t i) -> std::span<const Quat> {
    return i == 0 ? std::span<const Quat>(rest)
                  : std::span<const Quat>(key_poses_).subspan((i - 1) * drivers, drivers);
  };
  factors_.assign(m * m, 0.0);
  for (size_t i = 0; i < m; ++i) {
    for (size_t j = 0; j < m; ++j)
      factors_[i * m + j] = gaussian(pose_distance(node(i), node(j)), radius);
    factors_[i * m + i] += pose_regularisation;
  }
  // LU with partial pivoting in place (the kernel over rotation angles need not be positive
  // definite, so no Cholesky).
  pivots_.assign(m, 0);
  for (size_t k = 0; k < m; ++k) {
    size_t pivot = k;
    for (size_t i = k + 1; i < m; ++i)
      if (std::abs(factors_[i * m + k]) > std::abs(factors_[pivot * m + k]))
        pivot = i;
    pivots_[k] = static_cast<uint32_t>(pivot);
    if (pivot != k)
      for (size_t j = 0; j < m; ++j)
        std::swap(factors_[k * m + j], factors_[pivot * m + j]);
    const double diagonal = factors_[k * m + k];
    if (diagonal == 0.0)
      continue;  // a singular column (not reachable with the regularisation): c stays finite
    for (size_t i = k + 1; i < m; ++i) {
      const double l = factors_[i * m + k] / diagonal;
      factors_[i * m + k] = l;
      for (size_t j = k + 1; j < m; ++j)
        factors_[i * m + j] -= l * factors_[k * m + j];
    }
  }
}

void PoseInterpolator::coefficients(std::span<const Quat> pose, std::span<double> out) const {
  const size_t m = key_count_ + 1;
  std::vector<double> b(m);
  const std::vector<Quat> rest(drivers_, Quat(1.0f, 0.0f, 0.0f, 0.0f));
  b[0] = gaussian(pose_distance(pose, rest), radius_);
  for (size_t i = 1; i < m; ++i) {
    b[i] =
        gaussian(pose_distance(
                     pose, std::span<const Quat>(key_poses_).subspan((i - 1) * drivers_, drivers_)),
                 radius_);
  }
  for (size_t k = 0; k < m; ++k)
    std::swap(b[k], b[pivots_[k]]);
  for (size_t i = 1; i < m; ++i)
    for (size_t j = 0; j < i; ++j)
      b[i] -= factors_[i * m + j] * b[j];
  for (size_t i = m; i-- > 0;) {
    for (size_t j = i + 1; j < m; ++j)
      b[i] -= factors_[i * m + j] * b[j];
    const double diagonal = factors_[i * m + i];
    b[i] = diagonal == 0.0 ? 0.0 : b[i] / diagonal;
  }
  for (size_t k = 0; k < key_count_ && k < out.size(); ++k)
    out[k] = b[k + 1];
}

std::span<const Quat> StackLayer::key_pose(size_t key_index) const {
  if (!is_pose_driven())
    return {};
  return std::span<const Quat>(key_poses).subspan(key_index * drivers.size(), drivers.size());
}

void Layer::set_drivers(size_t index, std::vector<std::string> joints) {
  const StackLayer& layer = stack_layer(index);
  if (!layer.track.empty()) {
    fail(LayerError::Kind::invalid_argument, "drivers of layer \"" + layer.name +
                                                 "\": the layer has " +
                                                 std::to_string(layer.track.keys().size()) +
                                                 " keys (drivers are chosen before the first key)");
  }
  if (joints.empty())
    fail(LayerError::Kind::invalid_argument,
         "drivers of layer \"" + layer.name + "\": at least one joint is needed");
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].empty())
      fail(LayerError::Kind::invalid_argument,
           "drivers of layer \"" + layer.name + "\": joint " + std::to_string(j) + " has no name");
    for (size_t other = 0; other < j; ++other)
      if (joints[other] == joints[j])
        fail(LayerError::Kind::invalid_argument,
             "drivers of layer \"" + layer.name + "\": joint \"" + joints[j] + "\" is given twice");
  }
  // Key steps of this layer name keys of its old driver (time frames or other joints): undoing
  // one would make a key without a pose of the new drivers.
  const uint32_t id = layer.id;
  for (std::vector<HistoryStep>* stack : {&undo_stack_, &redo_stack_}) {
    stack->erase(std::remove_if(stack->begin(), stack->end(),
                                [id](const HistoryStep& step) {
                                  return step.layer_id == id && step.what == HistoryStep::What::key;
                                }),
                 stack->end());
  }
  StackLayer& changed = layers_[index];
  changed.driver = Driver::pose;
  changed.drivers = std::move(joints);
  changed.key_poses.clear();
  changed.interpolator.rebuild({}, changed.drivers.size(), changed.pose_radius);
}

void Layer::set_pose_radius(size_t index, double radius) {
  const StackLayer& layer = stack_layer(index);
  if (!layer.is_pose_driven())
    fail(LayerError::Kind::invalid_argument,
         "pose radius of layer \"" + layer.name +
             "\": the layer is time-driven (set drivers first)");
  if (!(std::isfinite(radius) && radius > 0.0))
    fail(LayerError::Kind::invalid_argument, "pose radius of layer \"" + layer.name +
                                                 "\": " + std::to_string(radius) +
                                                 " is not a finite number > 0");
  StackLayer& changed = layers_[index];
  changed.pose_radius = radius;
  changed.interpolator.rebuild(changed.key_poses, changed.drivers.size(), radius);
}

size_t Layer::pose_size() const {
  return pose_offset(layers_.size());
}

size_t Layer::pose_offset(size_t index) const {
  size_t offset = 0;
  for (size_t l = 0; l < index && l < layers_.size(); ++l)
    offset += layers_[l].is_pose_driven() ? layers_[l].drivers.size() : 0;
  return offset;
}

void Layer::require_pose(std::span<const Quat> pose) const {
  const std::string problem = describe_pose_problem(pose, pose_size());
  if (!problem.empty())
    fail(LayerError::Kind::invalid_argument, problem);
}

std::span<const Quat> Layer::pose_of(std::span<const Quat> pose, size_t index) const {
  if (!layers_[index].is_pose_driven())
    return {};
  return pose.subspan(pose_offset(index), layers_[index].drivers.size());
}

void Layer::set_pose_key(StackLayer& layer, int32_t frame,
                         const std::optional<SparseOffsets>& offsets,
                         std::span<const Quat> key_pose) {
  const std::span<const spline::Key> keys = layer.track.keys();
  const auto at = std::lower_bound(keys.begin(), keys.end(), frame,
                                   [](const spline::Key& key, int32_t f) { return key.frame < f; });
  const size_t index = static_cast<size_t>(at - keys.begin());
  const bool present = at != keys.end() && at->frame == frame;
  const size_t drivers = layer.drivers.size();
  const auto first = layer.key_poses.begin() + static_cast<std::ptrdiff_t>(index * drivers);
  if (offsets) {
    if (!present)
      layer.key_poses.insert(first, key_pose.begin(), key_pose.end());
    layer.track.set_key(frame, *offsets);
  } else {
    if (!present)
      return;
    layer.key_poses.erase(first, first + static_cast<std::ptrdiff_t>(drivers));
    layer.track.remove_key(frame);
  }
  // A changed key keeps its pose: only a key made or removed changes the RBF's nodes.
  if (present != offsets.has_value())
    layer.interpolator.rebuild(layer.key_poses, drivers, layer.pose_radius);
}

}  // namespace pa::deformer
