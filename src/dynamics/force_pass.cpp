// The range passes of the force pass (force_pass.hpp): the incoming cross
// pairs, then per block the screening, the law in lanes, the scatter, the
// walls' and bridges' hook and the stress, then the closing kick; the pass's
// set-up and parallel region are force_pass_region.cpp.
#include "dynamics/force_pass.hpp"

#include <algorithm>

#include "dynamics/force_pass_context.hpp"
#include "dynamics/pair_inputs.hpp"

namespace packwave {

namespace {
// Pairs ahead whose second grain's position the screening prefetches.
constexpr Index kPrefetch = 16;
// Below this many grains the grain data stays in a core's cache (L2) and the
// prefetches only cost (5 % at 4000 grains); above, they save 15-40 %
// (docs/performance.md, "Size").
constexpr Index kPrefetchGrains = 16384;

/// The pull of the touching pairs' bridges added to their force on i, F_0 n
/// (dynamics/capillary.hpp), n the law's unit normal from i to j.
[[gnu::always_inline]] inline void add_touching_pull(Lanes pull, const Vec3T<Lanes>& n, Vec3T<Lanes>& f) {
  f.x += pull * n.x;
  f.y += pull * n.y;
  f.z += pull * n.z;
}

}  // namespace

using pass_detail::Branches;
using pass_detail::elastic_lanes;
using pass_detail::forget;
using pass_detail::LaneRows;
using pass_detail::law_lanes;

template <bool kElastic, bool kWet>
void ForcePass::incoming(const Context& c, int t) {
  const auto pairs = c.in.pairs;
  const HertzMindlinParams law = c.in.law;
  const Mat3 L = c.in.velocity_gradient;
  const double dt = c.in.dt;
  const bool diagonal = c.diagonal;
  const double* const pull = c.in.touching_pull;
  Grains& g = c.grains;
  // The cross pairs that reach this thread's grains come first in pair order
  // (their first grain belongs to an earlier thread): evaluated here again, from
  // the history before the pass (their owner updates the table) and the ghost
  // of their first grain, for the share of their second grain. Screened, then
  // kLanes at a time by the law of the owner's lanes (the same bits: header),
  // added in pair order.
  std::vector<Screened>& list = screened_[t];
  list.resize(static_cast<size_t>(incoming_begin_[t + 1] - incoming_begin_[t]));
  Index m = 0;
  for (Index q = incoming_begin_[t]; q < incoming_begin_[t + 1]; ++q) {
    const Index slot = incoming_[q];
    const NeighborPair& pr = pairs[cross_[slot]];
    const Index ghost = ghost_of_[pr.i];
    const Vec3 r = c.branch.between(ghosts_[ghost].x, position_[pr.j], pr, cross_[slot]);
    list[m] = {slot, ghost, r};  // here `pair` holds the slot of cross_, `ghost` the first grain's
    const PairConstants& k = c.table.constants[cross_[slot]];
    m += touching(r, k.radius_i + k.radius_j) ? 1 : 0;
  }
  for (Index e0 = 0; e0 < m; e0 += kLanes) {
    const int lanes = static_cast<int>(std::min<Index>(kLanes, m - e0));
    LaneRows rows;  // as the owner's (gather_lanes), from the ghost of i and the history's copy
    for (int l = 0; l < kLanes; ++l) {
      const Screened& s = list[e0 + std::min(l, lanes - 1)];  // spare lanes repeat the last pair
      const Index p = cross_[s.pair];
      const NeighborPair& pr = pairs[p];
      rows.branch[l] = s.branch.data();
      rows.constants[l] = &c.table.constants[p].reduced_radius;
      if constexpr (!kElastic) {
        rows.history[l] = cross_history_[s.pair].tangential_force.data();
        rows.vi[l] = ghosts_[s.ghost].v.data();
        rows.wi[l] = ghosts_[s.ghost].w.data();
        rows.vj[l] = g.velocity[pr.j].data();
        rows.wj[l] = g.omega[pr.j].data();
      }
    }
    LawInput<Lanes> in;
    if constexpr (kElastic)
      elastic_lanes(rows, in);
    else
      law_lanes(rows, L, diagonal, in);
    LawOutput<Lanes> res = kElastic ? hertz_mindlin_elastic(law, in) : hertz_mindlin_touching(law, in, dt);
    if constexpr (kWet) {
      Lanes a;
      for (int l = 0; l < kLanes; ++l) a[l] = pull[cross_[list[e0 + std::min(l, lanes - 1)].pair]];
      add_touching_pull(a, res.normal, res.force_on_i);
    }
    for (int l = 0; l < lanes; ++l) {
      const Index j = pairs[cross_[list[e0 + l].pair]].j;
      g.force[j] -= Vec3(res.force_on_i.x[l], res.force_on_i.y[l], res.force_on_i.z[l]);
      if constexpr (!kElastic) g.torque[j] += Vec3(res.torque_j.x[l], res.torque_j.y[l], res.torque_j.z[l]);
      ++contact_count_[j];
    }
  }
}

void ForcePass::range_pass(const Context& c, int t) {
  // Only the elastic normal force is left (hertz_mindlin.hpp,
  // hertz_mindlin_elastic): the short law, without the velocities. A dry
  // pass is compiled without the bridges' pulls (kWet): their test and the
  // law's normal kept for them cost a dry pass 2 % (docs/performance.md, "The
  // touching bridges in the pass").
  const bool elastic = c.in.law.friction == 0.0 && (c.in.law.damping_ratio == 0.0 || c.in.at_rest);
  const bool wet = c.in.touching_pull != nullptr;
  auto with = [&]<bool kSeveral, bool kElastic>() {
    if (wet)
      range_pass_with<kSeveral, kElastic, true>(c, t);
    else
      range_pass_with<kSeveral, kElastic, false>(c, t);
  };
  if (threads_ > 1) {
    if (elastic)
      with.template operator()<true, true>();
    else
      with.template operator()<true, false>();
  } else {
    if (elastic)
      with.template operator()<false, true>();
    else
      with.template operator()<false, false>();
  }
}

// The parts of range_pass_with(), forced inline into its eight instantiations:
// the pass stays one function, with no call in its loops.
template <bool kSeveral, bool kElastic>
[[gnu::always_inline]] inline Index ForcePass::screen_block(const Context& c, Index g1, Index p0, Index p1,
                                                            std::vector<Screened>& list) {
  const auto pairs = c.in.pairs;
  Grains& g = c.grains;
  ContactTable& table = c.table;
  const bool prefetch = g.size() > kPrefetchGrains;
  // Screening: every pair is written to the list, and the list advances only
  // past touching ones (no branch on the outcome). What the loop reads and
  // writes goes through local pointers: its byte stores (`touching`) may alias
  // any object, and through the members the compiler read every pointer again
  // after each of them (docs/performance.md, "Local pointers in the pass").
  list.resize(static_cast<size_t>(p1 - p0));
  const NeighborPair* const pair_at = pairs.data();
  const PairConstants* const constants = table.constants.data();
  const Vec3* const position = position_.data();
  std::uint8_t* const touched = table.touching.data();
  Screened* const out = list.data();
  const Branches branch = c.branch;
  Index m = 0;
  for (Index p = p0; p < p1; ++p) {
    const NeighborPair& pr = pair_at[p];
    // In a large packing some second grains are far along the curve, out of
    // cache: ask for the position of the pair kPrefetch ahead, and for what
    // the law and the scatter will read of this pair's second grain.
    if (prefetch) {
      if (p + kPrefetch < p1) __builtin_prefetch(&position[pair_at[p + kPrefetch].j]);
      if constexpr (!kElastic) {  // the elastic law reads no velocity, adds no torque
        __builtin_prefetch(&g.velocity[pr.j]);
        __builtin_prefetch(&g.omega[pr.j]);
        __builtin_prefetch(&g.torque[pr.j], 1);
      }
      __builtin_prefetch(&g.force[pr.j], 1);
    }
    // A cross pair: its second grain belongs to a later range, and is read
    // from its ghost (ghost_of_ is 0 for a grain that none has).
    Index ghost = 0;
    Vec3 r;
    if constexpr (kSeveral) {
      ghost = pr.j >= g1 ? ghost_of_[pr.j] : 0;
      r = branch.between(position[pr.i], ghost != 0 ? ghosts_[ghost].x : position[pr.j], pr, p);
    } else {
      r = branch(pr, p);
    }
    const bool touches = touching(r, constants[p].radius_i + constants[p].radius_j);
    // One comparison, and one branch, on a contact that opened (touching
    // before, 1 > 0 now; rare): written as `!touches && table.touching[p]`
    // (or with `&`) the compiler branched on one of the two first, a coin
    // toss in a packing, and which one changed with unrelated edits
    // (docs/performance.md, "Measurements moved out of the source").
    if (touched[p] > static_cast<std::uint8_t>(touches ? 1 : 0))
      forget(table.history[p], table.normal_force[p]);
    touched[p] = touches ? 1 : 0;
    out[m] = {p, ghost, r};
    m += touches ? 1 : 0;
  }
  return m;
}

template <bool kSeveral, bool kElastic>
[[gnu::always_inline]] inline void ForcePass::gather_lanes(const Context& c, const Screened* batch, int lanes,
                                                           LawInput<Lanes>& in) const {
  const auto pairs = c.in.pairs;
  const Mat3 L = c.in.velocity_gradient;
  const bool diagonal = c.diagonal;
  const Grains& g = c.grains;
  const ContactTable& table = c.table;
  // The rows of each lane's vectors, then as lanes by transposes
  // (pair_inputs.hpp, law_lanes): the grains' own velocities and spins (the
  // closing kick comes after the pairs), but for the second grain of a cross
  // pair, its ghost's.
  LaneRows rows;
  for (int l = 0; l < kLanes; ++l) {
    const Screened& s = batch[std::min(l, lanes - 1)];  // spare lanes repeat the last pair
    rows.branch[l] = s.branch.data();
    rows.constants[l] = &table.constants[s.pair].reduced_radius;
    if constexpr (!kElastic) {
      const NeighborPair& pr = pairs[s.pair];
      const Vec3* vj = &g.velocity[pr.j];
      const Vec3* wj = &g.omega[pr.j];
      if constexpr (kSeveral) {
        if (s.ghost != 0) {
          vj = &ghosts_[s.ghost].v;
          wj = &ghosts_[s.ghost].w;
        }
      }
      rows.history[l] = table.history[s.pair].tangential_force.data();
      rows.vi[l] = g.velocity[pr.i].data();
      rows.wi[l] = g.omega[pr.i].data();
      rows.vj[l] = vj->data();
      rows.wj[l] = wj->data();
    }
  }
  if constexpr (kElastic)
    elastic_lanes(rows, in);
  else
    law_lanes(rows, L, diagonal, in);
}

template <bool kSeveral, bool kElastic, bool kWet>
[[gnu::always_inline]] inline std::array<Lanes, 9> ForcePass::contact_law_block(const Context& c,
                                                                                const Screened* list,
                                                                                Index m) {
  const auto pairs = c.in.pairs;
  const HertzMindlinParams law = c.in.law;  // a local copy: no aliasing with the outputs
  const double dt = c.in.dt;
  const double* const pull = c.in.touching_pull;
  Grains& g = c.grains;
  ContactTable& table = c.table;
  // The contact law on the touching pairs, kLanes at a time, then added to
  // the grains in pair order (to the first grain only for a cross pair).
  // The contact stress of the block, -sum f_i (x) r_ij, summed per lane (the
  // lanes of a block are the same whatever the thread count), then over the
  // lanes in lane order.
  std::array<Lanes, 9> lane_stress;
  lane_stress.fill(Lanes{} * 0.0);
  // The pairs of a grain i as first grain are consecutive: its force, torque
  // and count stay in registers while they last (the same additions in the
  // same order as in memory, without a store and reload between them).
  Vec3 sink_force = Vec3::Zero(), sink_torque = Vec3::Zero();
  std::uint16_t sink_count = 0;
  Index cur = -1;
  Vec3 f_cur = Vec3::Zero();
  Vec3 t_cur = Vec3::Zero();
  int n_cur = 0;
  auto flush = [&]() __attribute__((always_inline)) {
    if (cur < 0) return;
    g.force[cur] = f_cur;
    g.torque[cur] = t_cur;
    contact_count_[cur] = static_cast<std::uint16_t>(n_cur);
  };
  auto take = [&](Index i) __attribute__((always_inline)) {
    if (i == cur) return;
    flush();
    cur = i;
    f_cur = g.force[i];
    t_cur = g.torque[i];
    n_cur = contact_count_[i];
  };
  for (Index e0 = 0; e0 < m; e0 += kLanes) {
    const int lanes = static_cast<int>(std::min<Index>(kLanes, m - e0));
    LawInput<Lanes> in;
    gather_lanes<kSeveral, kElastic>(c, list + e0, lanes, in);
    LawOutput<Lanes> res = kElastic ? hertz_mindlin_elastic(law, in) : hertz_mindlin_touching(law, in, dt);
    if constexpr (kWet) {
      Lanes a;
      for (int l = 0; l < kLanes; ++l) a[l] = pull[list[e0 + std::min(l, lanes - 1)].pair];
      add_touching_pull(a, res.normal, res.force_on_i);
    }
    Vec3T<Lanes> f_stress = res.force_on_i;  // spare lanes 0
    for (int l = 0; l < kLanes; ++l)
      if (l >= lanes) f_stress.x[l] = f_stress.y[l] = f_stress.z[l] = 0.0;
    for (int l = 0; l < lanes; ++l) {
      const Screened& s = list[e0 + l];
      const NeighborPair& pr = pairs[s.pair];
      take(pr.i);
      const Vec3 f(res.force_on_i.x[l], res.force_on_i.y[l], res.force_on_i.z[l]);
      f_cur += f;
      // The elastic law's torques are zeros, which a sum from +0 never
      // keeps (hertz_mindlin.hpp): the grains' torques stay +0 unadded.
      if constexpr (!kElastic) t_cur += Vec3(res.torque_i.x[l], res.torque_i.y[l], res.torque_i.z[l]);
      ++n_cur;
      // j > i: never the grain in registers; a cross pair's j is a later
      // range's (its owner adds the share), and its contribution goes to a
      // sink, so that the loop has no branch. One range has no cross pairs,
      // and its loop no sink (without this split the one-barrier pass was
      // slower on one thread than the two-barrier pass before it:
      // docs/performance.md, "Two threads").
      const bool mine = !kSeveral || s.ghost == 0;
      Vec3& f_j = mine ? g.force[pr.j] : sink_force;
      Vec3& t_j = mine ? g.torque[pr.j] : sink_torque;
      std::uint16_t& n_j = mine ? contact_count_[pr.j] : sink_count;
      f_j -= f;
      if constexpr (!kElastic) t_j += Vec3(res.torque_j.x[l], res.torque_j.y[l], res.torque_j.z[l]);
      ++n_j;
      table.normal_force[s.pair] = res.normal_total[l];
      ContactHistory& hist = table.history[s.pair];
      hist.tangential_force = {res.tangential_force.x[l], res.tangential_force.y[l],
                               res.tangential_force.z[l]};
      hist.tangential_stiffness = res.tangential_stiffness[l];
    }
    // f_j (x) r_ij, f_j = -f_i
    const Vec3T<Lanes>& r = in.branch;
    const Lanes* fa[3] = {&f_stress.x, &f_stress.y, &f_stress.z};
    const Lanes* rb[3] = {&r.x, &r.y, &r.z};
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 3; ++k) lane_stress[3 * a + k] -= *fa[a] * *rb[k];
  }
  flush();  // the last grain of the block
  return lane_stress;
}

