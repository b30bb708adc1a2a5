// Private to tangent_space: a cluster's best rotation (Horn's quaternion, its largest
// eigenvector found as QCP does) written once for a lane type (double for one cluster, a
// four-lane AVX2 register for four), so that fit_rotation and fit_rotations4 give the same bits.
// As guard_lanes.hpp: IEEE operations and selections only, internal linkage, included by
// guard_wide.cpp compiled for AVX2 and by patch_field.cpp without.
#pragma once

#include <cmath>
#include <cstdint>

namespace pa::tangent_space::detail {

// fit_rotation of `count` (at most 4) cross-covariances at once, four lanes per instruction, the
// same bits: m[j] is lane j's matrix row by row, upper_bound[j] its optional bound (0: none).
// Writes q[j] (w, x, y, z) and lambda[j]; returns the lanes fitted (bit j). Needs AVX2.
uint32_t fit_rotations4(const double m[][9], const double upper_bound[], uint32_t count,
                        double q[][4], double lambda[]);

namespace {

// Lane operations for one double; the four-lane versions live in guard_wide.cpp.
struct ScalarDoubleLane {
  using F = double;
  using Mask = bool;
  static F splat(double x) { return x; }
  static F sqrt(F x) { return std::sqrt(x); }
  static F abs(F x) { return std::fabs(x); }
  static Mask less(F a, F b) { return a < b; }
  static Mask less_equal(F a, F b) { return a <= b; }
  static Mask greater(F a, F b) { return a > b; }
  static F select(Mask m, F a, F b) { return m ? a : b; }
  static Mask and_(Mask a, Mask b) { return a && b; }
  static Mask and_not(Mask a, Mask b) { return a && !b; }
  static bool any(Mask m) { return m; }
};

// The 2x2 minors of rows (0, 1) and of rows (2, 3) of a 4x4 matrix (columns 01, 02, 03, 12, 13,
// 23): with them its determinant and adjugate take a few products each (Laplace expansion).
template <class F>
struct Minors2 {
  F top[6];
  F bottom[6];
};

template <class F>
[[gnu::always_inline]] inline Minors2<F> minors2(const F a[4][4]) {
  Minors2<F> m;
  int k = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++k) {
      m.top[k] = a[0][i] * a[1][j] - a[0][j] * a[1][i];
      m.bottom[k] = a[2][i] * a[3][j] - a[2][j] * a[3][i];
    }
  return m;
}

template <class F>
[[gnu::always_inline]] inline F determinant4(const Minors2<F>& m) {
  // Pairs of complementary column sets: 01|23, 02|13, 03|12, 12|03, 13|02, 23|01.
  return m.top[0] * m.bottom[5] - m.top[1] * m.bottom[4] + m.top[2] * m.bottom[3] +
         m.top[3] * m.bottom[2] - m.top[4] * m.bottom[1] + m.top[5] * m.bottom[0];
}

// The adjugate of a symmetric 4x4 matrix, row by row (row r equals column r).
template <class F>
[[gnu::always_inline]] inline void adjugate(const F a[4][4], const Minors2<F>& m, F out[4][4]) {
  const F* s = m.top;
  const F* c = m.bottom;
  out[0][0] = a[1][1] * c[5] - a[1][2] * c[4] + a[1][3] * c[3];
  out[0][1] = F{} - a[1][0] * c[5] + a[1][2] * c[2] - a[1][3] * c[1];
  out[0][2] = a[1][0] * c[4] - a[1][1] * c[2] + a[1][3] * c[0];
  out[0][3] = F{} - a[1][0] * c[3] + a[1][1] * c[1] - a[1][2] * c[0];
  out[1][0] = F{} - a[0][1] * c[5] + a[0][2] * c[4] - a[0][3] * c[3];
  out[1][1] = a[0][0] * c[5] - a[0][2] * c[2] + a[0][3] * c[1];
  out[1][2] = F{} - a[0][0] * c[4] + a[0][1] * c[2] - a[0][3] * c[0];
  out[1][3] = a[0][0] * c[3] - a[0][1] * c[1] + a[0][2] * c[0];
  out[2][0] = a[3][1] * s[5] - a[3][2] * s[4] + a[3][3] * s[3];
  out[2][1] = F{} - a[3][0] * s[5] + a[3][2] * s[2] - a[3][3] * s[1];
  out[2][2] = a[3][0] * s[4] - a[3][1] * s[2] + a[3][3] * s[0];
  out[2][3] = F{} - a[3][0] * s[3] + a[3][1] * s[1] - a[3][2] * s[0];
  out[3][0] = F{} - a[2][1] * s[5] + a[2][2] * s[4] - a[2][3] * s[3];
  out[3][1] = a[2][0] * s[5] - a[2][2] * s[2] + a[2][3] * s[1];
  out[3][2] = F{} - a[2][0] * s[4] + a[2][1] * s[2] - a[2][3] * s[0];
  out[3][3] = a[2][0] * s[3] - a[2][1] * s[1] + a[2][2] * s[0];
}

// Horn's quaternion of the cross-covariance m = sum rest_i deformed_i^T (row by row): the
// largest eigenvalue of Horn's symmetric matrix N by Newton on its characteristic polynomial
// l^4 - 2 |m|^2 l^2 - 8 det(m) l + det(N) from an upper bound (it descends monotonically to the
// largest root, all roots being real), started at the smaller of the Frobenius bound and the
// caller's; then the eigenvector as the row of the adjugate of N - lambda I (rank one, c v v^T)
// with the largest diagonal entry, the most accurate one. Fitted where the bound is positive and
// finite and the row is long enough to give a direction.
template <class Ops>
[[gnu::always_inline]] inline typename Ops::Mask fit_lanes(const typename Ops::F m[9],
                                                           typename Ops::F upper_bound,
                                                           typename Ops::F q[4],
                                                           typename Ops::F& lambda) {
  using F = typename Ops::F;
  const F zero = Ops::splat(0.0);
  const F sxx = m[0], sxy = m[1], sxz = m[2];
  const F syx = m[3], syy = m[4], syz = m[5];
  const F szx = m[6], szy = m[7], szz = m[8];
  const F n[4][4] = {
      {sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
      {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
      {szx - sxz, sxy + syx, F{} - sxx + syy - szz, syz + szy},
      {sxy - syx, szx + sxz, syz + szy, F{} - sxx - syy + szz},
  };
  F norm2 = zero;
  for (int k = 0; k < 9; ++k)
    norm2 = norm2 + m[k] * m[k];
  const F det_m = (m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])) +
                  m[2] * (m[3] * m[7] - m[4] * m[6]);
  const F c2 = Ops::splat(-2.0) * norm2;
  const F c1 = Ops::splat(-8.0) * det_m;
  const F c0 = determinant4(minors2(n));
  const F bound = Ops::splat(2.0) * Ops::sqrt(norm2);
  // bound > 0 and finite (not NaN, not infinite).
  const auto valid = Ops::and_(Ops::greater(bound, zero),
                               Ops::less_equal(bound, Ops::splat(1.7976931348623157e308)));
  const F start =
      Ops::select(Ops::greater(upper_bound, zero),
                  Ops::select(Ops::less(upper_bound, bound), upper_bound, bound), bound);
  F l = Ops::select(valid, start, zero);
  const F tolerance = Ops::splat(1e-11) * bound;
  auto active = valid;
  for (int iteration = 0; iteration < 80 && Ops::any(active); ++iteration) {
    const F l2 = l * l;
    const F p = l2 * l2 + c2 * l2 + c1 * l;
    const F poly = p + c0;
    const F dp = Ops::splat(4.0) * l2 * l + Ops::splat(2.0) * c2 * l + c1;
    active = Ops::and_(active, Ops::greater(dp, zero));
    const F step = Ops::select(active, poly / Ops::select(active, dp, Ops::splat(1.0)), zero);
    l = l - step;
    active = Ops::and_not(active, Ops::less_equal(Ops::abs(step), tolerance));
  }
  lambda = l;
  F a[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      a[i][j] = i == j ? n[i][j] - l : n[i][j];
  F adj[4][4];
  adjugate(a, minors2(a), adj);
  F row[4] = {adj[0][0], adj[0][1], adj[0][2], adj[0][3]};
  F largest = Ops::abs(adj[0][0]);
  for (int r = 1; r < 4; ++r) {
    const auto larger = Ops::greater(Ops::abs(adj[r][r]), largest);
    largest = Ops::select(larger, Ops::abs(adj[r][r]), largest);
    for (int c = 0; c < 4; ++c)
      row[c] = Ops::select(larger, adj[r][c], row[c]);
  }
  const F row2 = (row[0] * row[0] + row[1] * row[1]) + (row[2] * row[2] + row[3] * row[3]);
  const F length = Ops::sqrt(row2);
  const F scale = bound * bound * bound;
  const auto fitted = Ops::and_(Ops::and_(valid, Ops::greater(length, Ops::splat(1e-9) * scale)),
                                Ops::less_equal(row2, Ops::splat(1.7976931348623157e308)));
  const F inverse = Ops::select(fitted, Ops::splat(1.0) / length, zero);
  for (int c = 0; c < 4; ++c)
    q[c] = row[c] * inverse;
  return fitted;
}

}  // namespace
}  // namespace pa::tangent_space::detail
