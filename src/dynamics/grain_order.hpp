// The numbering of the grains, as the force pass sees it. The pass gives each
// thread a contiguous range of grain indices (force_pass.hpp), and the pairs
// whose two grains lie in different ranges cost a ghost and a second
// evaluation: a numbering in which neighbours in space are far apart in index
// makes most pairs cross pairs. packwave numbers what it makes along a Morton
// curve (granular_gas.hpp, replicate.hpp), but a packing read from a file
// (another program's, in the order of its atom IDs) may come in any order: on
// the 4000-grain D packing shuffled, two threads took 4.5 times as long as one
// (docs/performance.md, "Any packing"). So the commands that step a packing
// first measure its order, and renumber it along a Morton curve when its
// neighbours are spread much wider in index than that curve would put them.
#pragma once

#include "dynamics/simulation.hpp"

namespace packwave {

/// How the numbering spreads neighbours: the mean |i - j| over the pairs of
/// the neighbour list, in the current numbering (`current`) and along a
/// Morton curve through bins of one mean diameter (`morton`), in grains; and
/// whether renumber_if_scattered() renumbers it (`scattered`, below).
struct GrainOrderSpread {
  double current = 0.0;
  double morton = 0.0;
  bool scattered = false;
};
[[nodiscard]] GrainOrderSpread grain_order_spread(const Simulation& sim);

/// A numbering whose neighbours are spread more than this many times wider
/// than along the Morton curve is renumbered. The mean over a Morton curve is
/// dominated by the curve's long jumps (about N / 16 at 4000 grains), and a
/// random order's is N / 3: 5.3 times wider at 4000 grains, more at larger N;
/// the states packwave prepares stay within 1.2 of their curve after the
/// preparations' motion, and a lattice numbered row by row is narrower than
/// its curve (docs/performance.md, "Any packing").
inline constexpr double kRenumberSpread = 2.0;

/// Renumbers `sim` along a Morton curve (its grains, pairs, histories and
/// bridges, and its contacts and bridges with the walls, as replicate() with
/// one tile) when it is scattered and has at least `min_grains` grains: its
/// spread exceeds `spread` (kRenumberSpread) times its curve's (a laboratory's sample,
/// numbered in the order its beads were poured, is 4.9 times its curve at
/// 32 000 beads: docs/performance.md, "The order of a poured sample");
/// returns whether it did. Depends on the state alone, not on the thread
/// count, so the bits stay the same for any number of threads; a renumbered
/// state is not scattered, so a resumed run does not renumber again.
bool renumber_if_scattered(Simulation& sim, Index min_grains = 0, double spread = kRenumberSpread);

}  // namespace packwave
