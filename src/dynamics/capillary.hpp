// Liquid bridges in a packing: which pairs hold one, how much liquid each
// holds, and their forces in the force pass (docs/physics.md, section 14; the
// law of one bridge is contact/liquid_bridge.hpp).
//
// The liquid (a *choice*, `capillary.liquid_content`): every grain carries
// the volume L_i = w V_i of liquid, w the liquid content (volume of liquid
// per volume of solid, the paper's 0.5 %), and keeps it: the liquid stays on
// its grain, as a film when the grain has no bridge and split equally
// between its n_i bridges when it has some (the limit of a film that flows
// fast along the grain's surface compared with how often its contacts
// change). A bridge between i and j therefore holds
//     V_ij = L_i / n_i + L_j / n_j,
// and the liquid of the packing, sum of the bridges' volumes and the films of
// grains without a bridge, is sum_i L_i at every step, whatever forms or
// breaks: nothing is carried across a periodic boundary or a rebuild of the
// list but the flag of each pair.
//
// The bridge's state is one flag per pair of the Verlet list (the contact
// table's `bridged`): it forms when the pair touches (the pass's touching
// flag) and breaks when its gap exceeds the rupture distance of its volume
// (Lian et al. 1993). So that a bridge is never lost at a rebuild, the list
// is built with a skin of at least the rupture distance of the largest bridge
// the rule can make, 2 w V of the largest grain (largest_rupture_distance);
// a bridged pair the rebuild leaves out is one whose gap is beyond that, and
// would break anyway.
//
// The forces. The attraction F acts along the centres' line, F r / |r| on i
// and the opposite on j, no torque. A bridge between grains that touch pulls
// with its force at s = 0 (contact/liquid_bridge.hpp), a constant of the
// bridge, F_0 n (n the unit normal from i to j): the force pass adds it to the
// pair's contact force, in its lanes, with the law's own n (touching_pull(),
// per pair of the list; ForcePassInput::touching_pull), so that these
// bridges, most of a wet packing's, cost the pass one load and three products
// per contact, and are in its contact stress (docs/performance.md, "The
// touching bridges in the pass"). The bridges apart (the pass's touching flag clear)
// are evaluated by the force pass's per-block hook (ForcePassInput::body_forces)
// after the block's pairs and walls, from the pass's positions: those whose
// first grain the block holds, compacted, kLanes at a time (contact/lanes.hpp),
// element-wise IEEE operations whose bits do not depend on the lane, so that
// a bridge evaluated alone gets the same force. Their pulls are summed per
// grain, from zero, in pair order: a grain's bridges as j (ascending i, added
// by their first grain's block), then as i; the sum joins the grain's force
// when its block is done. A bridge whose first grain belongs to an earlier
// thread range is evaluated again, alone, by its second grain's range before
// its first block (if apart: the pass's cross pairs carry the touching ones,
// force_pass.hpp, and the test is the pass's, touching() on the same r_ij):
// those come first in that grain's pair order, so the sums, and the bits, are
// the same with any number of threads. The capillary stress of the bridges
// apart (1/V) sum f_j (x) r_ij (negative in tension) is summed per block of
// grains, lane by lane and then over the lanes in order, and over the blocks
// in block order; summary() gives that of all the bridges.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "contact/liquid_bridge.hpp"
#include "core/types.hpp"
#include "dynamics/capillary_params.hpp"
#include "dynamics/grains.hpp"
#include "dynamics/walls.hpp"
#include "geometry/neighbor_list.hpp"

