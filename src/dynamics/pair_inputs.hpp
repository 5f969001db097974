// What the force pass reads of a pair (dynamics/force_pass.cpp): the branch
// vector, the law's inputs gathered from rows into lanes (with the relative
// velocity), and the forgetting of a contact that opened. Each is the one
// expression of its quantity in the pass, so that every path through it (one
// range, several, the elastic law) gets the same bits. Internal to the force
// pass.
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

/// Where each lane's inputs are, one row per lane and vector (spare lanes
/// point at the last pair's): the branch r_ij, the pair's constants (a
/// PairConstants), its history (a ContactHistory) and both grains' velocities
/// v~ and spins of the pass, each grain's own or, for a grain of another range,
/// its ghost's (force_pass.hpp).
struct LaneRows {
  const double* branch[kLanes];
  const double* constants[kLanes];
  const double* history[kLanes];
  const double* vi[kLanes];
  const double* wi[kLanes];
  const double* vj[kLanes];
  const double* wj[kLanes];
};

/// The branch and the pair's constants as lanes: all that hertz_mindlin_elastic
/// reads (it has no use for m*).
[[gnu::always_inline]] inline void elastic_lanes(const LaneRows& rows, LawInput<Lanes>& in) {
  Lanes col[4];
  rows_to_lanes<3>(rows.branch, col);
  in.branch = {col[0], col[1], col[2]};
  rows_to_lanes<4>(rows.constants, col);
  in.reduced_radius = col[0];
  in.reduced_mass = col[1];
  in.radius_i = col[2];
  in.radius_j = col[3];
}

/// The full law's input as lanes (elastic_lanes, then the history, spins and
/// velocities): the one gathering of the force pass (its own
/// pairs and the cross pairs that reach a range), so both get the same bits.
/// The relative velocity v_j - v_i + L r_ij is formed in lanes, per component
/// and in this order for each lane; L r by the diagonal of L where L is
/// diagonal (core/diagonal_apply.hpp), otherwise by apply() lane by lane.
[[gnu::always_inline]] inline void law_lanes(const LaneRows& rows, const Mat3& L, bool diagonal,
                                             LawInput<Lanes>& in) {
  elastic_lanes(rows, in);
  Lanes col[4];
  rows_to_lanes<4>(rows.history, col);
  in.tangential_force = {col[0], col[1], col[2]};
  in.tangential_stiffness = col[3];
  rows_to_lanes<3>(rows.wi, col);
  in.omega_i = {col[0], col[1], col[2]};
  rows_to_lanes<3>(rows.wj, col);
  in.omega_j = {col[0], col[1], col[2]};
  Lanes vi[3], vj[3];
  rows_to_lanes<3>(rows.vi, vi);
  rows_to_lanes<3>(rows.vj, vj);
  Vec3T<Lanes> lr;
  if (diagonal) {
    lr = {L(0, 0) * in.branch.x, L(1, 1) * in.branch.y, L(2, 2) * in.branch.z};
  } else {
    for (int l = 0; l < kLanes; ++l) {
      const Vec3 a = apply(L, false, Vec3(in.branch.x[l], in.branch.y[l], in.branch.z[l]));
      lr.x[l] = a.x();
      lr.y[l] = a.y();
      lr.z[l] = a.z();
    }
  }
  in.relative_velocity = {(vj[0] - vi[0]) + lr.x, (vj[1] - vi[1]) + lr.y, (vj[2] - vi[2]) + lr.z};
}

/// A contact that opened: it forgets its history and its normal force.
[[gnu::always_inline]] inline void forget(ContactHistory& history, double& normal_force) {
  history = ContactHistory{};
  normal_force = 0.0;
}

}  // namespace packwave::pass_detail
