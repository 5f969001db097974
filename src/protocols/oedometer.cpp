// The oedometer of the laboratory's sample (protocols/laboratory.hpp, its
// header says the piston's law and the equilibrium criterion).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dynamics/time_step.hpp"
#include "protocols/laboratory.hpp"

namespace packwave {

namespace {

/// K_N of a grain-wall contact over that of a pair at the same force, and of
/// their masses m / m*: the wall's oscillation time over the pair's squared.
double wall_time_ratio2(const Material& m, const HertzMindlinParams& law, const WallMaterial& w, double r) {
  const HertzMindlinParams wl = wall_law(m, w, law.lever_arm);
  const double f = 1e-3;  // any force: both stiffnesses go as F^(1/3)
  const double kp = law.normal_stiffness(0.5 * r, law.overlap_for_force(0.5 * r, f));
  const double kw = wl.normal_stiffness(r, wl.overlap_for_force(r, f));
  return kp / kw;  // sqrt(m / kw) over sqrt(m / kp) squared, with the pair's mass taken as m (time_step.hpp)
}

double min_radius(const Simulation& sim) {
  return *std::min_element(sim.grains().radius.begin(), sim.grains().radius.end());
}

/// Where grain k is and what holds it: its height above the floor and its
/// distance from the axis in diameters, its touching contacts (walls apart).
std::string grain_where(const Simulation& sim, Index k, double floor, double a) {
  const Vec3 x = sim.cell().matrix() * sim.grains().reduced[k];
  int pairs = contact_counts(sim, touching_contacts(sim))[static_cast<size_t>(k)];
  std::string walls;
  for (size_t w = 0; w < sim.walls().walls.size(); ++w)
    if (sim.walls().contacts[w].touching[static_cast<size_t>(k)]) {
      walls += " " + sim.walls().walls[w].name;
      --pairs;
    }
  const int side = sim.walls().find("side");
  const double rho = side < 0 ? 0.0
                              : std::hypot(x.x() - sim.walls().walls[side].center_x,
                                           x.y() - sim.walls().walls[side].center_y);
  return fmt::format("grain {} at z {:.2f} a, r {:.2f} a, {} grain contacts{}{}", k, (x.z() - floor) / a,
                     rho / a, pairs, walls.empty() ? "" : ", walls", walls);
}

}  // namespace

EquilibriumResiduals oedometer_residuals(const Simulation& sim, double target, Index* worst) {
  const double a = sim.material().diameter;
  double fmax = 0.0, tmax = 0.0;
  for (Index k = 0; k < sim.grains().size(); ++k) {
    const double f = sim.grains().force[k].norm();
    if (f > fmax) {
      fmax = f;
      if (worst) *worst = k;
    }
    tmax = std::max(tmax, sim.grains().torque[k].norm());
  }
  const Wall& pw = sim.walls().walls.at(static_cast<size_t>(sim.walls().find("piston")));
  EquilibriumResiduals r;
  r.force = fmax / (a * a * target);
  r.torque = tmax / (a * a * a * target);
  r.stress = std::abs(pw.force.z() - target * pw.area) / (target * pw.area);
  r.kinetic = sim.kinetic_energy() / double(sim.grains().size()) / (target * a * a * a);
  return r;
}

OedometerStep oedometer_step(Simulation& sim, const LaboratoryPlan& plan, double target,
                             const LaboratoryProgress& progress) {
  const LaboratoryParams& p = plan.params;
  const Material& m = sim.material();
  const double a = m.diameter;
  // The container's floor: its height at rest and the cross-section (make_container).
  const Wall floor = sim.walls().walls[sim.walls().find("floor")];
  if (sim.walls().find("piston") < 0) {
    // The piston on the highest grain; the container fixed from now on.
    WallSet set = sim.walls();
    for (Wall& w : set.walls) {
      w.drive = WallDrive::Fixed;
      w.position = w.base;
      w.velocity = 0.0;
    }
    double top = floor.base;
    for (Index k = 0; k < sim.grains().size(); ++k)
      top = std::max(top, (sim.cell().matrix() * sim.grains().reduced[k]).z() + sim.grains().radius[k]);
    Wall piston;
    piston.name = "piston";
    piston.shape = WallShape::Plane;
    piston.drive = WallDrive::Stress;
    piston.facing = -1.0;
    piston.position = piston.base = top;
    piston.area = floor.area;
    piston.material = p.wall;
    set.walls.push_back(piston);
    set.imposed_offset = nullptr;
    sim.set_walls(std::move(set));
  }
  WallSet& set = sim.mutable_walls();
  Wall& piston = set.walls[set.find("piston")];
  const double height = piston.position - floor.base;
  const double grains_mass = sim.grains().total_mass();
  const double mean_mass = m.sphere_mass(0.5 * a);
  piston.target_stress = target;
  piston.mass = p.piston_mass * grains_mass;
  const double stiffness =
      std::pow(m.plane_strain_modulus(), 2.0 / 3.0) * std::cbrt(target) * floor.area / height;
  piston.damping_rate = 2.0 * p.piston_damping * std::sqrt(stiffness / piston.mass);
  piston.max_speed = plan.max_inertia_number * height * std::sqrt(a * target / mean_mass);
  // The time step of the stress (dynamics/time_step.hpp), shortened where the walls' contacts are stiffer.
  const double r_min = min_radius(sim);
  const double dt_pairs = stable_time_step(m, sim.law(), r_min, target, plan.dt_factor, plan.force_factor);
  sim.set_time_step(dt_pairs * std::min(1.0, std::sqrt(wall_time_ratio2(m, sim.law(), p.wall, r_min))));
  const double t_i = m.inertial_time(target);
  // Grains that cannot rest under gravity (fewer than three contacts, walls
  // included: a sphere on two rolls down their groove) take their own, weaker
  // damping, loose_grain_damping / t_i: at the global rate such a grain creeps
  // at the terminal speed g / rate and holds the force criterion, undamped it
  // bounces in its cage (docs/laboratory.md, "Found", measures both). The
  // others take the global damping.
  sim.set_free_grain_damping(p.loose_grain_damping / t_i);
  sim.set_free_grains(3, false);
  sim.set_global_damping(plan.global_damping / t_i);

  OedometerStep out;
  out.target = target;
  const std::string stage = fmt::format("sigma {:.4g} Pa", target);
  DepositionProgress where;
  RunReport report;
  for (long done = 0; done < p.max_steps;) {
    const long chunk = std::min<long>(p.check_interval, p.max_steps - done);
    report = sim.run(chunk);
    done += chunk;
    out.steps += chunk;
    if (report.status != RunStatus::Completed) break;
    Index worst = 0;
    const EquilibriumResiduals r = oedometer_residuals(sim, target, &worst);
    out.force_residual = r.force;
    out.torque_residual = r.torque;
    out.stress_residual = r.stress;
    out.kinetic_residual = r.kinetic;
    const EquilibriumTolerances& tol = plan.tolerances;
    out.equilibrium = r.satisfied(tol);
    if (out.equilibrium) break;
    // The residuals over their tolerances in the progress line: what a long step waits for.
    // The grain with the largest force says why the force does not settle.
    const std::string line = fmt::format(
        "{}  force {:.2g}  torque {:.2g}  stress {:.2g}  kinetic {:.2g} (x tolerance); largest force on {}",
        stage, out.force_residual / tol.force, out.torque_residual / tol.torque,
        out.stress_residual / tol.stress, out.kinetic_residual / tol.kinetic,
        progress ? grain_where(sim, worst, floor.base, a) : std::string());
    if (progress && !progress(line, sim, where, false)) {
      report.status = RunStatus::Stopped;
      break;
    }
  }
  out.status = report.status;
  out.message = report.message;
  if (!out.equilibrium && out.status == RunStatus::Completed)
    out.message = fmt::format("no equilibrium at {:.4g} Pa within {} steps", target, p.max_steps);
  out.measures = measure_laboratory(sim, p.core_margin * a);
  return out;
}

}  // namespace packwave