namespace packwave {

/// What the bridges of a packing are at the grains' positions now.
struct BridgeSummary {
  Index bridges = 0;                  ///< pairs that hold a bridge
  Index wall_bridges = 0;             ///< grains held to a wall by a bridge (not in `bridges`)
  Index separated = 0;                ///< of which between grains that do not touch (gap > 0)
  double mean_force = 0.0;            ///< mean attraction of the bridges [N]
  Mat3 stress = Mat3::Zero();         ///< the bridges' part of the stress, positive in compression [Pa]
  double liquid_in_bridges = 0.0;     ///< sum of V_ij [m^3]
  double liquid_on_grains = 0.0;      ///< films of grains without a bridge [m^3]
  double liquid = 0.0;                ///< sum_i L_i [m^3]
  double smallest_volume_star = 0.0;  ///< min V_ij / R^3 of the bridges (0: none)
  double largest_volume_star = 0.0;   ///< max V_ij / R^3
  long formed = 0;                    ///< bridges formed since the simulation was made or read
  long ruptured = 0;                  ///< bridges broken past their rupture distance since then
  /// Bridged pairs a rebuild of the list left out since then: 0 unless the
  /// list's skin is shorter than a bridge's rupture distance (header).
  long lost = 0;
};

class Bridges {
 public:
  /// Each grain's bridges and their volumes, from the flags `bridged` of
  /// `pairs` (after a bridge forms or breaks, a rebuild, a restore);
  /// `block_size`: the grains of the force pass's blocks (for the stress sums).
  /// A grain's bridges with the walls (`walls`, null: none; their flags in
  /// WallContacts::bridged) share its liquid with its bridges to grains.
  void refresh(const CapillaryParams& p, std::span<const NeighborPair> pairs,
               std::span<const std::uint8_t> bridged, const Grains& grains, Index block_size,
               const WallSet* walls = nullptr);
  /// The force pass's hook for grains [b0, b1), block `block` of the thread
  /// range [range_begin, range_end): adds the forces of their bridges apart
  /// (`touching`: the pass's flags of the pairs of the list) at positions x
  /// (cell h), the block's stress, and marks the bridges past their rupture
  /// distance. A bridge is evaluated where its first grain i is, and its
  /// force added to both grains' sums (header); its second grain j, when it
  /// belongs to a later range, evaluates it again, the same operations on
  /// the same positions, before its range's first block (another thread may
  /// not have reached i). Then its bridges to the walls:
  /// the pull toward the wall on the grain, its reaction added to
  /// wall_force[w] (the block's sum for wall w).
  void add_forces(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                  const Mat3& h, const std::uint8_t* touching, Grains& grains, const WallSet* walls = nullptr,
                  Vec3* wall_force = nullptr);
  /// Per pair of the list: F_0, the pull of its bridge while its grains touch
  /// (its force at s <= 0), 0 without a bridge [N]; the force pass adds F_0 n
  /// to the touching pairs' force on i (header).
  [[nodiscard]] std::span<const double> touching_pull() const { return touching_pull_; }
  /// After the pass: a bridge forms on every touching pair without one and
  /// breaks where add_forces marked it; returns whether any flag changed.
  /// The same for the bridges to the walls (touching and bridged of `walls`).
  bool update(std::span<const std::uint8_t> touching, std::vector<std::uint8_t>& bridged,
              WallSet* walls = nullptr);
  /// The stress of the bridges apart of the last pass, blocks summed in
  /// block order [Pa] (the touching ones are in the pass's contact stress).
  [[nodiscard]] Mat3 stress(double volume) const;
  /// The bridges at branch vectors `branch(pair of the list)` [m] (the grains'
  /// positions now): their forces, gaps and stress, all of them, and their liquid.
  [[nodiscard]] BridgeSummary summary(double volume, const std::function<Vec3(Index pair)>& branch) const;
  /// The pair of the list of each bridge, ascending, and bridge b's law's
  /// constants (for the bridges as consumers see them: contact_view.hpp).
  [[nodiscard]] std::span<const Index> pairs() const { return bridge_pair_; }
  [[nodiscard]] const BridgeShape<double>& shape(Index b) const { return shape_[static_cast<size_t>(b)]; }
  [[nodiscard]] double volume(Index b) const { return volume_[static_cast<size_t>(b)]; }
  /// The law's constants of grain k's bridge (radius r) with `wall`, if it
  /// has one (WallContacts::bridged): the Derjaguin radius 2 R* of the wall's
  /// contact law, the grain's share of its liquid (a wall carries none).
  [[nodiscard]] BridgeShape<double> wall_shape(const Wall& wall, Index k, double r) const;
  [[nodiscard]] const LiquidBridgeParams& law() const { return params_.bridge; }
  /// `n` bridged pairs left out of a rebuilt list (they are gone with it).
  void note_lost(long n) { lost_ += n; }
  [[nodiscard]] Index count() const { return static_cast<Index>(bridge_pair_.size()); }
  /// Bridges between a grain and a wall.
  [[nodiscard]] Index wall_count() const { return wall_bridges_; }
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  void evaluate(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                const Mat3& h, const std::uint8_t* touching, Vec3* force);
  /// The bridges of grains [b0, b1) with the walls, their forces added.
  void evaluate_walls(Index b0, Index b1, const Vec3* x, const Grains& g, const WallSet& walls, Vec3* force,
                      Vec3* wall_force);
  struct Bridge {  // its grains, in one small record (12 bytes)
    Index i, j;
    ImageShift shift;
    bool imaged;  // shift is not zero
  };
  CapillaryParams params_;
  WillettFit fit_;
  std::vector<Index> first_as_i_;  // per grain (and one past): its first bridge as i (bridges sorted by i)
  std::vector<Index> first_as_j_;  // per grain (and one past), into as_j_ (CSR)
  struct AsJ {
    Index bridge, i;  // the bridge, and its first grain
  };
  std::vector<AsJ> as_j_;       // each grain's bridges as j, pairs ascending (read for an earlier range's i)
  std::vector<Bridge> bridge_;  // per bridge, pairs ascending
  std::vector<BridgeShape<double>> shape_;  // per bridge: its law's constants
  std::vector<double> radii_;               // per bridge: R_i + R_j [m]
  std::vector<Vec3> sum_;              // per grain: its bridges' forces as j of this pass, pair order [N]
  std::vector<Index> bridge_pair_;     // per bridge: its pair of the list
  std::vector<double> touching_pull_;  // per pair of the list: F_0 of its bridge, 0 without [N]
  std::vector<double> volume_;         // per bridge: V_ij
  std::vector<std::uint8_t> broken_;   // per bridge: past its rupture distance at the last pass
  std::vector<Mat3> block_stress_;     // per grain block: sum f_j (x) r_ij of the bridges whose i it holds
  std::vector<double> radius_star_;    // per bridge: the Derjaguin radius
  std::vector<Index> count_;           // scratch of refresh(): bridges per grain, then next slots
  std::vector<double> wall_share_;     // per grain: L_i / n_i, a bridge to a wall's volume [m^3]
  struct WallBridge {  // a grain's bridge to a wall, its law's constants fixed until the next refresh
    Index grain;
    BridgeShape<double> shape;
    bool broken;  // past its rupture distance at the last pass
  };
  std::vector<std::vector<WallBridge>> wall_list_;  // per wall: its bridges, grains ascending
  Index wall_bridges_ = 0;
  double liquid_in_wall_bridges_ = 0.0;
  double liquid_ = 0.0;
  double liquid_on_grains_ = 0.0;
  Index block_size_ = 1;
  long formed_ = 0;
  long ruptured_ = 0;
  long lost_ = 0;
};

}  // namespace packwave
