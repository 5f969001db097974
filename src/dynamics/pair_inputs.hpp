// What the force pass reads of a pair (dynamics/force_pass.cpp): the branch
// vector, the relative velocity, the law's input gathered into a lane, and the
// forgetting of a contact that opened. Each is the one expression of its
// quantity in the pass, so that every path through it (one range, several,
// the elastic law) gets the same bits. Internal to the force pass.
#pragma once

#include <array>
#include <cstdint>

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
                                                          bool diagonal, const std::array<double, 2>& reduced,
                                                          const ContactHistory& h) {
  return {lanes_of(r),
          lanes_of(relative_velocity(vi, vj, r, L, diagonal)),
          lanes_of(wi),
          lanes_of(wj),
          g.radius[p.i],
          g.radius[p.j],
          reduced[0],
          reduced[1],
          lanes_of(h.tangential_force),
          h.tangential_stiffness};
}

/// What hertz_mindlin_elastic reads of a pair, into lane l: the branch, the
/// radii, R*.
[[gnu::always_inline]] inline void set_geometry_lane(LawInput<Lanes>& in, int l, const Grains& g,
                                                     const NeighborPair& p, const Vec3& r,
                                                     const std::array<double, 2>& reduced) {
  in.branch.x[l] = r.x();
  in.branch.y[l] = r.y();
  in.branch.z[l] = r.z();
  in.radius_i[l] = g.radius[p.i];
  in.radius_j[l] = g.radius[p.j];
  in.reduced_radius[l] = reduced[0];
}

/// A contact that opened: it forgets its history and its normal force.
[[gnu::always_inline]] inline void forget(ContactHistory& history, double& normal_force) {
  history = ContactHistory{};
  normal_force = 0.0;
}

}  // namespace packwave::pass_detail
