#include "protocols/mixing.hpp"

#include <cmath>

#include "core/rng.hpp"
#include "dynamics/contact_view.hpp"

namespace packwave {

MixingOutcome dilate_and_mix(Simulation& sim, const MixingParams& params, const MixingProgress& progress) {
  MixingOutcome out;
  sim.set_drive(CellDrive::fixed());
  sim.set_cell_matrix(sim.cell().matrix() * params.dilation);
  sim.reset_contacts();  // every contact opened: no history is kept
  HertzMindlinParams elastic = sim.law();
  elastic.friction = 0.0;
  elastic.damping_ratio = 0.0;
  sim.set_law(elastic);
  sim.set_free_grain_damping(0.0);
  sim.set_global_damping(0.0);

  Grains& g = sim.mutable_grains();
  const Index n = g.size();
  // Maxwellian velocities, zero total momentum, no spin (frictionless: spin is inert).
  Vec3 momentum = Vec3::Zero();
  double mass = 0.0;
  for (Index k = 0; k < n; ++k) {
    for (int a = 0; a < 3; ++a)
      g.velocity[k][a] = params.velocity * random_normal(params.seed, RngStream::MixingVelocities, a, k);
    g.omega[k].setZero();
    momentum += g.mass[k] * g.velocity[k];
    mass += g.mass[k];
  }
  for (Index k = 0; k < n; ++k) g.velocity[k] -= momentum / mass;

  // Time step for a Hertz impact at 4 x the r.m.s. relative speed sqrt(6) v.
  double r_min = g.radius[0], m_min = g.mass[0];
  for (Index k = 0; k < n; ++k) {
    r_min = std::min(r_min, g.radius[k]);
    m_min = std::min(m_min, g.mass[k]);
  }
  const double v_rel = 4.0 * std::sqrt(6.0) * params.velocity;
  const double r_star = 0.5 * r_min;
  const double h_max = elastic.impact_overlap(r_star, 0.5 * m_min, v_rel);
  const double dt = params.dt_factor * std::sqrt(m_min / elastic.normal_stiffness(r_star, h_max));
  out.time_step = std::min(dt, sim.integration().time_step);
  sim.set_time_step(out.time_step);
  sim.compute_forces();  // forces of the dilated state (none, contacts are open)
  for (auto t : sim.contacts().touching) out.contacts_after_dilation += t;
  // Total energy at the start and at every return: nothing dissipates, so its
  // change is the integration error of the time step (mixing.hpp).
  auto energy = [&] { return sim.kinetic_energy() + elastic_energy(sim); };
  out.energy_start = energy();
  auto finish = [&]() -> MixingOutcome {
    out.energy_end = energy();
    return out;
  };

  // Mean square displacement from reduced-coordinate increments; the wrap of
  // a rebuild moves s by whole cell vectors, removed by rounding.
  const Mat3 h = sim.cell().matrix();
  const double a2 = sim.material().diameter * sim.material().diameter;
  std::vector<Vec3> previous(g.reduced.begin(), g.reduced.end());
  std::vector<Vec3> displacement(static_cast<size_t>(n), Vec3::Zero());
  std::vector<std::pair<long, double>> history;  // (steps, msd) for the plateau test
  while (out.steps < params.max_steps) {
    const RunReport r = sim.run(std::min(params.check_interval, params.max_steps - out.steps));
    out.steps += r.steps;
    double sum = 0.0;
    for (Index k = 0; k < n; ++k) {
      Vec3 ds = sim.grains().reduced[k] - previous[k];
      for (int a = 0; a < 3; ++a) ds[a] -= std::nearbyint(ds[a]);
      displacement[k] += h * ds;
      previous[k] = sim.grains().reduced[k];
      sum += displacement[k].squaredNorm();
    }
    out.msd = sum / double(n) / a2;
    if (r.status == RunStatus::NumericalTrouble) {
      out.status = r.status;
      out.message = r.message;
      return finish();
    }
    if (out.msd >= params.msd_target) {
      out.reached = true;
      return finish();
    }
    history.emplace_back(out.steps, out.msd);
    if (params.plateau_window > 0 && out.steps >= 2 * params.plateau_window) {
      // MSD one window ago (the last record at or before steps - window).
      double earlier = 0.0;
      for (const auto& [s, m] : history)
        if (s <= out.steps - params.plateau_window) earlier = m;
      if (earlier > 0.0 && out.msd < earlier * (1.0 + params.plateau_growth)) {
        out.plateau = true;
        return finish();
      }
    }
    if (progress && !progress(sim, out.msd)) {
      out.status = RunStatus::Stopped;  // not a plateau or a spent budget: the caller asked
      return finish();
    }
  }
  return finish();
}

}  // namespace packwave
