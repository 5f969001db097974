// A x for a matrix A known to be diagonal or not: the one expression of the
// affine velocity L r_ij, of x = H s, of H^-1 v and of H (s - s_ref) in the
// integrator and the force pass, and of the neighbour search's H (s_j - s_i).
// Under isotropic or per-axis control L is
// diagonal (or zero), and so are H and H^-1 of an orthorhombic cell: then A x
// is the three products of the diagonal, the same values as the full product
// (whose other terms add exact zeros), for a third of the work.
#pragma once

#include "core/types.hpp"

namespace packwave {

[[nodiscard, gnu::always_inline]] inline bool is_diagonal(const Mat3& a) {
  return a(0, 1) == 0.0 && a(0, 2) == 0.0 && a(1, 0) == 0.0 && a(1, 2) == 0.0 && a(2, 0) == 0.0 &&
         a(2, 1) == 0.0;
}

[[nodiscard, gnu::always_inline]] inline Vec3 apply(const Mat3& a, bool diagonal, const Vec3& x) {
  if (diagonal) return {a(0, 0) * x.x(), a(1, 1) * x.y(), a(2, 2) * x.z()};
  return a * x;
}

}  // namespace packwave
