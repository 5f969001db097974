#include "dynamics/simulation.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace packwave {

namespace {
// Grains per block of the stress sum; fixed so that the sum does not depend on
// the number of threads (thread ranges are whole blocks).
constexpr Index kGrainBlock = 256;
// Pairs ahead whose second grain's position the screening prefetches.
constexpr Index kPrefetch = 16;
// Below this many grains the grain data stays in a core's cache (L2) and the
// prefetches only cost (5 % at 4000 grains); above, they save 15-40 %
// (docs/performance.md, "Size").
constexpr Index kPrefetchGrains = 16384;

[[gnu::always_inline]] inline bool is_diagonal(const Mat3& L) {
  return L(0, 1) == 0.0 && L(0, 2) == 0.0 && L(1, 0) == 0.0 && L(1, 2) == 0.0 && L(2, 0) == 0.0 &&
         L(2, 1) == 0.0;
}
/// A x for a matrix A known to be diagonal or not: the one expression of the
/// affine velocity L r_ij, x = H s, H^-1 v and H (s - s_ref). Under isotropic or
/// per-axis control L is diagonal (or zero), and so are H and H^-1 of an
/// orthorhombic cell: then A x is the three products of the diagonal, the same
/// values as the full product (whose other terms add exact zeros), for a third
/// of the work.
[[gnu::always_inline]] inline Vec3 apply(const Mat3& A, bool diagonal, const Vec3& x) {
  if (diagonal) return {A(0, 0) * x.x(), A(1, 1) * x.y(), A(2, 2) * x.z()};
  return A * x;
}

/// v_j - v_i + L r_ij: the one expression of the relative velocity.
[[gnu::always_inline]] inline Vec3 relative_velocity(const Grains& g, const NeighborPair& p, const Vec3& r,
                                                     const Mat3& L, bool diagonal) {
  return g.velocity[p.j] - g.velocity[p.i] + apply(L, diagonal, r);
}

[[gnu::always_inline]] inline PairKinematics kinematics(const Grains& g, const NeighborPair& p, const Vec3& r,
                                                        const Mat3& L, bool diagonal) {
  PairKinematics k;
  k.branch = r;
  k.relative_velocity = relative_velocity(g, p, r, L, diagonal);
  k.omega_i = g.omega[p.i];
  k.omega_j = g.omega[p.j];
  k.radius_i = g.radius[p.i];
  k.radius_j = g.radius[p.j];
  k.reduced_mass = reduced_mass(g.mass[p.i], g.mass[p.j]);
  return k;
}

/// Image shifts with components in [-2, 2] have their Cartesian vector H n in
/// a table (kImages entries, refreshed at each force pass); others (which the
/// list builder never makes) are computed from H.
constexpr int kImages = 125;
constexpr std::uint8_t kNoImage = 255;
std::uint8_t image_code(const ImageShift& n) {
  auto in = [](int v) { return v >= -2 && v <= 2; };
  if (!in(n.x) || !in(n.y) || !in(n.z)) return kNoImage;
  return static_cast<std::uint8_t>(((n.x + 2) * 5 + (n.y + 2)) * 5 + (n.z + 2));
}

/// r_ij = x_j - x_i + H n, with x = H s the Cartesian positions of the pass:
/// the one expression of the branch vector in the force pass, so that
/// pair_contact() gets the same bits.
struct Branches {
  const Vec3* x;
  const Vec3* image;
  const std::uint8_t* code;
  Mat3 h;
  [[gnu::always_inline]] Vec3 operator()(const NeighborPair& p, Index k) const {
    const Vec3 d = x[p.j] - x[p.i];
    return code[k] != kNoImage ? Vec3(d + image[code[k]]) : Vec3(d + h * p.shift.as_vec());
  }
};

/// The law's input for a pair of the force pass: as law_input(kinematics()),
/// with R* and m* from the list build instead of two divisions.
[[gnu::always_inline]] inline LawInput<double> pair_input(const Grains& g, const NeighborPair& p,
                                                          const Vec3& r, const Mat3& L, bool diagonal,
                                                          const std::array<double, 2>& reduced,
                                                          const ContactHistory& h) {
  return {lanes_of(r),
          lanes_of(relative_velocity(g, p, r, L, diagonal)),
          lanes_of(g.omega[p.i]),
          lanes_of(g.omega[p.j]),
          g.radius[p.i],
          g.radius[p.j],
          reduced[0],
          reduced[1],
          lanes_of(h.tangential_force),
          h.tangential_stiffness};
}

/// A contact that opened: it forgets its history and its normal force.
[[gnu::always_inline]] inline void forget(ContactHistory& history, double& normal_force) {
  history = ContactHistory{};
  normal_force = 0.0;
}

}  // namespace