[[gnu::always_inline]] inline Mat3 ForcePass::block_stress(const std::array<Lanes, 9>& lane_stress,
                                                           const Grains& g, Index b0, Index b1) {
  // The lanes summed in lane order (force_pass.hpp), then the kinetic part m v~ (x) v~.
  Mat3 acc;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double sum = 0.0;
      for (int l = 0; l < kLanes; ++l) sum += lane_stress[3 * a + b][l];
      acc(a, b) = sum;
    }
  for (Index k = b0; k < b1; ++k) acc.noalias() += g.mass[k] * g.velocity[k] * g.velocity[k].transpose();
  return acc;
}

[[gnu::always_inline]] inline void ForcePass::closing_kick(const Context& c, Index g0, Index g1) {
  // The closing half kick, and the damping of free grains: every contribution
  // to these grains is in. The factor is picked without a branch (whether a gas
  // grain touches something is a coin toss: this loop held a quarter of the
  // elastic gas's pass, its samples at that branch's targets), via local pointers.
  const double half = 0.5 * c.in.dt;
  const double factor_of[2] = {c.in.kick_factor_all, c.in.kick_factor_free};
  const double* const grain_factor = c.in.grain_kick_factor;
  const double* const inverse_mass = c.in.inverse_mass;
  const double* const inverse_inertia = c.in.inverse_inertia;
  const std::uint16_t* const count = contact_count_.data();
  const std::uint16_t free_below = c.in.free_contacts;
  Vec3* const velocity = c.grains.velocity.data();
  Vec3* const omega = c.grains.omega.data();
  const Vec3* const force = c.grains.force.data();
  const Vec3* const torque = c.grains.torque.data();
  // Without damping (the elastic gas of the mixing) every factor is 1, and a
  // product by 1 is the value itself: left out.
  const bool undamped = factor_of[0] == 1.0 && factor_of[1] == 1.0 && !grain_factor;
  for (Index k = g0; k < g1; ++k) {
    velocity[k] += (half * inverse_mass[k]) * force[k];
    omega[k] += (half * inverse_inertia[k]) * torque[k];
    if (undamped) continue;
    double f = factor_of[count[k] < free_below ? 1 : 0];
    if (grain_factor) f *= grain_factor[k];
    velocity[k] *= f;
    omega[k] *= f;
  }
}

