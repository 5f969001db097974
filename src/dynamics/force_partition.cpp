// The thread ranges of the force pass and its cross pairs (force_pass.hpp):
// which grains, and so which pairs, each thread runs, balanced by the times
// measured as the threads run them; the copies that cross between them each
// step (share_boundary); and the memory the pass and its partition hold.
#include "dynamics/force_pass.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace packwave {

namespace {
// Cost of a touching pair in a range's pass over a screened one, less one: the law's
// inputs gathered into lanes, the law and the scatter of its results against
// the screening alone (docs/performance.md, "Where the time goes": 59 % of
// the pass over 8365 touching pairs, 21 % over 14 902 screened ones).
constexpr std::int64_t kTouchingCost = 5;
// Passes between two rebalances of the ranges.
constexpr int kBalancePasses = 64;
}  // namespace

std::vector<double> ForcePass::next_cost_shares(std::span<const double> shares,
                                                std::span<const double> seconds,
                                                std::span<const double> cost) {
  const size_t nt = shares.size();
  // Cost per second of each range; the next shares in proportion, so that each
  // range's time is the same.
  std::vector<double> speed(nt, 0.0);
  double sum = 0.0;
  for (size_t t = 0; t < nt; ++t) {
    if (!(seconds[t] > 0.0 && cost[t] > 0.0)) return {shares.begin(), shares.end()};  // nothing to learn
    speed[t] = cost[t] / seconds[t];
    sum += speed[t];
  }
  std::vector<double> next(nt);
  double total = 0.0;
  for (size_t t = 0; t < nt; ++t) {
    // Within half and twice the even share: a range is never emptied by a
    // pause of its thread.
    const double target = std::clamp(speed[t] / sum, 0.5 / double(nt), 2.0 / double(nt));
    next[t] = shares[t] + kBalanceStep * (target - shares[t]);
    total += next[t];
  }
  for (double& f : next) f /= total;
  return next;
}

void ForcePass::balance_after_pass() {
  if (threads_ < 2 || ++timed_passes_ < kBalancePasses) return;
  const auto nt = static_cast<size_t>(threads_);
  std::vector<double> seconds(nt);
  std::vector<double> cost(nt);
  for (size_t t = 0; t < nt; ++t) {
    seconds[t] = range_time_[t].seconds;
    cost[t] = range_time_[t].cost;
  }
  std::vector<double> next = next_cost_shares(cost_share_, seconds, cost);
  timed_passes_ = 0;
  range_time_.assign(nt, RangeTime{});
  // A new partition only when a boundary would move by a quarter of a block
  // or more (the split is by whole blocks; a partition of 108 000 grains costs
  // about half a step).
  const double block = double(kGrainBlock) / double(std::max<Index>(grains_, 1));
  double moved = 0.0;
  for (size_t t = 0; t < nt; ++t) moved = std::max(moved, std::abs(next[t] - cost_share_[t]));
  if (moved < 0.25 * block) return;
  cost_share_ = std::move(next);
  rebalance_ = true;
}