double stable_time_step(const Material& material, const HertzMindlinParams& law, double min_radius,
                        double max_pressure, double dt_factor, double force_factor) {
  const double f_max = force_factor * expected_mean_contact_force(material, max_pressure);
  const double r_star = 0.5 * min_radius;
  const double kn = law.normal_stiffness(r_star, law.overlap_for_force(r_star, f_max));
  return dt_factor * std::sqrt(material.sphere_mass(min_radius) / kn);
}

Simulation::Simulation(NoInit, const Material& material, const HertzMindlinParams& law,
                       const PeriodicCell& cell, Grains grains, const IntegrationParams& integration,
                       const CellControl& control, int threads)
    : material_(material),
      law_(law),
      cell_(cell),
      grains_(std::move(grains)),
      integration_(integration),
      control_(control),
      threads_(threads < 1 ? 1 : threads) {
  list_.set_threads(threads_);
  min_radius_ =
      grains_.radius.empty() ? 0.0 : *std::min_element(grains_.radius.begin(), grains_.radius.end());
  total_mass_ = grains_.total_mass();
  refresh_control_scales();
}

void Simulation::refresh_control_scales() {
  const double p_ref = control_.effective_reference_pressure();
  control_rate_cap_ =
      p_ref > 0.0 ? material_.strain_rate_for_inertia(control_.max_inertia_number, p_ref) : 0.0;
  control_bulk_estimate_ = p_ref > 0.0 ? expected_bulk_modulus(material_, p_ref) : 0.0;
}

Simulation::Simulation(const Material& material, const HertzMindlinParams& law, const PeriodicCell& cell,
                       Grains grains, const IntegrationParams& integration, const CellControl& control,
                       int threads)
    : Simulation(NoInit{}, material, law, cell, std::move(grains), integration, control, threads) {
  rebuild_neighbors();
  compute_forces();
}

Simulation Simulation::restore(const Material& material, const HertzMindlinParams& law,
                               const PeriodicCell& cell, Grains grains, const IntegrationParams& integration,
                               const CellControl& control, Restore saved, int threads) {
  Simulation sim(NoInit{}, material, law, cell, std::move(grains), integration, control, threads);
  sim.list_.restore(std::move(saved.list), sim.grains_.size());
  sim.history_ = std::move(saved.history);
  sim.pair_ = std::move(saved.pair);
  sim.pair_.touching.resize(sim.history_.size(), 0);
  sim.pair_.normal_force.resize(sim.history_.size(), 0.0);
  // A pair with a history touched at the last evaluation (the pass relies on it
  // to know which pairs have a history to forget).
  for (size_t p = 0; p < sim.history_.size(); ++p)
    if (sim.history_[p].tangential_stiffness != 0.0 || !sim.history_[p].tangential_force.isZero(0.0))
      sim.pair_.touching[p] = 1;
  sim.partition_pairs();
  // The positions and images of the pass that produced the saved forces, for
  // pair_contact() before the next pass.
  sim.refresh_images();
  sim.refresh_positions();
  sim.velocity_gradient_ = saved.velocity_gradient;
  sim.stress_ = saved.stress;
  sim.step_ = saved.step;
  sim.time_ = saved.time;
  return sim;
}

void Simulation::rebuild_neighbors() {
  list_.build(cell_, grains_.reduced, grains_.radius, integration_.skin);
  const auto prev = list_.previous_index();
  std::vector<ContactHistory> fresh(list_.pairs().size());
  std::vector<std::uint8_t> touching(list_.pairs().size(), 0);
  std::vector<double> normal(list_.pairs().size(), 0.0);
  for (size_t p = 0; p < fresh.size(); ++p)
    if (!prev.empty() && prev[p] >= 0) {
      const auto q = static_cast<size_t>(prev[p]);
      fresh[p] = history_[q];
      if (q < pair_.touching.size()) touching[p] = pair_.touching[q];
      if (q < pair_.normal_force.size()) normal[p] = pair_.normal_force[q];
    }
  history_ = std::move(fresh);
  pair_.touching = std::move(touching);
  pair_.normal_force = std::move(normal);
  partition_pairs();
}