template <bool kSeveral, bool kElastic, bool kWet>
void ForcePass::range_pass_with(const Context& c, int t) {
  // The incoming shares, then by block the screening, the law, the stress; the kick.
  Grains& g = c.grains;
  const Index g0 = thread_grain_begin_[t];
  const Index g1 = thread_grain_begin_[t + 1];
  // Sums from zero: the incoming shares and the pairs add in pair order (header).
  for (Index k = g0; k < g1; ++k) {
    g.force[k].setZero();
    g.torque[k].setZero();
    contact_count_[k] = 0;
  }
  if constexpr (kSeveral) incoming<kElastic, kWet>(c, t);
  std::vector<Screened>& list = screened_[t];
  for (Index b0 = g0; b0 < g1; b0 += kGrainBlock) {
    const Index b1 = std::min(g1, b0 + kGrainBlock);
    const Index p0 = pair_begin_by_grain_[b0], p1 = pair_begin_by_grain_[b1];
    // A block without cross pairs (every block of the last range, most of the
    // others) reads no ghost and writes no sink: the one-range code, the same
    // bits (a pair's branch and law are the same from either), without the
    // ghost's pick in the gather of every pair (its cost: docs/performance.md,
    // "The blocks without cross pairs").
    Index m = 0;
    std::array<Lanes, 9> lane_stress;
    if (kSeveral && block_cross_[static_cast<size_t>(b0 / kGrainBlock)] != 0) {
      m = screen_block<kSeveral, kElastic>(c, g1, p0, p1, list);
      lane_stress = contact_law_block<kSeveral, kElastic, kWet>(c, list.data(), m);
    } else {
      m = screen_block<false, kElastic>(c, g1, p0, p1, list);
      lane_stress = contact_law_block<false, kElastic, kWet>(c, list.data(), m);
    }
    if (c.in.body_forces)
      c.in.body_forces(g0, g1, b0, b1, b0 / kGrainBlock, position_.data(), contact_count_.data());
    block_stress_[static_cast<size_t>(b0 / kGrainBlock)] = block_stress(lane_stress, g, b0, b1);
  }
  if (c.in.kick) closing_kick(c, g0, g1);
}

}  // namespace packwave
