// A periodic packing repeated k_x x k_y x k_z times: the packing of the cell
// H diag(k) whose grains are the copies of the original ones, grain for grain,
// with every pair of the neighbour list, its contact history and its liquid
// bridge copied. The
// copy is in the same state as the original (the same contacts, forces,
// velocities and stress), so a large packing in equilibrium costs the
// preparation of a small one; the throughput benchmarks use it to compare
// the cost per step at sizes from 4000 to 10^6 grains on the same physics
// (docs/performance.md). The copies are renumbered along a Morton curve.
//
// A pair (i, j, n) of the original, for the copy of i in tile a, joins the
// copy of j in tile b = a + n (mod k), with image shift m = floor((a + n) / k):
// then H diag(k) ((s_j + b) / k + m - (s_i + a) / k) = H (s_j + n - s_i),
// the same branch vector. When the new numbering puts the copy of j first,
// the pair is stored reversed, (j', i', -m), with F_T negated (the force of
// the other grain on the first one).
#pragma once

#include <array>

#include "dynamics/simulation.hpp"

namespace packwave {

/// Throws InputError unless every k is in [1, 1000] and the copy has fewer
/// than 2^31 grains. A sample in walls (not periodic across them) is only
/// renumbered: one tile, its gravity and walls kept and each grain's contact
/// and bridge with each wall under its new index; more tiles throw.
[[nodiscard]] Simulation replicate(const Simulation& sim, const std::array<int, 3>& times, int threads = 1);

}  // namespace packwave
