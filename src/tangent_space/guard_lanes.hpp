// Private to tangent_space: the fold guard's rule for one frame, written once for a lane type L
// (float for one vertex, an eight-lane AVX2 register for eight), so that guard_frame and
// guard_frames8 give the same bits. Only IEEE operations that round the same in every lane
// (+, -, *, /, sqrt; no fused multiply-add: the module builds with -ffp-contract=off) and
// selections are used. Internal linkage: guard_wide.cpp includes this compiled for AVX2, the
// rest of the module without.
#pragma once

#include <cmath>
#include <cstdint>

namespace pa::tangent_space::detail {

inline constexpr uint32_t guard_blend_slots = 4;

// The bind's blend arrays (PatchField) and this frame's cluster rotations as plain arrays, so
// that the AVX2-compiled file includes no other header's inline functions (the linker could
// otherwise keep its AVX2 copy of one for the whole program).
struct GuardView {
  const uint32_t* blend_clusters;  // guard_blend_slots per vertex
  const float* blend_weights;
  const float* rest_frames;  // per vertex a quaternion stored x, y, z, w (glm's order)
  const float* rotations;    // per cluster w, x, y, z (w = 2 when it has none), then zeros
};

// The rotations vertex v's blend reads in its slots' order, clusters without a rotation left
// out, and their weights; returns how many (the rest of the guard_blend_slots are not set).
inline uint32_t blend_rows(const GuardView& view, uint32_t v, const float* rows[],
                           float weights[]) {
  uint32_t used = 0;
  for (size_t k = size_t{guard_blend_slots} * v, end = k + guard_blend_slots; k < end; ++k) {
    const float* r = view.rotations + 4 * size_t{view.blend_clusters[k]};
    if (r[0] > 1.5f)
      continue;
    rows[used] = r;
    weights[used] = view.blend_weights[k];
    ++used;
  }
  return used;
}

// guard_frame of `count` (at most 8) vertices at once, eight lanes per instruction, the same
// bits: frame j's x, y and z axes are the first three floats at axes + 12 j, + 12 j + 4 and
// + 12 j + 8, rewritten (with a zero fourth float) where the guard turns it. Returns the lanes
// turned (bits 0-7) and, of those, replaced (bits 8-15). Needs AVX2 (wide_simd_enabled).
uint32_t guard_frames8(const GuardView& view, const uint32_t* vertices, uint32_t count,
                       float* axes);

namespace {

// The guard's turn is parametrised by sin(a / 2) of the angle a between a frame and its patch
// frame (the sine of the half angle is what the frames' trace gives without trigonometry):
// kept as it is up to guard_inner_degrees, turned back smoothly, the patch frame from
// guard_outer_degrees. sin(1.5 degrees) and sin(10 degrees) (std::sin is not constexpr here).
constexpr float sin_half_inner = 0.026176948307873152f;
constexpr float sin_half_outer = 0.17364817766693033f;
// The trace 1 + 2 cos(a) at the two angles (cos 3 and cos 20 degrees).
constexpr float trace_inner = 1.0f + 2.0f * 0.99862953475457387f;
constexpr float trace_outer = 1.0f + 2.0f * 0.93969262078590838f;
// A blended quaternion shorter than this (squared) gives no patch frame: the frame is kept.
constexpr float min_blend_length2 = 1e-12f;

// One lane's inputs: the blend's cluster rotations (w, x, y, z; zero weight and zero quaternion
// in unused slots, clusters without a rotation left out), the rest frame quaternion (w, x, y, z)
// and the relaxed surface frame's axes x, y, z.
template <class L>
struct GuardLanes {
  L q[guard_blend_slots][4];
  L weight[guard_blend_slots];
  L rest[4];
  L axis[9];
};

// Lane operations for one float; the eight-lane versions live in guard_wide.cpp.
struct ScalarLane {
  using F = float;
  using Mask = bool;
  static F splat(float x) { return x; }
  static F sqrt(F x) { return std::sqrt(x); }
  static Mask less(F a, F b) { return a < b; }
  static Mask less_equal(F a, F b) { return a <= b; }
  static Mask greater(F a, F b) { return a > b; }
  static F select(Mask m, F a, F b) { return m ? a : b; }
  static F negate_where(Mask m, F x) { return m ? -x : x; }
  static F clamp01(F x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
  static Mask or_(Mask a, Mask b) { return a || b; }
  static Mask not_(Mask a) { return !a; }
  static bool all(Mask m) { return m; }
};

// What the rule decided per lane and, where not kept, the new axes.
template <class Ops>
struct GuardDecision {
  typename Ops::Mask kept;
  typename Ops::Mask replaced;
  typename Ops::F axis[9];
};

template <class F>
[[gnu::always_inline]] inline F dot4(const F a[4], const F b[4]) {
  return (a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3]);
}

// The rule (docs/tangent-space.md, "Fold guard"): the blended patch rotation times the rest frame
// is the patch frame P; with c the trace of P^T F, a frame F within the inner angle is kept, one
// beyond the outer angle replaced by P, and between them the rotation from P to F (its
// quaternion from the trace and the axes' cross products) is shrunk toward identity by
// 1 - smoothstep of sin(a / 2) over the two angles (a normalised blend with the identity).
template <class Ops>
[[gnu::always_inline]] inline GuardDecision<Ops> guard_rule(const GuardLanes<typename Ops::F>& in) {
  using F = typename Ops::F;
  GuardDecision<Ops> out;
  const F zero = Ops::splat(0.0f), one = Ops::splat(1.0f), two = Ops::splat(2.0f);
  // The blend: each cluster's rotation signed against the first's, weighted, summed.
  F sum[4] = {zero, zero, zero, zero};
  for (uint32_t k = 0; k < guard_blend_slots; ++k) {
    const F w = Ops::negate_where(Ops::less(dot4(in.q[k], in.q[0]), zero), in.weight[k]);
    for (int i = 0; i < 4; ++i)
      sum[i] = sum[i] + in.q[k][i] * w;
  }
  const F length2 = dot4(sum, sum);
  const auto usable = Ops::greater(length2, Ops::splat(min_blend_length2));
  const F inverse = Ops::select(usable, one / Ops::sqrt(length2), zero);
  F a[4];
  for (int i = 0; i < 4; ++i)
    a[i] = sum[i] * inverse;
  const F* b = in.rest;
  // p = a * b (w, x, y, z), then the columns of R(p).
  const F pw = (a[0] * b[0] - a[1] * b[1]) - (a[2] * b[2] + a[3] * b[3]);
  const F px = (a[0] * b[1] + a[1] * b[0]) + (a[2] * b[3] - a[3] * b[2]);
  const F py = (a[0] * b[2] + a[2] * b[0]) + (a[3] * b[1] - a[1] * b[3]);
  const F pz = (a[0] * b[3] + a[3] * b[0]) + (a[1] * b[2] - a[2] * b[1]);
  const F xx = px * px, yy = py * py, zz = pz * pz;
  const F xy = px * py, xz = px * pz, yz = py * pz;
  const F wx = pw * px, wy = pw * py, wz = pw * pz;
  const F p[9] = {one - two * (yy + zz), two * (xy + wz),       two * (xz - wy),
                  two * (xy - wz),       one - two * (xx + zz), two * (yz + wx),
                  two * (xz + wy),       two * (yz - wx),       one - two * (xx + yy)};
  const F* f = in.axis;
  const F trace = ((p[0] * f[0] + p[1] * f[1]) + (p[2] * f[2] + p[3] * f[3])) +
                  ((p[4] * f[4] + p[5] * f[5]) + ((p[6] * f[6] + p[7] * f[7]) + p[8] * f[8]));
  // Kept: no patch frame, within the inner angle, or a trace that is not a number.
  out.kept = Ops::or_(Ops::not_(usable), Ops::not_(Ops::less(trace, Ops::splat(trace_inner))));
  if (Ops::all(out.kept))
    return out;
  out.replaced = Ops::less_equal(trace, Ops::splat(trace_outer));
  // The rotation from P to F: w = cos(a / 2) from the trace, the vector part from the sum of
  // p_i x f_i = 2 sin(a) n (only used between the angles, where w > 0.98).
  const F half = Ops::splat(0.5f), quarter = Ops::splat(0.25f);
  const F cross_x =
      ((p[1] * f[2] - p[2] * f[1]) + (p[4] * f[5] - p[5] * f[4])) + (p[7] * f[8] - p[8] * f[7]);
  const F cross_y =
      ((p[2] * f[0] - p[0] * f[2]) + (p[5] * f[3] - p[3] * f[5])) + (p[8] * f[6] - p[6] * f[8]);
  const F cross_z =
      ((p[0] * f[1] - p[1] * f[0]) + (p[3] * f[4] - p[4] * f[3])) + (p[6] * f[7] - p[7] * f[6]);
  const F w_half = half * Ops::sqrt(Ops::select(out.replaced, one, one + trace));
  const F sin_half =
      Ops::sqrt(Ops::select(out.replaced, zero, (Ops::splat(3.0f) - trace)) * quarter);
  const F t = Ops::clamp01((sin_half - Ops::splat(sin_half_inner)) *
                           Ops::splat(1.0f / (sin_half_outer - sin_half_inner)));
  const F keep_share = Ops::select(out.replaced, zero, one - t * t * (Ops::splat(3.0f) - two * t));
  const F vector_scale = keep_share * (quarter / w_half);
  const F u[3] = {cross_x * vector_scale, cross_y * vector_scale, cross_z * vector_scale};
  const F uw0 = keep_share * w_half + (one - keep_share);
  const F norm = one / Ops::sqrt(uw0 * uw0 + ((u[0] * u[0] + u[1] * u[1]) + u[2] * u[2]));
  const F uw = uw0 * norm;
  const F un[3] = {u[0] * norm, u[1] * norm, u[2] * norm};
  // v' = v + 2 w (u x v) + 2 u x (u x v) for P's x and z columns.
  auto rotate = [&](const F* v, F* r) {
    const F c[3] = {un[1] * v[2] - un[2] * v[1], un[2] * v[0] - un[0] * v[2],
                    un[0] * v[1] - un[1] * v[0]};
    const F cc[3] = {un[1] * c[2] - un[2] * c[1], un[2] * c[0] - un[0] * c[2],
                     un[0] * c[1] - un[1] * c[0]};
    for (int i = 0; i < 3; ++i)
      r[i] = v[i] + two * (uw * c[i] + cc[i]);
  };
  F rx[3], rz[3];
  rotate(p, rx);
  rotate(p + 6, rz);
  const F z_scale = one / Ops::sqrt((rz[0] * rz[0] + rz[1] * rz[1]) + rz[2] * rz[2]);
  const F z[3] = {rz[0] * z_scale, rz[1] * z_scale, rz[2] * z_scale};
  const F along = (rx[0] * z[0] + rx[1] * z[1]) + rx[2] * z[2];
  const F xo[3] = {rx[0] - along * z[0], rx[1] - along * z[1], rx[2] - along * z[2]};
  const F x_scale = one / Ops::sqrt((xo[0] * xo[0] + xo[1] * xo[1]) + xo[2] * xo[2]);
  const F x[3] = {xo[0] * x_scale, xo[1] * x_scale, xo[2] * x_scale};
  out.axis[0] = x[0];
  out.axis[1] = x[1];
  out.axis[2] = x[2];
  out.axis[3] = z[1] * x[2] - z[2] * x[1];
  out.axis[4] = z[2] * x[0] - z[0] * x[2];
  out.axis[5] = z[0] * x[1] - z[1] * x[0];
  out.axis[6] = z[0];
  out.axis[7] = z[1];
  out.axis[8] = z[2];
  return out;
}

}  // namespace
}  // namespace pa::tangent_space::detail
