// The force pass: one traversal of the Verlet list that evaluates the contact
// law once per pair and adds its force and torques to both grains (Newton's
// third law), then the closing half kick of the step.
//
// The traversal is contact-centric over the pairs (sorted by first grain, then
// second), so each grain receives its contributions in ascending pair order;
// the threaded pass keeps that order exactly, and the result is the same bits
// for any number of threads:
//   - thread t owns a contiguous range of grains (whole blocks of kGrainBlock
//     grains, balanced by the cost of their pairs, a touching pair
//     1 + kTouchingCost times a screened one) and the pairs whose first grain
//     it owns;
//   - a pair whose second grain belongs to a later thread (a "cross" pair, a few
//     per cent of the list with grains numbered along a space-filling curve) is
//     evaluated twice: by the owner of its first grain, among its own pairs
//     (it updates the pair's entry of the contact table and adds the force to
//     the first grain only), and by the owner of its second grain, first of
//     all its pairs (they are all earlier in pair order than its own), for that
//     grain's share, from copies made before the barrier (share_boundary), since
//     the owner of the other grain overwrites them as it runs: the pair's
//     history before the pass, and the "ghost" of the first grain;
//   - a grain of a cross pair has a ghost, its position, velocity and spin of
//     the pass, which its owner writes before the barrier into a contiguous
//     block of its range; the other ranges read a grain of another range only
//     from its ghost, and the grains' own arrays stay with their core. On this
//     project's 2-core machine (AMD EPYC, a VM) two threads that write
//     disjoint chunks of 512 B-8 KiB of one array ran 2-5 times slower than
//     one, and a third of each half of a 4000-grain packing is in cross
//     pairs (docs/performance.md, "Two threads");
//   - the stress is summed per grain block, in pair order, and the blocks in
//     block order, whatever the thread count.
// In a time step the integrator's drift and the pass share one parallel
// region (drift_and_run) with one barrier: each thread drifts the grains of
// its own range and makes its copies, then, after the barrier, runs its
// pairs; what it writes is read again by the same core but for the grains of
// the cross pairs. A step whose drift calls for a rebuild of the list leaves
// the region after the drift, and the pass runs after the rebuild (run()).
// Within a block the pairs are first screened (touching or not) and the
// touching ones compacted, so the contact law runs kLanes contacts at a time
// (contact/lanes.hpp) in a loop without the unpredictable branch of the
// screening. The build forbids FMA contraction (-ffp-contract=off), so a pair
// evaluated in a lane or alone gives the same bits. With one range there are
// no cross pairs, and its pass is compiled without them (range_pass_with<false>:
// no ghosts, no sink in the scatter), so one thread pays nothing for the others;
// with several, so are the blocks that have none (block_cross_: every block of
// the last range, and most of the others' in a large packing).
// (docs/performance.md, "Two threads": one barrier per step, the same bits as
// the two-barrier pass before it.)
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "dynamics/contact_table.hpp"
#include "dynamics/grains.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

/// What the drift of a step says (dynamics/simulation.cpp): the largest
/// displacement of a grain, whether a value was not finite, whether a grain
/// moved far enough for a rebuild of the list.
struct DriftFlags {
  double max_displacement2 = 0.0;  ///< [m^2]
  int nonfinite = 0;
  int moved = 0;
  bool forces = false;  ///< drift_and_run(): the pass ran
  void combine(const DriftFlags& o) {
    max_displacement2 = std::max(max_displacement2, o.max_displacement2);
    nonfinite |= o.nonfinite;
    moved |= o.moved;
  }
};
/// The drift of grains [begin, end), adding to the flags.
using DriftRange = std::function<void(Index begin, Index end, DriftFlags& flags)>;