void Simulation::reset_contacts() {
  history_.assign(history_.size(), ContactHistory{});
  pair_.touching.assign(pair_.touching.size(), 0);
  pair_.normal_force.assign(pair_.normal_force.size(), 0.0);
  rebuild_neighbors();
}

void Simulation::set_friction(double mu, bool reset_tangential) {
  law_.friction = mu;
  if (reset_tangential)
    for (auto& h : history_) h.tangential_force.setZero();
}

void Simulation::set_cell_matrix(const Mat3& h) { cell_.set_matrix(h); }

void Simulation::partition_pairs() {
  const Index n = grains_.size();
  const auto pairs = list_.pairs();
  const auto np = static_cast<Index>(pairs.size());
  pair_begin_by_grain_.assign(static_cast<size_t>(n) + 1, 0);
  for (const NeighborPair& p : pairs) ++pair_begin_by_grain_[p.i + 1];
  for (Index k = 0; k < n; ++k) pair_begin_by_grain_[k + 1] += pair_begin_by_grain_[k];

  // Thread ranges: whole grain blocks, each thread starting at the first block
  // boundary past its share t np / T of the pairs.
  const int nt = threads_;
  const Index nblocks = (n + kGrainBlock - 1) / kGrainBlock;
  thread_grain_begin_.assign(static_cast<size_t>(nt) + 1, n);
  thread_grain_begin_[0] = 0;
  Index b = 0;
  for (int t = 1; t < nt; ++t) {
    const auto target = static_cast<Index>(std::int64_t(np) * t / nt);
    while (b < nblocks && pair_begin_by_grain_[std::min(n, b * kGrainBlock)] < target) ++b;
    thread_grain_begin_[t] = std::min(n, b * kGrainBlock);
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
  incoming_.clear();
  incoming_begin_.assign(static_cast<size_t>(nt) + 1, 0);
  for (int t = 0; t < nt; ++t) {
    for (Index c = 0; c < static_cast<Index>(cross_.size()); ++c) {
      const Index j = pairs[cross_[c]].j;
      if (j >= thread_grain_begin_[t] && j < thread_grain_begin_[t + 1]) incoming_.push_back(c);
    }
    incoming_begin_[t + 1] = static_cast<Index>(incoming_.size());
  }
  cross_share_.resize(cross_.size());
  pair_reduced_.resize(pairs.size());
  image_code_.resize(pairs.size());
  for (Index p = 0; p < np; ++p) {
    const NeighborPair& pr = pairs[p];
    image_code_[p] = image_code(pr.shift);
    pair_reduced_[p] = {reduced_radius(grains_.radius[pr.i], grains_.radius[pr.j]),
                        reduced_mass(grains_.mass[pr.i], grains_.mass[pr.j])};
  }
  screened_.resize(static_cast<size_t>(nt));
  block_stress_.resize(static_cast<size_t>(nblocks));
}

namespace {
/// The constants of one force pass and the one evaluation of a pair, inlined in
/// both phases. The build uses -ffp-contract=off, so the two copies compute the
/// same bits.
struct PairEvaluator {
  const Grains& g;
  Mat3 L;
  double dt;
  HertzMindlinParams law;  // a local copy: no aliasing with the outputs
  bool diagonal = is_diagonal(L);

  [[gnu::always_inline]] ContactResult operator()(const NeighborPair& p, const Vec3& r,
                                                  const ContactHistory& previous) const {
    return hertz_mindlin(law, kinematics(g, p, r, L, diagonal), previous, dt);
  }
};
}  // namespace

void Simulation::force_phase_a(int t) {
  const auto pairs = list_.pairs();
  const PairEvaluator eval{grains_, velocity_gradient_, integration_.time_step, law_};
  const Branches branch{position_.data(), image_.data(), image_code_.data(), cell_.matrix()};
  for (Index c = cross_begin_[t]; c < cross_begin_[t + 1]; ++c) {
    const Index p = cross_[c];
    const NeighborPair& pr = pairs[p];
    CrossShare& share = cross_share_[c];
    const Vec3 r = branch(pr, p);
    const double rsum = grains_.radius[pr.i] + grains_.radius[pr.j];
    if (r.squaredNorm() >= rsum * rsum) {  // not touching: no force, history forgotten
      share.touching = 0;
      if (pair_.touching[p]) forget(history_[p], pair_.normal_force[p]);
      pair_.touching[p] = 0;
      continue;
    }
    const ContactResult res = eval(pr, r, history_[p]);
    share = {res.force_on_i, res.torque_i, res.torque_j, r, 1};
    pair_.touching[p] = 1;
    pair_.normal_force[p] = res.normal_total;
    history_[p] = res.history;
  }
}

void Simulation::force_phase_b(int t, bool kick) {
  const auto pairs = list_.pairs();
  const PairEvaluator eval{grains_, velocity_gradient_, integration_.time_step, law_};
  const Branches branch{position_.data(), image_.data(), image_code_.data(), cell_.matrix()};
  Grains& g = grains_;
  const Index g0 = thread_grain_begin_[t];
  const Index g1 = thread_grain_begin_[t + 1];
  for (Index k = g0; k < g1; ++k) {
    g.force[k].setZero();
    g.torque[k].setZero();
    contact_count_[k] = 0;
  }
  // The shares of the cross pairs that reach this thread's grains come first in
  // pair order (their first grain belongs to an earlier thread).
  for (Index q = incoming_begin_[t]; q < incoming_begin_[t + 1]; ++q) {
    const CrossShare& share = cross_share_[incoming_[q]];
    if (!share.touching) continue;
    const Index j = pairs[cross_[incoming_[q]]].j;
    g.force[j] -= share.force_on_i;
    g.torque[j] += share.torque_j;
    ++contact_count_[j];
  }

  std::vector<Screened>& list = screened_[t];
  const bool prefetch = g.size() > kPrefetchGrains;
  Index cross_cursor = cross_begin_[t];
  for (Index b0 = g0; b0 < g1; b0 += kGrainBlock) {
    const Index b1 = std::min(g1, b0 + kGrainBlock);
    const Index p0 = pair_begin_by_grain_[b0];
    const Index p1 = pair_begin_by_grain_[b1];
    // Screening: every pair is written to the list, and the list advances only
    // past touching ones (no branch on the outcome).
    list.resize(static_cast<size_t>(p1 - p0));
    Index m = 0;
    for (Index p = p0; p < p1; ++p) {
      const NeighborPair& pr = pairs[p];
      // In a large packing some second grains are far along the curve, out of
      // cache: ask for the position of the pair kPrefetch ahead, and for what
      // the law and the scatter will read of this pair's second grain.
      if (prefetch) {
        if (p + kPrefetch < p1) __builtin_prefetch(&position_[pairs[p + kPrefetch].j]);
        __builtin_prefetch(&g.velocity[pr.j]);
        __builtin_prefetch(&g.omega[pr.j]);
        __builtin_prefetch(&g.force[pr.j], 1);
        __builtin_prefetch(&g.torque[pr.j], 1);
      }
      if (pr.j >= g1) {  // cross pair, evaluated in phase A
        const Index c = cross_cursor++;
        list[m] = {p, c, cross_share_[c].branch};
        m += cross_share_[c].touching;
        continue;
      }
      const Vec3 r = branch(pr, p);
      const double rsum = g.radius[pr.i] + g.radius[pr.j];
      const bool touching = r.squaredNorm() < rsum * rsum;
      if (!touching && pair_.touching[p]) forget(history_[p], pair_.normal_force[p]);
      pair_.touching[p] = touching ? 1 : 0;
      list[m] = {p, -1, r};
      m += touching ? 1 : 0;
    }
    // The contact law on the touching pairs, kLanes at a time (a cross pair in a
    // lane is computed and its result dropped: its share is already known),
    // then added to the grains in pair order.
    // The contact stress of the block, -sum f_i (x) r_ij, summed per lane (the
    // lanes of a block are the same whatever the thread count), then over the
    // lanes in lane order.
    std::array<Lanes, 9> lane_stress;
    lane_stress.fill(Lanes{} * 0.0);
    // The pairs of a grain i as first grain are consecutive: its force, torque
    // and count stay in registers while they last (the same additions in the
    // same order as in memory, without a store and reload between them).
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
      for (int l = 0; l < kLanes; ++l) {
        const Screened& s = list[e0 + std::min(l, lanes - 1)];  // spare lanes repeat the last pair
        set_lane(in, l,
                 pair_input(g, pairs[s.pair], s.branch, eval.L, eval.diagonal, pair_reduced_[s.pair],
                            history_[s.pair]));
      }
      const LawOutput<Lanes> res = hertz_mindlin_touching(eval.law, in, eval.dt);
      Vec3T<Lanes> f_stress = res.force_on_i;  // with the shares of cross pairs, spare lanes 0
      for (int l = 0; l < kLanes; ++l)
        if (l >= lanes) f_stress.x[l] = f_stress.y[l] = f_stress.z[l] = 0.0;
      for (int l = 0; l < lanes; ++l) {
        const Screened& s = list[e0 + l];
        const NeighborPair& pr = pairs[s.pair];
        take(pr.i);
        if (s.cross >= 0) {
          const CrossShare& share = cross_share_[s.cross];
          f_cur += share.force_on_i;
          t_cur += share.torque_i;
          ++n_cur;
          f_stress.x[l] = share.force_on_i.x();
          f_stress.y[l] = share.force_on_i.y();
          f_stress.z[l] = share.force_on_i.z();
          continue;
        }
        const Vec3 f(res.force_on_i.x[l], res.force_on_i.y[l], res.force_on_i.z[l]);
        f_cur += f;
        t_cur += Vec3(res.torque_i.x[l], res.torque_i.y[l], res.torque_i.z[l]);
        ++n_cur;
        g.force[pr.j] -= f;  // j > i: never the grain in registers
        g.torque[pr.j] += Vec3(res.torque_j.x[l], res.torque_j.y[l], res.torque_j.z[l]);
        ++contact_count_[pr.j];
        pair_.normal_force[s.pair] = res.normal_total[l];
        ContactHistory& hist = history_[s.pair];
        hist.tangential_force = {res.tangential_force.x[l], res.tangential_force.y[l],
                                 res.tangential_force.z[l]};
        hist.tangential_stiffness = res.tangential_stiffness[l];
      }
      // f_j (x) r_ij, f_j = -f_i (a cross pair's branch is the one of its share)
      const Vec3T<Lanes>& r = in.branch;
      const Lanes* fa[3] = {&f_stress.x, &f_stress.y, &f_stress.z};
      const Lanes* rb[3] = {&r.x, &r.y, &r.z};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) lane_stress[3 * a + b] -= *fa[a] * *rb[b];
    }
    flush();  // the last grain of the block
    Mat3 acc;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double sum = 0.0;
        for (int l = 0; l < kLanes; ++l) sum += lane_stress[3 * a + b][l];
        acc(a, b) = sum;
      }
    // Kinetic part of the stress, m v~ (x) v~, for the grains of the block.
    for (Index k = b0; k < b1; ++k) acc.noalias() += g.mass[k] * g.velocity[k] * g.velocity[k].transpose();
    block_stress_[static_cast<size_t>(b0 / kGrainBlock)] = acc;
  }

  if (!kick) return;
  // Step 7, the closing half kick, and the damping of grains that touch nothing:
  // every contribution to these grains is in.
  const double half = 0.5 * integration_.time_step;
  for (Index k = g0; k < g1; ++k) {
    g.velocity[k] += (half * inverse_mass_[k]) * g.force[k];
    g.omega[k] += (half * inverse_inertia_[k]) * g.torque[k];
    const double f = contact_count_[k] == 0 ? kick_factor_free_ : kick_factor_all_;
    g.velocity[k] *= f;
    g.omega[k] *= f;
  }
}

