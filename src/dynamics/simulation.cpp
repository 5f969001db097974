#include "dynamics/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "core/diagonal_apply.hpp"
#include "core/errors.hpp"

namespace packwave {

Simulation::Simulation(NoInit, const Material& material, const HertzMindlinParams& law,
                       const PeriodicCell& cell, Grains grains, const IntegrationParams& integration,
                       const CellControl& control, int threads)
    : material_(material),
      law_(law),
      cell_(cell),
      grains_(std::move(grains)),
      integration_(integration),
      control_(control),
      scales_(cell_law_scales(control, material)),
      threads_(threads) {
  if (threads_ < 1) threads_ = auto_threads(grains_.size());
  list_.set_threads(threads_);
  min_radius_ =
      grains_.radius.empty() ? 0.0 : *std::min_element(grains_.radius.begin(), grains_.radius.end());
  total_mass_ = grains_.total_mass();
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
  sim.table_ = std::move(saved.contacts);
  sim.table_.mark_pairs_with_history();
  sim.table_.refresh_derived(sim.list_.pairs(), sim.grains_);
  sim.pass_.partition(sim.list_.pairs(), sim.grains_.size(), sim.threads_, sim.table_.touching);
  // The positions and images of the pass that produced the saved forces, for
  // pair_contact() before the next pass.
  sim.pass_.refresh_geometry(sim.cell_.matrix(), sim.grains_.reduced);
  sim.walls_ = std::move(saved.walls);
  sim.walls_.resize(sim.grains_.size());
  sim.capillary_ = saved.capillary;
  sim.table_.bridged.resize(sim.table_.size(), 0);
  sim.refresh_bridges();
  sim.velocity_gradient_ = saved.velocity_gradient;
  sim.stress_ = saved.stress;
  sim.step_ = saved.step;
  sim.time_ = saved.time;
  return sim;
}

double Simulation::list_skin() const {
  if (!capillary_.active() || grains_.radius.empty()) return integration_.skin;
  const double r_max = *std::max_element(grains_.radius.begin(), grains_.radius.end());
  return std::max(integration_.skin, capillary_.largest_rupture_distance(r_max));
}

void Simulation::rebuild_neighbors() {
  list_.build(cell_, grains_.reduced, grains_.radius, list_skin());
  // Bridges a rebuild drops are counted (dynamics/capillary.hpp); a dry list has none to count.
  const auto bridged_pairs = [this] { return std::count(table_.bridged.begin(), table_.bridged.end(), 1); };
  const long before = capillary_.active() ? bridged_pairs() : 0;
  table_.carry(list_.previous_index(), list_.pairs().size());
  if (const long after = capillary_.active() ? bridged_pairs() : 0; after < before)
    bridges_.note_lost(before - after);
  table_.refresh_derived(list_.pairs(), grains_);
  pass_.partition(list_.pairs(), grains_.size(), threads_, table_.touching);
  refresh_bridges();
}

void Simulation::refresh_bridges() {
  if (!capillary_.active()) {
    table_.bridged.assign(table_.size(), 0);
    bridges_ = Bridges{};  // dry: nothing to count
    return;
  }
  table_.bridged.resize(table_.size(), 0);
  bridges_.refresh(capillary_, list_.pairs(), table_.bridged, grains_, ForcePass::kGrainBlock, &walls_);
}

void Simulation::set_capillary(const CapillaryParams& capillary) {
  // The state file refuses these (io/state_file.cpp): a run must not make what it cannot read back.
  if (const auto e = capillary_error(capillary)) throw InputError("capillary: " + *e);
  capillary_ = capillary;
  rebuild_neighbors();  // the skin may have changed
  if (capillary_.active() && bridges_.update(table_.touching, table_.bridged, &walls_)) refresh_bridges();
}

void Simulation::finish_pass() {
  collect_wall_forces();
  if (!capillary_.active()) return;
  stress_ += bridges_.stress(cell_.volume());
  table_.bridged.resize(table_.size(), 0);
  if (bridges_.update(table_.touching, table_.bridged, &walls_)) refresh_bridges();
}

void Simulation::reset_contacts() {
  table_.forget_all();
  rebuild_neighbors();
}

int auto_threads(Index grains) {
  const Index wanted = std::max<Index>(1, grains / 2000);
  return static_cast<int>(std::min<Index>(wanted, std::max(1, omp_get_max_threads())));
}

int measured_auto_threads(const Simulation& sim, long steps) {
  const int many = auto_threads(sim.grains().size());
  if (many <= 1) return 1;
  double best[2] = {1e300, 1e300};
  for (int round = 0; round < 2; ++round)
    for (int k = 0; k < 2; ++k) {
      Simulation trial = sim;
      trial.set_threads(k == 0 ? 1 : many);
      const auto t0 = std::chrono::steady_clock::now();
      (void)trial.run(steps);
      best[k] =
          std::min(best[k], std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  return best[1] < 0.95 * best[0] ? many : 1;
}

void Simulation::set_threads(int threads) {
  threads_ = threads < 1 ? auto_threads(grains_.size()) : threads;
  list_.set_threads(threads_);
  pass_.partition(list_.pairs(), grains_.size(), threads_, table_.touching);
}

void Simulation::set_friction(double mu, bool reset_tangential) {
  law_.friction = mu;
  if (reset_tangential) {
    for (auto& h : table_.history) h.tangential_force.setZero();
    walls_.reset_tangential();
  }
}

HertzMindlinParams Simulation::wall_law_of(std::size_t w) const {
  // A pair law softer than the material (a deposition's, protocols/laboratory.hpp)
  // softens the walls by the same factor; 1 exactly otherwise.
  const double scale = law_.plane_strain_modulus / material_.plane_strain_modulus();
  return wall_law(material_, walls_.walls.at(w).material, law_.lever_arm, scale);
}

void Simulation::set_walls(WallSet walls) {
  walls_ = std::move(walls);
  walls_.resize(grains_.size());
  refresh_bridges();  // the liquid's share with the walls' bridges
}

void Simulation::add_grains(const Grains& more) {
  auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
  append(grains_.radius, more.radius);
  append(grains_.mass, more.mass);
  append(grains_.inertia, more.inertia);
  append(grains_.reduced, more.reduced);
  append(grains_.velocity, more.velocity);
  append(grains_.omega, more.omega);
  append(grains_.force, more.force);
  append(grains_.torque, more.torque);
  walls_.resize(grains_.size());
  if (!grain_damping_.empty()) grain_damping_.resize(grains_.radius.size(), 0.0);
  min_radius_ =
      grains_.radius.empty() ? 0.0 : *std::min_element(grains_.radius.begin(), grains_.radius.end());
  total_mass_ = grains_.total_mass();
  rebuild_neighbors();
}

void Simulation::collect_wall_forces() {
  const size_t nw = walls_.walls.size();
  if (nw == 0) return;
  const size_t blocks = wall_block_force_.size() / nw;
  for (size_t w = 0; w < nw; ++w) {
    Vec3 sum = Vec3::Zero();
    for (size_t b = 0; b < blocks; ++b) sum += wall_block_force_[b * nw + w];
    walls_.walls[w].force = sum;
  }
}

ForcePassInput Simulation::pass_input(bool kick) {
  ForcePassInput in;
  in.pairs = list_.pairs();
  in.cell = cell_.matrix();
  in.volume = cell_.volume();
  in.velocity_gradient = velocity_gradient_;
  in.law = law_;
  in.dt = integration_.time_step;
  in.kick = kick;
  in.kick_factor_all = kick_factor_all_;
  in.kick_factor_free = kick_factor_free_;
  in.free_contacts =
      static_cast<std::uint16_t>(std::clamp<std::int64_t>(integration_.free_contacts, 0, 65535));
  in.grain_kick_factor = grain_kick_factor_.empty() ? nullptr : grain_kick_factor_.data();
  in.inverse_mass = inverse_mass_.data();
  in.inverse_inertia = inverse_inertia_.data();
  const bool wet = capillary_.active() && (bridges_.count() > 0 || bridges_.wall_count() > 0);
  // The bridges of touching pairs pull in the pass's own lanes (dynamics/capillary.hpp).
  in.touching_pull = capillary_.active() && bridges_.count() > 0 ? bridges_.touching_pull().data() : nullptr;
  if (walls_.active() || wet) {
    const size_t nw = walls_.walls.size();
    wall_laws_.resize(nw);
    for (size_t w = 0; w < nw; ++w) wall_laws_[w] = wall_law_of(w);
    const Index n = grains_.size();
    const Index blocks = (n + ForcePass::kGrainBlock - 1) / ForcePass::kGrainBlock;
    wall_block_force_.assign(static_cast<size_t>(blocks) * nw, Vec3::Zero());
    BodyForceInput body{&walls_, wall_laws_.data(), integration_.time_step, walls_.gravity_at(time_)};
    const bool walls = walls_.active();
    const Mat3 h = in.cell;
    // The walls' contacts, then the bridges (dynamics/capillary.hpp), after the
    // block's pairs: the same order with any number of threads.
    in.body_forces = [this, body, nw, walls, wet, h](Index range_begin, Index range_end, Index b0, Index b1,
                                                     Index block, const Vec3* x, std::uint16_t* counts) {
      if (walls)
        add_body_forces(body, b0, b1, x, grains_, walls_.contacts, counts,
                        wall_block_force_.data() + static_cast<size_t>(block) * nw);
      if (wet)
        bridges_.add_forces(range_begin, range_end, b0, b1, block, x, h, table_.touching.data(), grains_,
                            &walls_,
                            nw ? wall_block_force_.data() + static_cast<size_t>(block) * nw : nullptr);
    };
  }
  return in;
}

void Simulation::force_pass(bool kick, bool at_rest) {
  ForcePassInput in = pass_input(kick);
  in.at_rest = at_rest;
  stress_ = pass_.run(in, grains_, table_);
  finish_pass();
}

void Simulation::compute_forces() { force_pass(false); }

void Simulation::evaluate_forces() {
  if (list_.needs_rebuild(cell_, grains_.reduced)) rebuild_neighbors();
  pass_.mark_positions_fresh(false);
  // A minimiser's evaluation is at rest: with mu = 0, the pass's short law
  // (force_pass.hpp, ForcePassInput::at_rest; the same forces). The grains
  // are looked at only when mu = 0, the one case where the pass uses it.
  bool at_rest = law_.friction == 0.0 && velocity_gradient_.isZero(0.0);
  for (Index k = 0; k < grains_.size() && at_rest; ++k)
    at_rest = grains_.velocity[k].isZero(0.0) && grains_.omega[k].isZero(0.0);
  force_pass(false, at_rest);
}

void Simulation::come_to_rest() {
  for (Index k = 0; k < grains_.size(); ++k) {
    grains_.velocity[k].setZero();
    grains_.omega[k].setZero();
  }
  velocity_gradient_.setZero();
}

void Simulation::set_imposed_motion(ImposedMotion motion) {
  for (const Index k : motion.grains)
    if (k < 0 || k >= grains_.size()) throw std::out_of_range("imposed motion: no such grain");
  imposed_ = std::move(motion);
}

void Simulation::set_grain_damping(std::vector<double> rates) {
  if (!rates.empty() && static_cast<Index>(rates.size()) != grains_.size())
    throw std::invalid_argument("grain damping: one rate per grain");
  grain_damping_ = std::move(rates);
  grain_kick_factor_.clear();
}

PairContact Simulation::pair_contact(Index p) const {
  PairContact out;
  if (table_.touching.empty() || !table_.touching[p]) return out;
  const NeighborPair& pr = list_.pairs()[p];
  const ContactGeometry geo = contact_geometry(law_, pass_.pair_branch(pr, p, table_, cell_.matrix()),
                                               grains_.radius[pr.i], grains_.radius[pr.j]);
  // The operations of hertz_mindlin_touching, on its outputs F_N and F_T.
  const Vec3T<double> ft = lanes_of(table_.history[p].tangential_force);
  const Vec3T<double> n = lanes_of(geo.normal);
  const Vec3T<double> nxft = cross(n, ft);
  out.force_on_i = vec_of(ft - table_.normal_force[p] * n);
  out.torque_i = vec_of(geo.lever_i * nxft);
  out.torque_j = vec_of(geo.lever_j * nxft);
  return out;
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
  // Imposed grains: no force moves them (1/m = 1/I = 0); their velocity is set
  // before each drift below.
  const bool imposed = !imposed_.grains.empty() && imposed_.velocity;
  if (imposed)
    for (const Index k : imposed_.grains) inverse_mass_[k] = inverse_inertia_[k] = 0.0;
  grain_kick_factor_.resize(grain_damping_.size());
  for (size_t k = 0; k < grain_damping_.size(); ++k)
    grain_kick_factor_[k] = std::exp(-grain_damping_[k] * dt);
  const double limit = integration_.max_step_displacement * min_radius_;
  for (long s = 0; s < steps; ++s) {
    // 2-3. cell: the rate depends only on the stress of the last evaluation, so
    // it comes before the half kick, which then fuses with the drift.
    velocity_gradient_ =
        cell_velocity_gradient(control_, scales_, stress_, cell_, total_mass_, velocity_gradient_, dt);
    if (!velocity_gradient_.isZero(0.0)) {
      cell_.set_matrix(cell_.matrix() + dt * velocity_gradient_ * cell_.matrix());
    }
    if (!walls_.walls.empty()) walls_.advance(time_, dt);
    if (imposed) {
      const Vec3 v = imposed_.velocity(time_, dt);
      for (const Index k : imposed_.grains) {
        grains_.velocity[k] = v;
        grains_.omega[k].setZero();
      }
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
    std::vector<Vec3>& position = pass_.positions();
    position.resize(static_cast<size_t>(n));
    // Through local pointers: through the members the compiler kept reading
    // the arrays' addresses from memory in the loop.
    Vec3* const velocity = grains_.velocity.data();
    Vec3* const omega = grains_.omega.data();
    Vec3* const reduced = grains_.reduced.data();
    const Vec3* const force = grains_.force.data();
    const Vec3* const torque = grains_.torque.data();
    const double* const inverse_mass = inverse_mass_.data();
    const double* const inverse_inertia = inverse_inertia_.data();
    const Vec3* const reference = s_ref.data();
    Vec3* const x = position.data();
    // The drift of grains [begin, end). Where H is diagonal (and so H^-1) its
    // products are written per component: as Eigen expressions the compiler
    // stored the diagonal product in two halves and read it back as one
    // 16-byte load, which store forwarding cannot serve (docs/performance.md,
    // "The law's inputs by transposes"). The same operations
    // in the same order (core/diagonal_apply.hpp): the same bits.
    auto drift = [=](Index begin, Index end, DriftFlags & flags) __attribute__((always_inline)) {
      double disp2 = 0.0;
      int nonfinite = 0, moved = 0;
      auto one = [&](Index k, const Mat3& hk, const Mat3& hinvk, bool diagonal)
          __attribute__((always_inline)) {
        Vec3& v = velocity[k];
        v += (half * inverse_mass[k]) * force[k];
        Vec3& w = omega[k];
        w += (half * inverse_inertia[k]) * torque[k];
        Vec3& sk = reduced[k];
        double d2_list;
        if (diagonal) {
          sk.x() += dt * (hinvk(0, 0) * v.x());
          sk.y() += dt * (hinvk(1, 1) * v.y());
          sk.z() += dt * (hinvk(2, 2) * v.z());
          x[k] = {hk(0, 0) * sk.x(), hk(1, 1) * sk.y(), hk(2, 2) * sk.z()};
          const double dx = hk(0, 0) * (sk.x() - reference[k].x());
          const double dy = hk(1, 1) * (sk.y() - reference[k].y());
          const double dz = hk(2, 2) * (sk.z() - reference[k].z());
          d2_list = (dx * dx + dy * dy) + dz * dz;  // squaredNorm's order
        } else {
          sk += dt * apply(hinvk, false, v);
          x[k] = apply(hk, false, sk);
          d2_list = apply(hk, false, sk - reference[k]).squaredNorm();
        }
        const double d2 = dt * dt * v.squaredNorm();
        if (!std::isfinite(d2)) nonfinite = 1;
        disp2 = std::max(disp2, d2);
        if (!list_stale && d2_list >= list_limit2) moved = 1;
      };
      const Mat3 hk = h, hinvk = hinv;
      if (hdiag)
        for (Index k = begin; k < end; ++k) one(k, hk, hinvk, true);
      else
        for (Index k = begin; k < end; ++k) one(k, hk, hinvk, false);
      flags.combine({disp2, nonfinite, moved});
    };
    kick_factor_all_ = std::exp(-integration_.global_damping * dt);
    kick_factor_free_ = (integration_.free_global != 0 ? kick_factor_all_ : 1.0) *
                        std::exp(-integration_.free_grain_damping * dt);
    bool forces_done = false;
    if (threads_ == 1) {
      DriftFlags f;
      drift(0, n, f);
      max_disp2 = f.max_displacement2;
      bad = f.nonfinite;
      rebuild = f.moved;
    } else {
      // 4-7 in one parallel region: each thread drifts the grains whose forces
      // it then computes (force_pass.hpp, drift_and_run), the step's one
      // barrier between; the forces wait for the rebuild when the list is
      // stale or a grain has moved far enough.
      const DriftFlags f = pass_.drift_and_run(
          pass_input(true), grains_, table_,
          [&](Index begin, Index end, DriftFlags& out) { drift(begin, end, out); }, list_stale, stress_);
      max_disp2 = f.max_displacement2;
      bad = f.nonfinite;
      rebuild = f.moved;
      forces_done = f.forces;
      if (forces_done) finish_pass();
    }
    if (!forces_done) {
      // 5. neighbours
      pass_.mark_positions_fresh(true);
      if (list_stale || rebuild) {
        rebuild_neighbors();
        pass_.mark_positions_fresh(false);  // the build wrapped s into [0, 1)
      }
      // 6-7. forces, then the closing half kick in the same pass
      force_pass(true);
    }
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
  return total + list_.memory_bytes() + table_.memory_bytes() + pass_.memory_bytes() + bytes(inverse_mass_) +
         bytes(inverse_inertia_) + walls_.memory_bytes() + bytes(wall_block_force_) + bridges_.memory_bytes();
}

double Simulation::solid_fraction() const { return grains_.solid_volume() / cell_.volume(); }

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (Index k = 0; k < grains_.size(); ++k)
    e += 0.5 * grains_.mass[k] * grains_.velocity[k].squaredNorm() +
         0.5 * grains_.inertia[k] * grains_.omega[k].squaredNorm();
  return e;
}

}  // namespace packwave
