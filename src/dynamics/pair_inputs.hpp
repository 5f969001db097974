// What the force pass reads of a pair (dynamics/force_pass.cpp): the branch
// vector, the relative velocity, the law's input gathered into a lane, and the
// forgetting of a contact that opened. Each is the one expression of its
// quantity in the pass, so that every path through it (one range, several,
// the elastic law) gets the same bits. Internal to the force pass.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#endif

#include "contact/hertz_mindlin.hpp"
#include "core/diagonal_apply.hpp"
#include "dynamics/contact_table.hpp"
#include "dynamics/grains.hpp"
#include "geometry/neighbor_list.hpp"

namespace packwave::pass_detail {

/// r_ij = x_j - x_i + H n, with x = H s the Cartesian positions of the pass:
/// the one expression of the branch vector in the force pass, so that
/// pair_branch() gets the same bits.
struct Branches {
  const Vec3* x;
  const Vec3* image;
  const std::uint8_t* code;
  Mat3 h;
  [[gnu::always_inline]] Vec3 operator()(const NeighborPair& p, Index k) const {
    return between(x[p.i], x[p.j], p, k);
  }
  /// The same from the two positions (one of them a ghost's, force_pass.hpp).
  [[gnu::always_inline]] Vec3 between(const Vec3& xi, const Vec3& xj, const NeighborPair& p, Index k) const {
    const Vec3 d = xj - xi;
    return code[k] != kNoImage ? Vec3(d + image[code[k]]) : Vec3(d + h * p.shift.as_vec());
  }
};

/// v_j - v_i + L r_ij: the one expression of the relative velocity. Written per
/// component: as an Eigen expression the compiler stored the diagonal product
/// L r in two halves and read it back as one 16-byte load, which the store
/// forwarding cannot serve; in the pass of several ranges that stall held a
/// large share of its samples (docs/performance.md, "Two threads"). The same
/// operations in the same order: the same bits.
[[gnu::always_inline]] inline Vec3 relative_velocity(const Vec3& vi, const Vec3& vj, const Vec3& r,
                                                     const Mat3& L, bool diagonal) {
  const Vec3 lr = apply(L, diagonal, r);
  return {(vj.x() - vi.x()) + lr.x(), (vj.y() - vi.y()) + lr.y(), (vj.z() - vi.z()) + lr.z()};
}

/// The law's input for a pair of the force pass: as law_input() of a
/// PairKinematics, with R* and m* from the contact table instead of two
/// divisions; the velocities and spins of the pass, each grain's own or, for a
/// grain of another range, its ghost's.
[[gnu::always_inline]] inline LawInput<double> pair_input(const Grains& g, const NeighborPair& p,
                                                          const Vec3& vi, const Vec3& wi, const Vec3& vj,
                                                          const Vec3& wj, const Vec3& r, const Mat3& L,
                                                          bool diagonal, const PairConstants& constants,
                                                          const ContactHistory& h) {
  return {lanes_of(r),
          lanes_of(relative_velocity(vi, vj, r, L, diagonal)),
          lanes_of(wi),
          lanes_of(wj),
          g.radius[p.i],
          g.radius[p.j],
          constants.reduced_radius,
          constants.reduced_mass,
          lanes_of(h.tangential_force),
          h.tangential_stiffness};
}

/// What hertz_mindlin_elastic reads of a pair, into lane l: the branch, the
/// radii, R*.
[[gnu::always_inline]] inline void set_geometry_lane(LawInput<Lanes>& in, int l, const Grains& g,
                                                     const NeighborPair& p, const Vec3& r,
                                                     const PairConstants& constants) {
  in.branch.x[l] = r.x();
  in.branch.y[l] = r.y();
  in.branch.z[l] = r.z();
  in.radius_i[l] = g.radius[p.i];
  in.radius_j[l] = g.radius[p.j];
  in.reduced_radius[l] = constants.reduced_radius;
}

/// Rows of kColumns consecutive doubles (3: a Vec3; 4: a ContactHistory, F_T
/// then K_T), one row per lane, as kColumns lane vectors: column c, lane l =
/// rows[l][c]. A copy, so the same bits whichever way it is made; with
/// AVX-512 by a transpose in registers (8 row loads, 11-12 shuffles, the
/// columns left in registers), which replaced 8 kColumns scalar loads and as
/// many stores into the lanes (docs/performance.md, "The law's inputs by
/// transposes").
template <int kColumns>
[[gnu::always_inline]] inline void rows_to_lanes(const double* const* rows, Lanes* columns) {
  static_assert(kColumns == 3 || kColumns == 4);
#if defined(__AVX512F__) && defined(__AVX512VL__)
  static_assert(kLanes == 8);
  auto row = [&](int l) __attribute__((always_inline)) {
    // A Vec3's three doubles only (a fourth may be past the array's end).
    return kColumns == 4 ? _mm256_loadu_pd(rows[l]) : _mm256_maskz_loadu_pd(0x7, rows[l]);
  };
  auto pair_of = [&](int a, int b) __attribute__((always_inline)) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(row(a)), row(b), 1);
  };
  // Rows (0, 2), (1, 3), (4, 6), (5, 7) in one register each, then the
  // 128-bit halves of columns (0, 2) and (1, 3) of rows 0-3 and 4-7
  // interleaved, then each column's four halves put in lane order.
  const __m512d z0 = pair_of(0, 2), z1 = pair_of(1, 3), z2 = pair_of(4, 6), z3 = pair_of(5, 7);
  const __m512d t0 = _mm512_unpacklo_pd(z0, z1), t1 = _mm512_unpackhi_pd(z0, z1);
  const __m512d t2 = _mm512_unpacklo_pd(z2, z3), t3 = _mm512_unpackhi_pd(z2, z3);
  columns[0] = std::bit_cast<Lanes>(_mm512_shuffle_f64x2(t0, t2, 0x88));
  columns[1] = std::bit_cast<Lanes>(_mm512_shuffle_f64x2(t1, t3, 0x88));
  columns[2] = std::bit_cast<Lanes>(_mm512_shuffle_f64x2(t0, t2, 0xDD));
  if constexpr (kColumns == 4) columns[3] = std::bit_cast<Lanes>(_mm512_shuffle_f64x2(t1, t3, 0xDD));
#else
  for (int l = 0; l < kLanes; ++l)
    for (int k = 0; k < kColumns; ++k) columns[k][l] = rows[l][k];
#endif
}
static_assert(sizeof(ContactHistory) == 4 * sizeof(double) &&
                  offsetof(ContactHistory, tangential_stiffness) == 3 * sizeof(double),
              "rows_to_lanes<4> reads a history as F_T then K_T");

/// A contact that opened: it forgets its history and its normal force.
[[gnu::always_inline]] inline void forget(ContactHistory& history, double& normal_force) {
  history = ContactHistory{};
  normal_force = 0.0;
}

}  // namespace packwave::pass_detail