void ForcePass::partition(std::span<const NeighborPair> pairs, Index n, int threads,
                          std::span<const std::uint8_t> touching) {
  threads_ = threads < 1 ? 1 : threads;
  grains_ = n;
  const auto np = static_cast<Index>(pairs.size());
  pair_begin_by_grain_.assign(static_cast<size_t>(n) + 1, 0);
  for (const NeighborPair& p : pairs) ++pair_begin_by_grain_[p.i + 1];
  for (Index k = 0; k < n; ++k) pair_begin_by_grain_[k + 1] += pair_begin_by_grain_[k];
  const int nt = threads_;
  const Index nblocks = (n + kGrainBlock - 1) / kGrainBlock;
  rebalance_ = false;
  if (static_cast<int>(cost_share_.size()) != nt) {
    cost_share_.assign(static_cast<size_t>(nt), 1.0 / double(nt));
    range_time_.assign(static_cast<size_t>(nt), RangeTime{});
    timed_passes_ = 0;
  }
  range_cost_.assign(static_cast<size_t>(nt), 0);
  if (nt == 1) {
    thread_grain_begin_ = {0, n};
  } else {
    // The cost of a range's pass: its pairs, a touching one (the law, the
    // gather and the scatter) kTouchingCost times a screened one.
    const bool weighted = touching.size() == pairs.size();
    auto cost = [&](Index p) -> std::int64_t { return 1 + (weighted && touching[p] ? kTouchingCost : 0); };
    std::vector<std::int64_t> cost_before(static_cast<size_t>(n) + 1, 0);  // of the pairs of grains < k
    for (Index p = 0; p < np; ++p) cost_before[pairs[p].i + 1] += cost(p);
    for (Index k = 0; k < n; ++k) cost_before[k + 1] += cost_before[k];
    // Thread ranges: whole grain blocks, each thread starting at the first
    // block boundary past its share of the cost. A cross pair (below) is
    // evaluated twice, by the owner of its first grain among its own pairs and
    // by the owner of its second grain for that grain's share, so a first split
    // at t W / T counts the incoming cross cost I_t of each range, and the
    // ranges are then drawn again at t (W + I) / T - I_0 - ... - I_(t-1) (with
    // two threads: (W + I) / 2, the second range the lighter in its own pairs).
    // t / T is the sum of the shares of the ranges before t, even until
    // balance_after_pass() has measured them. Any split gives the same bits.
    const std::int64_t total = cost_before[static_cast<size_t>(n)];
    auto split = [&](const std::vector<std::int64_t>& cross_before) {
      thread_grain_begin_.assign(static_cast<size_t>(nt) + 1, n);
      thread_grain_begin_[0] = 0;
      Index b = 0;
      const std::int64_t total_cross = cross_before[static_cast<size_t>(nt)];
      double before = 0.0;  // the shares of the ranges before t
      for (int t = 1; t < nt; ++t) {
        before += cost_share_[static_cast<size_t>(t) - 1];
        const auto target = static_cast<std::int64_t>(double(total + total_cross) * before) -
                            cross_before[static_cast<size_t>(t)];
        while (b < nblocks && cost_before[static_cast<size_t>(std::min(n, b * kGrainBlock))] < target) ++b;
        thread_grain_begin_[t] = std::min(n, b * kGrainBlock);
      }
    };
    auto count_cross = [&] {  // cumulative incoming cross cost of the ranges before each one
      std::vector<std::int64_t> incoming(static_cast<size_t>(nt), 0);
      for (int t = 0; t < nt; ++t) {
        const Index g1 = thread_grain_begin_[t + 1];
        for (Index p = pair_begin_by_grain_[thread_grain_begin_[t]]; p < pair_begin_by_grain_[g1]; ++p)
          if (pairs[p].j >= g1) {
            int u = t + 1;  // the owner of j
            while (u + 1 < nt && thread_grain_begin_[u + 1] <= pairs[p].j) ++u;
            incoming[static_cast<size_t>(u)] += cost(p);
          }
      }
      std::vector<std::int64_t> before(static_cast<size_t>(nt) + 1, 0);
      for (int t = 0; t < nt; ++t)
        before[static_cast<size_t>(t) + 1] =
            before[static_cast<size_t>(t)] + incoming[static_cast<size_t>(t)];
      return before;
    };
    split(std::vector<std::int64_t>(static_cast<size_t>(nt) + 1, 0));
    split(count_cross());
    const std::vector<std::int64_t> incoming = count_cross();
    for (int t = 0; t < nt; ++t)
      range_cost_[static_cast<size_t>(t)] = cost_before[static_cast<size_t>(thread_grain_begin_[t + 1])] -
                                            cost_before[static_cast<size_t>(thread_grain_begin_[t])] +
                                            incoming[static_cast<size_t>(t) + 1] -
                                            incoming[static_cast<size_t>(t)];
  }

  // Cross pairs (second grain owned by a later thread), by owner of the first
  // grain; then, for each thread, the cross pairs that reach its grains.
  cross_.clear();
  cross_begin_.assign(static_cast<size_t>(nt) + 1, 0);
  for (int t = 0; t < nt; ++t) {
    const Index g1 = thread_grain_begin_[t + 1];
    for (Index p = pair_begin_by_grain_[thread_grain_begin_[t]]; p < pair_begin_by_grain_[g1]; ++p)
      if (pairs[p].j >= g1) cross_.push_back(p);
    cross_begin_[t + 1] = static_cast<Index>(cross_.size());
  }
  // The blocks whose pairs read a ghost: the others run the pass of one range
  // (range_pass_with), whose gather has no ghost to pick.
  block_cross_.assign(static_cast<size_t>(nblocks), 0);
  for (const Index p : cross_) block_cross_[static_cast<size_t>(pairs[p].i / kGrainBlock)] = 1;
  incoming_.clear();
  incoming_begin_.assign(static_cast<size_t>(nt) + 1, 0);
  for (int t = 0; t < nt; ++t) {
    for (Index c = 0; c < static_cast<Index>(cross_.size()); ++c) {
      const Index j = pairs[cross_[c]].j;
      if (j >= thread_grain_begin_[t] && j < thread_grain_begin_[t + 1]) incoming_.push_back(c);
    }
    incoming_begin_[t + 1] = static_cast<Index>(incoming_.size());
  }
  cross_history_.resize(cross_.size());
  screened_.resize(static_cast<size_t>(nt));
  block_stress_.resize(static_cast<size_t>(nblocks));
  // Ghosts: a slot for each grain of a cross pair (read by another range),
  // contiguous by range, in grain order; slot 0 is no grain's. One range has
  // no cross pairs, and its pass reads no ghost.
  ghost_grain_.assign(1, -1);
  ghost_begin_.assign(static_cast<size_t>(nt) + 1, 1);
  ghost_of_.clear();
  if (nt > 1) {
    std::vector<std::uint8_t> shared(static_cast<size_t>(n), 0);
    for (const Index p : cross_) shared[pairs[p].i] = shared[pairs[p].j] = 1;
    ghost_of_.assign(static_cast<size_t>(n), 0);
    for (int t = 0; t < nt; ++t) {
      ghost_begin_[t] = static_cast<Index>(ghost_grain_.size());
      for (Index k = thread_grain_begin_[t]; k < thread_grain_begin_[t + 1]; ++k)
        if (shared[k]) {
          ghost_of_[k] = static_cast<Index>(ghost_grain_.size());
          ghost_grain_.push_back(k);
        }
    }
    ghost_begin_[nt] = static_cast<Index>(ghost_grain_.size());
  }
  ghosts_.resize(ghost_grain_.size());
}