void Simulation::force_pass(bool kick) {
  const auto np = list_.pairs().size();
  pair_.touching.resize(np);
  pair_.normal_force.resize(np);
  contact_count_.resize(static_cast<size_t>(grains_.size()));
  if (static_cast<int>(screened_.size()) != threads_ ||
      static_cast<Index>(pair_begin_by_grain_.size()) != grains_.size() + 1)
    partition_pairs();
  // The image table of this pass, and the Cartesian positions x = H s unless
  // the drift of run() has just made them.
  const Mat3 h = cell_.matrix();
  const bool hdiag = is_diagonal(h);
  refresh_images();
  const Index n = grains_.size();
  const bool fresh = positions_fresh_ && static_cast<Index>(position_.size()) == n;
  positions_fresh_ = false;
  position_.resize(static_cast<size_t>(n));
  const int nt = threads_;
  if (nt == 1) {
    if (!fresh) refresh_positions();
    force_phase_b(0, kick);  // one range: no cross pairs
  } else {
    // Work is divided by thread range, not by the threads the runtime grants:
    // with fewer threads, one thread runs several ranges, in the same phases.
#pragma omp parallel num_threads(nt)
    {
      if (!fresh) {
#pragma omp for schedule(static)
        for (Index k = 0; k < n; ++k) position_[k] = apply(h, hdiag, grains_.reduced[k]);
      }
#pragma omp for schedule(static, 1)
      for (int t = 0; t < nt; ++t) force_phase_a(t);
#pragma omp for schedule(static, 1)
      for (int t = 0; t < nt; ++t) force_phase_b(t, kick);
    }
  }
  Mat3 total = Mat3::Zero();
  for (const Mat3& m : block_stress_) total += m;
  stress_ = total / cell_.volume();
}

