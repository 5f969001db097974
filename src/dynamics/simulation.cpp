#include "dynamics/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace packwave {

namespace {
// Pairs per block of the stress reduction; fixed so that the sum does not depend
// on the number of threads.
constexpr Index kStressBlock = 2048;

PairKinematics kinematics(const Grains& g, const NeighborPair& p, const Vec3& r, const Mat3& L) {
  PairKinematics k;
  k.branch = r;
  k.relative_velocity = g.velocity[p.j] - g.velocity[p.i] + L * r;
  k.omega_i = g.omega[p.i];
  k.omega_j = g.omega[p.j];
  k.radius_i = g.radius[p.i];
  k.radius_j = g.radius[p.j];
  k.reduced_mass = g.mass[p.i] * g.mass[p.j] / (g.mass[p.i] + g.mass[p.j]);
  return k;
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
                       const PeriodicCell& cell, Grains grains,
                       const IntegrationParams& integration, const CellControl& control,
                       int threads)
    : material_(material),
      law_(law),
      cell_(cell),
      grains_(std::move(grains)),
      integration_(integration),
      control_(control),
      threads_(threads < 1 ? 1 : threads) {
  list_.set_threads(threads_);
  min_radius_ = grains_.radius.empty()
                    ? 0.0
                    : *std::min_element(grains_.radius.begin(), grains_.radius.end());
  total_mass_ = grains_.total_mass();
  refresh_control_scales();
}

void Simulation::refresh_control_scales() {
  const double p_ref = control_.effective_reference_pressure();
  control_rate_cap_ =
      p_ref > 0.0 ? material_.strain_rate_for_inertia(control_.max_inertia_number, p_ref) : 0.0;
  control_bulk_estimate_ = p_ref > 0.0 ? expected_bulk_modulus(material_, p_ref) : 0.0;
}

Simulation::Simulation(const Material& material, const HertzMindlinParams& law,
                       const PeriodicCell& cell, Grains grains,
                       const IntegrationParams& integration, const CellControl& control,
                       int threads)
    : Simulation(NoInit{}, material, law, cell, std::move(grains), integration, control, threads) {
  rebuild_neighbors();
  compute_forces();
}

Simulation Simulation::restore(const Material& material, const HertzMindlinParams& law,
                               const PeriodicCell& cell, Grains grains,
                               const IntegrationParams& integration, const CellControl& control,
                               Restore saved, int threads) {
  Simulation sim(NoInit{}, material, law, cell, std::move(grains), integration, control, threads);
  sim.list_.restore(std::move(saved.list), sim.grains_.size());
  sim.history_ = std::move(saved.history);
  sim.pair_ = std::move(saved.pair);
  sim.pair_.touching.resize(sim.pair_.force_on_i.size(), 0);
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
  for (size_t p = 0; p < fresh.size(); ++p)
    if (!prev.empty() && prev[p] >= 0) fresh[p] = history_[static_cast<size_t>(prev[p])];
  history_ = std::move(fresh);
}

void Simulation::reset_contacts() {
  history_.assign(history_.size(), ContactHistory{});
  rebuild_neighbors();
}

void Simulation::set_friction(double mu, bool reset_tangential) {
  law_.friction = mu;
  if (reset_tangential)
    for (auto& h : history_) h.tangential_force.setZero();
}

void Simulation::set_cell_matrix(const Mat3& h) { cell_.set_matrix(h); }

void Simulation::compute_forces() {
  const auto pairs = list_.pairs();
  const auto np = static_cast<Index>(pairs.size());
  pair_.force_on_i.resize(static_cast<size_t>(np));
  pair_.torque_i.resize(static_cast<size_t>(np));
  pair_.torque_j.resize(static_cast<size_t>(np));
  pair_.touching.resize(static_cast<size_t>(np));
  const Mat3 h = cell_.matrix();
  const Mat3 L = velocity_gradient_;
  const double dt = integration_.time_step;
  const Index nblocks = (np + kStressBlock - 1) / kStressBlock;
  std::vector<Mat3> partial(static_cast<size_t>(nblocks), Mat3::Zero());
  const Grains& g = grains_;
  const HertzMindlinParams law = law_;  // a local copy: no aliasing with the outputs

#pragma omp parallel for schedule(static) num_threads(threads_)
  for (Index b = 0; b < nblocks; ++b) {
    Mat3 acc = Mat3::Zero();
    const Index end = std::min(np, (b + 1) * kStressBlock);
    for (Index p = b * kStressBlock; p < end; ++p) {
      const NeighborPair& pr = pairs[p];
      const Vec3 r = h * (g.reduced[pr.j] + pr.shift.as_vec() - g.reduced[pr.i]);
      const double rsum = g.radius[pr.i] + g.radius[pr.j];
      if (r.squaredNorm() >= rsum * rsum) {  // not touching: no force, history forgotten
        pair_.force_on_i[p].setZero();
        pair_.torque_i[p].setZero();
        pair_.torque_j[p].setZero();
        pair_.touching[p] = 0;
        history_[p] = ContactHistory{};
        continue;
      }
      const ContactResult c = hertz_mindlin(law, kinematics(g, pr, r, L), history_[p], dt);
      pair_.force_on_i[p] = c.force_on_i;
      pair_.torque_i[p] = c.torque_i;
      pair_.torque_j[p] = c.torque_j;
      pair_.touching[p] = 1;
      history_[p] = c.history;
      acc.noalias() -= c.force_on_i * r.transpose();  // f_j (x) r_ij, f_j = -f_i
    }
    partial[b] = acc;
  }

  const Index n = grains_.size();
  contact_count_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (Index k = 0; k < n; ++k) {
    Vec3 f = Vec3::Zero();
    Vec3 t = Vec3::Zero();
    unsigned touching = 0;
    for (const GrainPairRef& ref : list_.grain_pairs(k)) {
      touching += pair_.touching[ref.pair];
      if (ref.is_first) {
        f += pair_.force_on_i[ref.pair];
        t += pair_.torque_i[ref.pair];
      } else {
        f -= pair_.force_on_i[ref.pair];
        t += pair_.torque_j[ref.pair];
      }
    }
    grains_.force[k] = f;
    grains_.torque[k] = t;
    contact_count_[k] = static_cast<std::uint16_t>(std::min(touching, 65535U));
  }

  Mat3 contact = Mat3::Zero();
  for (const Mat3& m : partial) contact += m;
  // Kinetic part, also reduced in fixed blocks.
  const Index gblocks = (n + kStressBlock - 1) / kStressBlock;
  std::vector<Mat3> kin(static_cast<size_t>(gblocks), Mat3::Zero());
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (Index b = 0; b < gblocks; ++b) {
    Mat3 acc = Mat3::Zero();
    const Index end = std::min(n, (b + 1) * kStressBlock);
    for (Index k = b * kStressBlock; k < end; ++k)
      acc.noalias() += g.mass[k] * g.velocity[k] * g.velocity[k].transpose();
    kin[b] = acc;
  }
  for (const Mat3& m : kin) contact += m;
  stress_ = contact / cell_.volume();
}

void Simulation::update_cell_rate() {
  Mat3 L = control_.prescribed_rate;
  if (control_.any_stress_axis()) {
    const double cap = control_rate_cap_;
    const double b_est = control_bulk_estimate_;
    const double dt = integration_.time_step;
    const double density = total_mass_ / cell_.volume();
    for (int a = 0; a < 3; ++a) {
      if (control_.mode[a] != AxisControl::Stress) continue;
      const double len = cell_.matrix().col(a).norm();
      const double m_cell = control_.mass_factor * density * len * len;
      const double target = control_.target_stress[a];
      const double loaded = target > 0.0 ? std::clamp(stress_(a, a) / target, 0.0, 1.0) : 1.0;
      const double gamma = 2.0 * control_.damping_ratio * std::sqrt(b_est / m_cell) * loaded;
      double rate = velocity_gradient_(a, a);
      rate = (rate + dt * (stress_(a, a) - control_.target_stress[a]) / m_cell) / (1.0 + dt * gamma);
      L(a, a) = std::clamp(rate, -cap, cap);
    }
  }
  velocity_gradient_ = L;
}

RunReport Simulation::run(long steps, const RunObserver* observer) {
  RunReport report;
  const Index n = grains_.size();
  const double dt = integration_.time_step;
  const double limit = integration_.max_step_displacement * min_radius_;
  for (long s = 0; s < steps; ++s) {
    // 1. half kick
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (Index k = 0; k < n; ++k) {
      grains_.velocity[k] += (0.5 * dt / grains_.mass[k]) * grains_.force[k];
      grains_.omega[k] += (0.5 * dt / grains_.inertia[k]) * grains_.torque[k];
    }
    // 2-3. cell
    update_cell_rate();
    if (!velocity_gradient_.isZero(0.0)) {
      cell_.set_matrix(cell_.matrix() + dt * velocity_gradient_ * cell_.matrix());
    }
    // 4. drift, with the blow-up guard
    const Mat3 hinv = cell_.inverse();
    const Mat3 h = cell_.matrix();
    double max_disp2 = 0.0;
    int bad = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(max : max_disp2) reduction(| : bad)
    for (Index k = 0; k < n; ++k) {
      const Vec3 ds = dt * (hinv * grains_.velocity[k]);
      grains_.reduced[k] += ds;
      const double d2 = (h * ds).squaredNorm();
      if (!std::isfinite(d2)) bad = 1;
      max_disp2 = std::max(max_disp2, d2);
    }
    // 5. neighbours
    if (list_.needs_rebuild(cell_, grains_.reduced)) rebuild_neighbors();
    // 6. forces
    compute_forces();
    // 7. half kick (and the damping of grains that touch nothing)
    const double all_factor = std::exp(-integration_.global_damping * dt);
    const double free_factor = all_factor * std::exp(-integration_.free_grain_damping * dt);
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (Index k = 0; k < n; ++k) {
      grains_.velocity[k] += (0.5 * dt / grains_.mass[k]) * grains_.force[k];
      grains_.omega[k] += (0.5 * dt / grains_.inertia[k]) * grains_.torque[k];
      const double f = contact_count_[k] == 0 ? free_factor : all_factor;
      grains_.velocity[k] *= f;
      grains_.omega[k] *= f;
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
    if (observer && observer->callback && observer->interval > 0 &&
        step_ % observer->interval == 0) {
      if (!observer->callback(*this)) {
        report.status = RunStatus::Stopped;
        return report;
      }
    }
  }
  return report;
}

double Simulation::solid_fraction() const { return grains_.solid_volume() / cell_.volume(); }

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (Index k = 0; k < grains_.size(); ++k)
    e += 0.5 * grains_.mass[k] * grains_.velocity[k].squaredNorm() +
         0.5 * grains_.inertia[k] * grains_.omega[k].squaredNorm();
  return e;
}

ReferenceForces reference_forces(const Simulation& sim) {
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
    const PairKinematics k = kinematics(g, p, r, sim.velocity_gradient());
    const ContactResult c = hertz_mindlin(sim.law(), k, hist, sim.integration().time_step);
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