/// What one pass needs besides the grains and the contact table.
struct ForcePassInput {
  std::span<const NeighborPair> pairs;
  Mat3 cell;               ///< H [m]
  double volume = 1.0;     ///< det H [m^3]
  Mat3 velocity_gradient;  ///< L [1/s]
  HertzMindlinParams law;
  double dt = 0.0;  ///< [s]
  /// The closing half kick (step 7 of simulation.hpp), when `kick`: v~ += dt/2
  /// F/m, omega += dt/2 T/I, then the damping factors of grains that touch
  /// something (`kick_factor_all`) or are free, with fewer touching contacts
  /// than `free_contacts` (`kick_factor_free`).
  bool kick = false;
  double kick_factor_all = 1.0;
  double kick_factor_free = 1.0;
  std::uint16_t free_contacts = 1;  ///< fewer touching contacts than this: free (IntegrationParams)
  /// Per-grain damping factors exp(-gamma_k dt) of an absorbing layer
  /// (Simulation::set_grain_damping), applied on top of the others; null: none.
  const double* grain_kick_factor = nullptr;
  const double* inverse_mass = nullptr;
  const double* inverse_inertia = nullptr;
  /// Every grain at rest (velocity, spin and L zero), as in an energy
  /// minimiser's evaluations: with mu = 0 the law has no damping force to
  /// compute, and the pass runs hertz_mindlin_elastic (the same forces) without
  /// gathering velocities, as it does whenever mu = 0 and zeta = 0 (procedure
  /// C's mixing). Simulation::evaluate_forces sets it (docs/performance.md, "The
  /// elastic law").
  bool at_rest = false;
  /// Per pair of `pairs`: F_0 [N], the pull of the pair's liquid bridge while
  /// its grains touch (dynamics/capillary.hpp), 0 without one; null: none.
  /// The pass adds F_0 n (the law's unit normal from i to j) to each touching
  /// pair's force on i.
  const double* touching_pull = nullptr;
  /// Gravity, the walls (dynamics/walls.hpp) and the liquid bridges apart
  /// (dynamics/capillary.hpp; those of touching pairs are the pass's own,
  /// touching_pull above), added to the grains of each block of
  /// kGrainBlock grains once its pairs are done (every pair contribution to a
  /// block's grains is in by then: its pairs' first grains are in it or
  /// before it), before the closing kick, with the block's thread range (its
  /// earlier blocks are done, and what the hook wrote for them may be read;
  /// its later blocks and later ranges are not), the block's index (for sums in block
  /// order), the pass's positions and the contact counts; empty: none.
  std::function<void(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                     std::uint16_t* counts)>
      body_forces;
};

class ForcePass {
 public:
  // Grains per block of the stress sum; fixed so that the sum does not depend
  // on the number of threads (thread ranges are whole blocks).
  static constexpr Index kGrainBlock = 256;
  /// Thread ranges and cross pairs (see the header); after each
  /// rebuild of the list and when the thread count changes. `touching` (the
  /// contact table's flags, parallel to `pairs`; empty: unknown) weighs the
  /// ranges by the cost of their pairs.
  void partition(std::span<const NeighborPair> pairs, Index grains, int threads,
                 std::span<const std::uint8_t> touching = {});
  /// Forces, torques and, with `in.kick`, the closing half kick; updates the
  /// contact table; returns the stress (contact and kinetic parts) [Pa].
  Mat3 run(const ForcePassInput& in, Grains& grains, ContactTable& table);
  /// A step's drift and pass in one parallel region (more than one thread):
  /// each thread drifts the grains of the ranges it runs (`drift`,
  /// which must write the positions x = H s of positions()); after one
  /// barrier every thread combines the flags, and unless the list must be
  /// rebuilt first (`stale_list`, or a grain `moved`), the pass runs as run()
  /// does, its stress in `stress`. The flags say whether it ran (`forces`); if
  /// not, the caller rebuilds and calls run(). The same bits as the drift,
  /// then run().
  DriftFlags drift_and_run(const ForcePassInput& in, Grains& grains, ContactTable& table,
                           const DriftRange& drift, bool stale_list, Mat3& stress);