void Simulation::compute_forces() { force_pass(false); }

void Simulation::refresh_positions() {
  const Mat3& h = cell_.matrix();
  const bool hdiag = is_diagonal(h);
  position_.resize(grains_.reduced.size());
  for (size_t k = 0; k < position_.size(); ++k) position_[k] = apply(h, hdiag, grains_.reduced[k]);
}

void Simulation::refresh_images() {
  const Mat3& h = cell_.matrix();
  for (int c = 0; c < kImages; ++c) image_[c] = h * Vec3(c / 25 - 2, (c / 5) % 5 - 2, c % 5 - 2);
}

PairContact Simulation::pair_contact(Index p) const {
  PairContact out;
  if (pair_.touching.empty() || !pair_.touching[p]) return out;
  const NeighborPair& pr = list_.pairs()[p];
  const Branches branch{position_.data(), image_.data(), image_code_.data(), cell_.matrix()};
  const ContactGeometry geo =
      contact_geometry(law_, branch(pr, p), grains_.radius[pr.i], grains_.radius[pr.j]);
  // The operations of hertz_mindlin_touching, on its outputs F_N and F_T.
  const Vec3T<double> ft = lanes_of(history_[p].tangential_force);
  const Vec3T<double> n = lanes_of(geo.normal);
  const Vec3T<double> nxft = cross(n, ft);
  out.force_on_i = vec_of(ft - pair_.normal_force[p] * n);
  out.torque_i = vec_of(geo.lever_i * nxft);
  out.torque_j = vec_of(geo.lever_j * nxft);
  return out;
}

