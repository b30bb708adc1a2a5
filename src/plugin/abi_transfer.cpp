// pa_layer_transfer: the C ABI of pa::transfer (a layer mapped onto a changed topology).
#include <algorithm>
#include <cmath>
#include <span>

#include <pointanim/transfer.hpp>

#include "abi_support.hpp"

namespace {

using Vec3 = pa::deformer::Vec3;
static_assert(sizeof(Vec3) == 3 * sizeof(float) && alignof(Vec3) == alignof(float));

std::span<const Vec3> positions(const float* xyz, uint32_t count) {
  return {reinterpret_cast<const Vec3*>(xyz), count};
}

}  // namespace

extern "C" {

PA_API pa_status pa_layer_transfer(const pa_layer* source, const float* source_rest_xyz,
                                   pa_layer* target, const float* target_rest_xyz, double tolerance,
                                   pa_transfer_report* out_report,
                                   uint32_t* out_unmatched_vertices) {
  // Errors go to the target: it is the handle the call changes (or would have).
  return pa::plugin::guarded(target == nullptr ? nullptr : &target->error, [&] {
    pa::plugin::require(target, "target");
    pa::plugin::require(source, "source");
    pa::plugin::require(source_rest_xyz, "source_rest_xyz");
    pa::plugin::require(target_rest_xyz, "target_rest_xyz");
    pa::plugin::require(out_report, "out_report");
    if (source == target)
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "transfer: source and target are one layer");
    if (std::isnan(tolerance))
      throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, "transfer: the tolerance is NaN");
    pa::transfer::Options options;
    if (tolerance >= 0.0)
      options.tolerance = tolerance;
    const pa::transfer::Report report = pa::transfer::transfer_layer(
        source->layer, positions(source_rest_xyz, source->layer.vertex_count()), target->layer,
        positions(target_rest_xyz, target->layer.vertex_count()), options);
    *out_report = pa_transfer_report{
        report.vertex_count,         report.matched,   report.unmatched,   report.keys,
        report.degenerate_triangles, report.tolerance, report.max_distance};
    if (out_unmatched_vertices != nullptr)
      std::copy(report.unmatched_vertices.begin(), report.unmatched_vertices.end(),
                out_unmatched_vertices);
  });
}

}  // extern "C"