void ForcePass::share_boundary(const Grains& g, const ContactTable& table, int t) {
  // What the other ranges read of this one while they run their pairs: the
  // ghosts of its grains of cross pairs (position, velocity and spin of the
  // pass: the closing kick then overwrites the grains'), and the history of its
  // cross pairs before this pass updates it; both contiguous, so that they
  // cross to the other cores as whole lines and the grains' own arrays stay
  // with this core (force_pass.hpp).
  for (Index s = ghost_begin_[t]; s < ghost_begin_[t + 1]; ++s) {
    const Index k = ghost_grain_[s];
    ghosts_[s] = {position_[k], g.velocity[k], g.omega[k]};
  }
  for (Index k = cross_begin_[t]; k < cross_begin_[t + 1]; ++k) cross_history_[k] = table.history[cross_[k]];
}

void ForcePass::ranges(const Context& c, int tid, int nth) {
  // By thread range, after share_boundary() of every range and a barrier; with
  // fewer threads than ranges, one thread runs several (as schedule(static, 1)
  // would).
  for (int t = tid; t < threads_; t += nth) {
    const double start = omp_get_wtime();
    range_pass(c, t);
    time_range(t, omp_get_wtime() - start);
  }
}

std::size_t ForcePass::memory_bytes() const {
  auto bytes = [](const auto& v) {
    return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type);
  };
  std::size_t total = bytes(contact_count_) + bytes(thread_grain_begin_) + bytes(pair_begin_by_grain_) +
                      bytes(cross_) + bytes(cross_begin_) + bytes(block_cross_) + bytes(incoming_) +
                      bytes(incoming_begin_) + bytes(cross_history_) + bytes(ghosts_) + bytes(ghost_of_) +
                      bytes(ghost_grain_) + bytes(ghost_begin_) + bytes(position_) + bytes(block_stress_);
  for (const auto& s : screened_) total += bytes(s);
  return total;
}

}  // namespace packwave