void Simulation::update_cell_rate() {
  Mat3 L = control_.prescribed_rate;
  if (control_.any_stress_axis()) {
    const double cap = control_rate_cap_;
    const double b_est = control_bulk_estimate_;
    const double dt = integration_.time_step;
    const double density = total_mass_ / cell_.volume();
    // Explicit push by the stress gap, then the implicit damping: of the whole
    // rate with damping_ratio, or, when the shape changes have their own ratio,
    // of the mean over the stress axes with damping_ratio and of each axis's
    // departure from that mean with deviatoric_damping_ratio.
    std::array<double, 3> rate{};
    std::array<double, 3> root{};
    std::array<double, 3> loaded{};
    int count = 0;
    double mean = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (control_.mode[a] != AxisControl::Stress) continue;
      const double len = cell_.matrix().col(a).norm();
      const double m_cell = control_.mass_factor * density * len * len;
      const double target = control_.target_stress[a];
      loaded[a] = target > 0.0 ? std::clamp(stress_(a, a) / target, 0.0, 1.0) : 1.0;
      root[a] = std::sqrt(b_est / m_cell);
      rate[a] = velocity_gradient_(a, a) + dt * (stress_(a, a) - target) / m_cell;
      mean += rate[a];
      ++count;
    }
    mean /= count;
    const bool split = count > 1 && control_.deviatoric_damping_ratio != control_.damping_ratio;
    // gamma_a = 2 ratio sqrt(B_est / M_a) (sigma_aa / target, clipped): cell_control.hpp.
    const auto gamma = [&](int a, double ratio) { return 2.0 * ratio * root[a] * loaded[a]; };
    // The mean is damped with the mean of the axes' gamma_a, so that unequal
    // cell masses do not feed the mean part into the shape changes.
    double mean_gamma = 0.0;
    if (split)
      for (int a = 0; a < 3; ++a)
        if (control_.mode[a] == AxisControl::Stress) mean_gamma += gamma(a, control_.damping_ratio) / count;
    for (int a = 0; a < 3; ++a) {
      if (control_.mode[a] != AxisControl::Stress) continue;
      const double r = split ? mean / (1.0 + dt * mean_gamma) +
                                   (rate[a] - mean) / (1.0 + dt * gamma(a, control_.deviatoric_damping_ratio))
                             : rate[a] / (1.0 + dt * gamma(a, control_.damping_ratio));
      L(a, a) = std::clamp(r, -cap, cap);
    }
  }
  velocity_gradient_ = L;
}