  /// The Cartesian positions x = H s of the next pass. The drift of the
  /// integrator writes them and says so (mark_positions_fresh); otherwise the
  /// pass computes them.
  [[nodiscard]] std::vector<Vec3>& positions() { return position_; }
  void mark_positions_fresh(bool fresh) { positions_fresh_ = fresh; }
  /// x = H s and the image table of the cell, serially (for pair_branch()
  /// right after a restore, before any pass).
  void refresh_geometry(const Mat3& h, std::span<const Vec3> reduced);
  /// r_ij of pair p as the last pass computed it (its positions and images).
  [[nodiscard]] Vec3 pair_branch(const NeighborPair& pair, Index p, const ContactTable& table,
                                 const Mat3& h) const;
  [[nodiscard]] int threads() const { return threads_; }
  /// Pairs of the partition whose grains two ranges own, and grains that have
  /// a ghost (what crosses between the threads each step).
  [[nodiscard]] Index cross_pair_count() const { return static_cast<Index>(cross_.size()); }
  [[nodiscard]] Index ghost_count() const { return static_cast<Index>(ghost_grain_.size()) - 1; }
  /// Each range's pairs' and incoming cross pairs' cost (partition's units:
  /// a screened pair 1, a touching one 6).
  [[nodiscard]] std::span<const std::int64_t> range_costs() const { return range_cost_; }
  /// How far one rebalance goes to the measured balance: half way (the timings
  /// of a shared machine scatter by a few per cent from pass to pass; the
  /// shares settle within three rebalances).
  static constexpr double kBalanceStep = 0.5;
  /// The shares after a rebalance: the ranges' measured cost per second (their
  /// `cost` over their `seconds`) is the share each would take for equal
  /// times; `shares` move kBalanceStep of the way to it, each held within
  /// [1/(2T), 2/T], normalised. Unchanged where a range has no time or no cost.
  [[nodiscard]] static std::vector<double> next_cost_shares(std::span<const double> shares,
                                                            std::span<const double> seconds,
                                                            std::span<const double> cost);
  /// Aim the split at these shares (sum 1, one per range) from the next
  /// partition on, as measured balances do.
  void set_cost_shares(std::vector<double> shares) { cost_share_ = std::move(shares); }
  /// Touching contacts per grain at the last pass.
  [[nodiscard]] std::span<const std::uint16_t> contact_counts() const { return contact_count_; }
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  struct Context;
  /// The copies the other ranges read while range t runs (the ghosts of its
  /// grains of cross pairs, cross_history_ of its cross pairs).
  void share_boundary(const Grains& g, const ContactTable& table, int t);
  /// The shares of the cross pairs that reach range t's grains, from the
  /// copies of share_boundary(); several ranges only.
  template <bool kElastic, bool kWet>
  void incoming(const Context& c, int t);
  void range_pass(const Context& c, int t);
  template <bool kSeveral, bool kElastic, bool kWet>
  void range_pass_with(const Context& c, int t);
  void refresh_images(const Mat3& h);
  void prepare(const ForcePassInput& in, Grains& grains, ContactTable& table);
  /// range_pass() of the ranges thread tid of nth runs (after share_boundary() of
  /// every range and a barrier).
  void ranges(const Context& c, int tid, int nth);
  [[nodiscard]] Mat3 stress(double volume) const;

