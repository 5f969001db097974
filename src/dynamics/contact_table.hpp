// The contact table: what the simulation keeps for each pair of the Verlet
// list, in arrays parallel to the list (pair p of the list is entry p of every
// array). It moves with the list: a rebuild carries each entry to the new index
// of the same (i, j, image) pair, through NeighborList::previous_index().
//
// Per pair:
//   history        F_T and the last K_T (contact/hertz_mindlin.hpp)     [N, N/m]
//   normal_force   F_N = max(0, F_N^e + F_N^v) of the last evaluation    [N]
//   touching       1 when the pair touched at the last evaluation (the
//                  touching predicate of contact/hertz_mindlin.hpp)
//   constants      R*, m* and the two radii (fixed for a pair: computed at
//                  each build)                                        [m, kg, m, m]
//   image_code     the slot of the pair's image shift in the force pass's
//                  table of image vectors, or kNoImage
//   bridged        1 when the pair holds a liquid bridge (dynamics/capillary.hpp)
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "dynamics/grains.hpp"
#include "geometry/neighbor_list.hpp"

namespace packwave {

/// Image shifts with components in [-2, 2] have their Cartesian vector H n in
/// a table of kImageCount entries (refreshed at each force pass); others (which
/// the list builder never makes) are computed from H.
inline constexpr int kImageCount = 125;
inline constexpr std::uint8_t kNoImage = 255;
[[nodiscard]] inline std::uint8_t image_code(const ImageShift& n) {
  auto in = [](int v) { return v >= -2 && v <= 2; };
  if (!in(n.x) || !in(n.y) || !in(n.z)) return kNoImage;
  return static_cast<std::uint8_t>(((n.x + 2) * 5 + (n.y + 2)) * 5 + (n.z + 2));
}
/// The image shift of table slot c.
[[nodiscard]] inline Vec3 image_of_code(int c) {
  const int x = c / 25 - 2, y = (c / 5) % 5 - 2,
            z = c % 5 - 2;  // integer division: the digits of c in base 5
  return {double(x), double(y), double(z)};
}

/// What the force pass reads of a pair that is fixed while the list lasts, in
/// this order: it reads them as one row of four doubles (dynamics/pair_inputs.hpp,
/// rows_to_lanes).
struct PairConstants {
  double reduced_radius = 0.0;  ///< R* [m]
  double reduced_mass = 0.0;    ///< m* [kg]
  double radius_i = 0.0;        ///< [m]
  double radius_j = 0.0;        ///< [m]
};
static_assert(sizeof(PairConstants) == 4 * sizeof(double));

struct ContactTable {
  std::vector<ContactHistory> history;
  std::vector<double> normal_force;
  std::vector<std::uint8_t> touching;
  std::vector<PairConstants> constants;
  std::vector<std::uint8_t> image_code;
  std::vector<std::uint8_t> bridged;

  [[nodiscard]] std::size_t size() const { return history.size(); }

  /// After a rebuild of the list: entry p takes the state of the old entry
  /// previous[p] (or a fresh contact when it is -1 or there was no old list).
  void carry(std::span<const Index> previous, std::size_t pairs);
  /// The pairs' constants and image codes (after a build or a restore).
  void refresh_derived(std::span<const NeighborPair> pairs, const Grains& grains);
  /// Every contact forgets its history, force and bridge (the list is kept).
  void forget_all();
  /// Flags the pairs with a history as touching (a state restored from a file
  /// of version 1 to 3, which kept the forces but not always the flag: the pass
  /// relies on it to know which pairs have a history to forget).
  void mark_pairs_with_history();
  [[nodiscard]] std::size_t memory_bytes() const;
};

}  // namespace packwave