RunReport Simulation::run(long steps, const RunObserver* observer) {
  RunReport report;
  const Index n = grains_.size();
  // 1/m and 1/I once per call (a procedure may have replaced the grains),
  // not two divisions per grain and half kick.
  inverse_mass_.resize(static_cast<size_t>(n));
  inverse_inertia_.resize(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k) {
    inverse_mass_[k] = 1.0 / grains_.mass[k];
    inverse_inertia_[k] = 1.0 / grains_.inertia[k];
  }
  const double dt = integration_.time_step;
  const double limit = integration_.max_step_displacement * min_radius_;
  for (long s = 0; s < steps; ++s) {
    // 2-3. cell: the rate depends only on the stress of the last evaluation, so
    // it comes before the half kick, which then fuses with the drift.
    update_cell_rate();
    if (!velocity_gradient_.isZero(0.0)) {
      cell_.set_matrix(cell_.matrix() + dt * velocity_gradient_ * cell_.matrix());
    }
    // 1 and 4. half kick and drift, with the blow-up guard and the distance
    // each grain has moved since the list was built (the rebuild criterion).
    const Mat3 hinv = cell_.inverse();
    const Mat3 h = cell_.matrix();
    const bool hdiag = is_diagonal(h);
    const double list_limit2 = list_.displacement_limit2(cell_, n);
    const auto s_ref = list_.reference_positions();
    const bool list_stale = list_limit2 < 0.0;  // rebuild whatever the grains did
    double max_disp2 = 0.0;
    int bad = 0;
    int rebuild = 0;
    const double half = 0.5 * dt;
    // The guard uses |dt v~|, the displacement of the step (H H^-1 = I).
    // The Cartesian positions x = H s of the next force pass come out of the
    // same loop (they are recomputed if the rebuild wraps the grains).
    position_.resize(static_cast<size_t>(n));
    auto drift = [&, h, hinv, hdiag ](Index k, double& disp2, int& nonfinite, int& moved)
        __attribute__((always_inline)) {
      Vec3& v = grains_.velocity[k];
      v += (half * inverse_mass_[k]) * grains_.force[k];
      Vec3& w = grains_.omega[k];
      w += (half * inverse_inertia_[k]) * grains_.torque[k];
      Vec3& sk = grains_.reduced[k];
      sk += dt * apply(hinv, hdiag, v);
      position_[k] = apply(h, hdiag, sk);
      const double d2 = dt * dt * v.squaredNorm();
      if (!std::isfinite(d2)) nonfinite = 1;
      disp2 = std::max(disp2, d2);
      if (!list_stale && apply(h, hdiag, sk - s_ref[k]).squaredNorm() >= list_limit2) moved = 1;
    };
    if (threads_ == 1) {
      for (Index k = 0; k < n; ++k) drift(k, max_disp2, bad, rebuild);
    } else {
      // One line: clang-format would split the reduction clauses mid-word.
      // clang-format off
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(max : max_disp2) reduction(| : bad, rebuild)
      // clang-format on
      for (Index k = 0; k < n; ++k) drift(k, max_disp2, bad, rebuild);
    }
    // 5. neighbours
    positions_fresh_ = true;
    if (list_stale || rebuild) {
      rebuild_neighbors();
      positions_fresh_ = false;  // the build wrapped s into [0, 1)
    }
    // 6-7. forces, then the closing half kick in the same pass
    kick_factor_all_ = std::exp(-integration_.global_damping * dt);
    kick_factor_free_ = kick_factor_all_ * std::exp(-integration_.free_grain_damping * dt);
    force_pass(true);
    ++step_;
    time_ += dt;
    ++report.steps;

    if (bad || !stress_.allFinite()) {
      report.status = RunStatus::NumericalTrouble;
      report.message = fmt::format(
          "non-finite positions or stress at step {}: the time step ({:.3g} s) is too large for "
          "the contact stiffness, or the pressure ramp is too fast; lower the time-step factor or "
          "the inertia number",
          step_, dt);
      return report;
    }
    if (max_disp2 > limit * limit) {
      report.status = RunStatus::NumericalTrouble;
      report.message = fmt::format(
          "a grain moved {:.3g} radii in one step at step {} (limit {:.3g}): the integration is "
          "unstable; lower the time-step factor, raise the damping, or slow the pressure ramp",
          std::sqrt(max_disp2) / min_radius_, step_, integration_.max_step_displacement);
      return report;
    }
    if (observer && observer->callback && observer->interval > 0 && step_ % observer->interval == 0) {
      if (!observer->callback(*this)) {
        report.status = RunStatus::Stopped;
        return report;
      }
    }
  }
  return report;
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) {
    return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type);
  };
  const Grains& g = grains_;
  std::size_t total = bytes(g.radius) + bytes(g.mass) + bytes(g.inertia) + bytes(g.reduced) +
                      bytes(g.velocity) + bytes(g.omega) + bytes(g.force) + bytes(g.torque);
  total += list_.memory_bytes() + bytes(history_) + bytes(pair_.normal_force) + bytes(pair_.touching);
  total += bytes(contact_count_) + bytes(thread_grain_begin_) + bytes(pair_begin_by_grain_) + bytes(cross_) +
           bytes(cross_begin_) + bytes(incoming_) + bytes(incoming_begin_) + bytes(cross_share_) +
           bytes(pair_reduced_) + bytes(image_code_) + bytes(position_) + bytes(block_stress_) +
           bytes(inverse_mass_) + bytes(inverse_inertia_);
  for (const auto& s : screened_) total += bytes(s);
  return total;
}