  struct Screened {  // a touching pair of a block, after the screening
    Index pair;
    Index ghost;  // the ghost of its second grain when that belongs to a later range, else 0
    Vec3 branch;
  };
  struct Ghost {   // a grain of a cross pair as the other ranges read it
    Vec3 x, v, w;  // position, velocity v~ and spin of the pass
  };
  // The parts of range_pass_with(), each inlined into it (force_pass.cpp).
  /// The screening of pairs [p0, p1) (a block's; g1: the end of the range):
  /// updates the contact table's flags, forgets the contacts that opened, and
  /// compacts the touching pairs into `list`; returns their count.
  template <bool kSeveral, bool kElastic>
  Index screen_block(const Context& c, Index g1, Index p0, Index p1, std::vector<Screened>& list);
  /// The law's input of `lanes` screened pairs (spare lanes repeat the last).
  template <bool kSeveral, bool kElastic>
  void gather_lanes(const Context& c, const Screened* batch, int lanes, LawInput<Lanes>& in) const;
  /// The law on a block's m touching pairs, its forces, torques and counts added
  /// to the grains, the table updated; returns the block's contact stress per lane.
  template <bool kSeveral, bool kElastic, bool kWet>
  std::array<Lanes, 9> contact_law_block(const Context& c, const Screened* list, Index m);
  /// A block's stress: the lanes' contact parts summed, plus the kinetic part
  /// of grains [b0, b1).
  static Mat3 block_stress(const std::array<Lanes, 9>& lane_stress, const Grains& g, Index b0, Index b1);
  /// The closing half kick and damping of grains [g0, g1) (with `kick`).
  void closing_kick(const Context& c, Index g0, Index g1);
  int threads_ = 1;
  Index grains_ = -1;
  std::vector<Index> thread_grain_begin_;        // thread t owns [begin[t], begin[t+1])
  std::vector<Index> pair_begin_by_grain_;       // CSR of pairs by first grain
  std::vector<Index> cross_;                     // cross pairs, ascending
  std::vector<Index> cross_begin_;               // per thread (owner of i), into cross_
  std::vector<std::uint8_t> block_cross_;        // per grain block: 1 if it has a cross pair
  std::vector<Index> incoming_;                  // slots of cross_, grouped by owner of j, ascending
  std::vector<Index> incoming_begin_;            // per thread, into incoming_
  std::vector<ContactHistory> cross_history_;    // per slot of cross_: before this pass
  std::vector<Ghost> ghosts_;                    // per slot (slot 0 unused), this pass
  std::vector<Index> ghost_of_;                  // per grain: its ghost's slot, 0 if none
  std::vector<Index> ghost_grain_;               // per slot: the grain
  std::vector<Index> ghost_begin_;               // per range, into the slots (contiguous by range)
  std::array<Vec3, kImageCount> image_;          // H n for n in [-2, 2]^3, this pass
  std::vector<Vec3> position_;                   // x = H s, this pass
  bool positions_fresh_ = false;                 // position_ set by the drift, for this pass
  std::vector<std::vector<Screened>> screened_;  // per thread
  std::vector<Mat3> block_stress_;               // per grain block, contact + kinetic parts
  std::vector<std::uint16_t> contact_count_;     // touching contacts per grain, last pass
  struct alignas(64) PaddedFlags {               // one cache line per thread
    DriftFlags flags;
  };
  std::vector<PaddedFlags> drift_flags_;
  // The ranges' balance as measured (force_partition.cpp): the cost model of
  // partition() does not know what each core makes of its range (the first range
  // of a 32 000-grain packing ran 5 % slower per unit of cost), so the split
  // follows the measured seconds per unit of cost. Any split gives the same
  // bits (the header); only the time changes.
  struct alignas(64) RangeTime {  // one cache line per range: each thread writes its own
    double seconds = 0.0;         // in its ranges' drift, copies and pass, since the last rebalance
    double cost = 0.0;            // their cost (partition's units) summed over the same passes
  };
  std::vector<double> cost_share_;        // per range: the share of the cost the split aims at, sums to 1
  std::vector<std::int64_t> range_cost_;  // per range: its pairs' and incoming cross pairs' cost
  std::vector<RangeTime> range_time_;     // per range
  int timed_passes_ = 0;
  bool rebalance_ = false;  // new shares: partition again before the next pass
  /// After each pass of several ranges: the shares follow the measured rates
  /// every kBalancePasses passes.
  void balance_after_pass();
  void time_range(int t, double seconds) {
    range_time_[static_cast<size_t>(t)].seconds += seconds;
    range_time_[static_cast<size_t>(t)].cost += double(range_cost_[static_cast<size_t>(t)]);
  }
};

}  // namespace packwave