double Simulation::solid_fraction() const { return grains_.solid_volume() / cell_.volume(); }

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (Index k = 0; k < grains_.size(); ++k)
    e += 0.5 * grains_.mass[k] * grains_.velocity[k].squaredNorm() +
         0.5 * grains_.inertia[k] * grains_.omega[k].squaredNorm();
  return e;
}

ReferenceForces reference_forces(const Simulation& sim, bool advance_history) {
  const Grains& g = sim.grains();
  const Index n = g.size();
  std::vector<Vec3> wrapped(g.reduced.begin(), g.reduced.end());
  std::vector<std::array<int, 3>> w(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) w[k][a] = wrap_unit(wrapped[k][a]);
  const auto oracle = all_pairs_within(sim.cell(), wrapped, g.radius, 0.0);
  const auto listed = sim.neighbors().pairs();
  const Mat3 h = sim.cell().matrix();

  ReferenceForces out;
  out.force.assign(static_cast<size_t>(n), Vec3::Zero());
  out.torque.assign(static_cast<size_t>(n), Vec3::Zero());
  out.stress = Mat3::Zero();
  for (const NeighborPair& p : oracle) {
    const ImageShift in_sim{static_cast<std::int8_t>(p.shift.x - w[p.j][0] + w[p.i][0]),
                            static_cast<std::int8_t>(p.shift.y - w[p.j][1] + w[p.i][1]),
                            static_cast<std::int8_t>(p.shift.z - w[p.j][2] + w[p.i][2])};
    const NeighborPair key{p.i, p.j, in_sim};
    ContactHistory hist;
    const auto it = std::lower_bound(listed.begin(), listed.end(), key);
    if (it != listed.end() && *it == key) hist = sim.history()[static_cast<size_t>(it - listed.begin())];
    const Vec3 r = h * (wrapped[p.j] + p.shift.as_vec() - wrapped[p.i]);
    const PairKinematics k = kinematics(g, p, r, sim.velocity_gradient(), false);
    const ContactResult c =
        hertz_mindlin(sim.law(), k, hist, advance_history ? sim.integration().time_step : 0.0);
    out.force[p.i] += c.force_on_i;
    out.force[p.j] -= c.force_on_i;
    out.torque[p.i] += c.torque_i;
    out.torque[p.j] += c.torque_j;
    out.stress -= c.force_on_i * r.transpose();
  }
  for (Index k = 0; k < n; ++k) out.stress += g.mass[k] * g.velocity[k] * g.velocity[k].transpose();
  out.stress /= sim.cell().volume();
  return out;
}

}  // namespace packwave
