#include "protocols/laboratory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/rng.hpp"
#include "dynamics/grain_order.hpp"
#include "dynamics/time_step.hpp"
#include "protocols/laboratory_pour.hpp"

namespace packwave {

namespace {

using namespace laboratory_pour;

constexpr double kPi = std::numbers::pi;

/// The grains' law with friction mu, its moduli scaled by `stiffness` (the
/// deposition's softening, header; exactly the material's at 1).
HertzMindlinParams grain_law(const Material& m, const LaboratoryPlan& plan, double friction,
                             double stiffness) {
  HertzMindlinParams law;
  law.plane_strain_modulus =
      stiffness == 1.0 ? m.plane_strain_modulus() : stiffness * m.plane_strain_modulus();
  law.poisson_ratio = m.poisson_ratio;
  law.friction = friction;
  law.damping_ratio = plan.damping_ratio;
  return law;
}

/// The deposition's time step: the impacts at the fall speed (and the taps').
double deposition_time_step(const Material& m, const LaboratoryPlan& plan, const HertzMindlinParams& law,
                            double r_min) {
  const LaboratoryParams& p = plan.params;
  const double v = 1.5 * std::sqrt(2.0 * p.gravity * (p.drop_height + kSlab + 1.0) * m.diameter) +
                   p.tap_acceleration * p.gravity * p.tap_duration / kPi;
  const double mass = m.sphere_mass(r_min);
  const double hp = law.impact_overlap(0.5 * r_min, 0.5 * mass, v);
  const double dt_pair = std::sqrt(mass / law.normal_stiffness(0.5 * r_min, hp));
  const HertzMindlinParams wl =
      wall_law(m, p.wall, law.lever_arm, law.plane_strain_modulus / m.plane_strain_modulus());
  const double hw = wl.impact_overlap(r_min, mass, v);
  const double dt_wall = std::sqrt(mass / wl.normal_stiffness(r_min, hw));
  return plan.dt_factor * std::min(dt_pair, dt_wall);
}

/// The poured samples smaller than this keep the order of their pouring:
/// `--threads auto` gives them one thread (one per 2000 grains), so no range
/// boundary, and their engine (0.5-1 kB per grain, docs/performance.md) stays
/// within a core's 1-2 MB L2 cache (the order's cost was measured at 32 000
/// beads, not below); so the small samples of the tests and examples keep
/// the trajectories their checks were written on.
constexpr Index kPouredRenumberGrains = 2048;

/// Run `steps` steps in chunks, the progress asked between them; false when stopped.
bool run_for(Simulation& sim, long steps, const LaboratoryPlan& plan, const std::string& stage,
             const DepositionProgress& where, const LaboratoryProgress& progress, RunReport& report) {
  const long chunk = std::max<long>(1, plan.params.check_interval);
  for (long done = 0; done < steps;) {
    const long n = std::min(chunk, steps - done);
    report = sim.run(n);
    done += n;
    if (report.status != RunStatus::Completed) return false;
    if (progress && !progress(stage, sim, where, false)) {
      report.status = RunStatus::Stopped;
      return false;
    }
  }
  return true;
}

/// Run until the kinetic energy per grain is below settle_energy m g a and
/// every grain's net force below settle_force m g, or for `longest` seconds
/// (counted in where.unsettled: a bed handed on while it still moves is said).
bool settle(Simulation& sim, const LaboratoryPlan& plan, double longest, const std::string& stage,
            DepositionProgress& where, const LaboratoryProgress& progress, RunReport& report, long& steps) {
  const LaboratoryParams& p = plan.params;
  const Material& m = sim.material();
  const double weight = m.sphere_mass(0.5 * m.diameter) * p.gravity;
  const double bound = p.settle_energy * weight * m.diameter;
  const double force_bound = p.settle_force * weight;
  const double dt = sim.integration().time_step;
  const long budget = static_cast<long>(std::ceil(longest / dt));
  bool at_rest = false;
  for (long done = 0; done < budget && !at_rest;) {
    const long n = std::min<long>(p.check_interval, budget - done);
    if (!run_for(sim, n, plan, stage, where, progress, report)) return false;
    done += n;
    steps += n;
    if (sim.kinetic_energy() / double(sim.grains().size()) >= bound) continue;
    // The energy alone is small at the turning points of the bed's vibration too.
    double fmax = 0.0;
    for (const Vec3& f : sim.grains().force) fmax = std::max(fmax, f.norm());
    at_rest = fmax < force_bound;
  }
  ++where.settlings;
  if (!at_rest) ++where.unsettled;
  return true;
}

/// Every grain damped at `rate` [1/s], those on one contact or none too: the
/// stiffening's settling (header); 0 is the deposition's own damping, none
/// (make_container).
void damp_every_grain(Simulation& sim, double rate) {
  sim.set_free_grain_damping(0.0);
  sim.set_free_grains(1, true);
  sim.set_global_damping(rate);
}

/// The stages that restore the moduli from deposition_stiffness, a factor of
/// 10 (at most) each (header).
std::int64_t stiffening_stages(const LaboratoryParams& p) {
  return p.deposition_stiffness >= 1.0
             ? 0
             : std::max<std::int64_t>(
                   1, static_cast<std::int64_t>(std::ceil(-std::log10(p.deposition_stiffness) - 1e-9)));
}

/// The longest settling of a stage of the stiffening in a bed of inertial
/// time t_g: a layer's, settle_time, and no more than stiffening_time t_g (header).
double stiffening_settle_time(const LaboratoryParams& p, double t_g) {
  return std::min(p.settle_time, p.stiffening_time * t_g);
}

/// The moduli's factor after `stage` of the stiffening's stages: f^(1 - stage / stages).
double stiffness_after(const LaboratoryParams& p, std::int64_t stage) {
  const std::int64_t n = stiffening_stages(p);
  return stage >= n ? 1.0 : std::pow(p.deposition_stiffness, 1.0 - double(stage) / double(n));
}

}  // namespace

std::vector<double> laboratory_diameters(const LaboratoryParams& p, const Material& m, std::uint64_t seed) {
  const double a = m.diameter;
  const Geometry geo = geometry_of(p, m);
  const double v_mean = kPi / 6.0 * mean_cube(p.size_min * a, p.size_max * a);
  const auto n = std::max<Index>(1, static_cast<Index>(std::llround(0.6 * geo.area * p.height * a / v_mean)));
  std::vector<double> d(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k)
    d[k] = a * (p.size_min + (p.size_max - p.size_min) * random_uniform(seed, RngStream::LaboratoryDiameters,
                                                                        static_cast<std::uint64_t>(k), 0));
  return d;
}

double expected_laboratory_steps(const Material& material, const LaboratoryPlan& plan) {
  const LaboratoryParams& p = plan.params;
  const double r_min = 0.5 * p.size_min * material.diameter;
  const double mu = p.deposition == Deposition::Lubricated ? p.lubricated_friction : plan.friction;
  const double dt =
      deposition_time_step(material, plan, grain_law(material, plan, mu, p.deposition_stiffness), r_min);
  const double layers = p.deposition == Deposition::Pour ? 1.0 : double(p.layers);
  const double taps = p.deposition == Deposition::Layers ? double(p.taps) : 0.0;
  const double pour = 0.6 * material.density * p.height * material.diameter / p.flux;
  const double time = pour + layers * p.settle_time + layers * taps * (p.tap_duration + p.settle_time);
  // t_g of the bed poured at a solid fraction of 0.6 (laboratory_diameters).
  const double t_g =
      material.inertial_time(0.6 * material.density * p.gravity * p.height * material.diameter);
  double stiffening = 0.0;
  for (std::int64_t s = 1; s <= stiffening_stages(p); ++s)
    stiffening +=
        stiffening_settle_time(p, t_g) /
        deposition_time_step(material, plan, grain_law(material, plan, mu, stiffness_after(p, s)), r_min);
  return time / dt + stiffening + kOedometerSteps * double(p.preload.size() + p.stresses.size());
}

std::vector<std::string> laboratory_plan_errors(const LaboratoryParams& p) {
  std::vector<std::string> errors;
  if (p.size_max < p.size_min)
    errors.push_back(
        fmt::format("laboratory.size_max ({}) is below laboratory.size_min ({})", p.size_max, p.size_min));
  if (p.width < 3.0 * p.size_max)
    errors.push_back(
        fmt::format("laboratory.width ({} diameters) is narrower than 3 of the largest beads ({} diameters)",
                    p.width, 3.0 * p.size_max));
  if (p.container == Container::Periodic && p.width < 2.0 * p.size_max + 0.2)
    errors.push_back("laboratory.width is narrower than one neighbour cutoff of the periodic box");
  if (p.stresses.empty())
    errors.push_back("laboratory.stresses is empty: the path needs at least one stress");
  return errors;
}

Simulation make_container(const Material& material, const LaboratoryPlan& plan, int threads) {
  const LaboratoryParams& p = plan.params;
  const Geometry geo = geometry_of(p, material);
  const std::vector<double> diameters = laboratory_diameters(p, material, plan.seed);
  const double mu = p.deposition == Deposition::Lubricated ? p.lubricated_friction : plan.friction;
  const HertzMindlinParams law = grain_law(material, plan, mu, p.deposition_stiffness);

  WallSet set;
  Wall floor;
  floor.name = "floor";
  floor.shape = WallShape::Plane;
  floor.drive = WallDrive::Imposed;
  floor.facing = 1.0;
  floor.position = floor.base = geo.floor;
  floor.area = geo.area;
  floor.material = p.wall;
  if (p.deposition == Deposition::Lubricated) floor.material.friction = p.lubricated_friction;
  set.walls.push_back(floor);
  if (geo.cylinder) {
    Wall side = floor;
    side.name = "side";
    side.shape = WallShape::Cylinder;
    side.position = side.base = 0.0;
    side.center_x = geo.cx;
    side.center_y = geo.cy;
    side.radius = geo.rc;
    set.walls.push_back(side);
  }
  set.gravity = Vec3(0.0, 0.0, -p.gravity);
  set.gravity_ramp = p.gravity_ramp;

  const Index capacity = batch_capacity(p, material, geo);
  const Batch first =
      release_batch(nullptr, geo, material, diameters, 0,
                    std::min<Index>(capacity, static_cast<Index>(diameters.size())), 0, plan.seed);
  Grains grains = grains_of(first, material, geo, fall_speed(p, material));
  const double r_min = 0.5 * p.size_min * material.diameter;
  IntegrationParams ip;
  ip.time_step = deposition_time_step(material, plan, law, r_min);
  ip.skin = plan.skin * material.diameter;
  // No damping of grains that touch nothing: they are falling.
  ip.free_grain_damping = 0.0;
  ip.global_damping = 0.0;
  Simulation sim(material, law, PeriodicCell(Vec3(geo.lx, geo.ly, geo.lz).asDiagonal()), std::move(grains),
                 ip, CellControl{CellDrive::fixed(), CellLaw{}}, threads);
  sim.set_walls(std::move(set));
  sim.compute_forces();
  return sim;
}

DepositionOutcome deposit(Simulation& sim, const LaboratoryPlan& plan, DepositionProgress& where,
                          const LaboratoryProgress& progress) {
  const LaboratoryParams& p = plan.params;
  const Material& m = sim.material();
  const Geometry geo = geometry_of(sim, p);
  const std::vector<double> diameters = laboratory_diameters(p, m, plan.seed);
  const auto total = static_cast<Index>(diameters.size());
  const Index capacity = batch_capacity(p, m, geo);
  const double speed = fall_speed(p, m);
  const double dt = sim.integration().time_step;
  const std::int64_t layers = p.deposition == Deposition::Pour ? 1 : p.layers;
  DepositionOutcome out;
  // The first batch is the container's own (make_container).
  if (where.batch == 0) {
    where.batch = 1;
    where.poured = sim.grains().size();
  }
  RunReport report;
  auto stopped = [&]() {
    out.status = report.status;
    out.message = report.message;
    out.grains = sim.grains().size();
    return out;
  };
  auto pour_time = [&](Index inserted) {
    double mass = 0.0;
    for (Index k = 0; k < inserted; ++k) mass += m.sphere_mass(0.5 * diameters[where.poured - inserted + k]);
    if (inserted == 0) mass = double(capacity) * m.sphere_mass(0.25 * (p.size_min + p.size_max) * m.diameter);
    return mass / (p.flux * geo.area);
  };
  for (; where.layer < layers; ++where.layer) {
    const Index target = total * (where.layer + 1) / layers;
    const std::string layer = fmt::format("layer {}/{}", where.layer + 1, layers);
    while (where.poured < target) {
      const Index want = std::min<Index>(capacity, target - static_cast<Index>(where.poured));
      const Batch b = release_batch(&sim, geo, m, diameters, where.poured, want, where.batch, plan.seed);
      const auto inserted = static_cast<Index>(b.x.size());
      if (inserted > 0) {
        sim.add_grains(grains_of(b, m, geo, speed));
        // The beads come numbered in the order they are poured, each batch
        // over the whole section: along a Morton curve again when that order
        // spreads neighbours too far for the pass (dynamics/grain_order.hpp;
        // a 32 000-bead cylinder poured so was 4.9 times its curve, and
        // stepped 5-8 % slower: docs/performance.md, "The order of a poured
        // sample"). It depends on the state alone, so a resumed deposition
        // renumbers where the first did. Not below kPouredRenumberGrains.
        renumber_if_scattered(sim, kPouredRenumberGrains);
      }
      where.poured += inserted;
      ++where.batch;
      const long steps = std::max<long>(1, std::lround(pour_time(inserted) / dt));
      out.poured_time += double(steps) * dt;
      if (!run_for(sim, steps, plan, layer + " pour", where, progress, report)) return stopped();
      out.steps += steps;
      if (progress && !progress(layer + " pour", sim, where, true)) {
        report.status = RunStatus::Stopped;
        return stopped();
      }
    }
    if (!where.settled) {
      // The layer poured: its settling, taps and the oedometer run along the
      // curve itself (the batches since the last renumbering came in their
      // own order: a 32 000-bead pour ended 2.55 times its curve without this).
      renumber_if_scattered(sim, kPouredRenumberGrains, 1.0);
      if (!settle(sim, plan, p.settle_time, layer + " settling", where, progress, report, out.steps))
        return stopped();
      where.settled = true;
      if (progress && !progress(layer + " settled", sim, where, true)) {
        report.status = RunStatus::Stopped;
        return stopped();
      }
    }
    const std::int64_t taps = p.deposition == Deposition::Layers ? p.taps : 0;
    while (where.tap < taps) {
      // One cosine bump of the container (header): peak acceleration Gamma g.
      const double tau = p.tap_duration;
      const double lift = 2.0 * p.tap_acceleration * p.gravity * std::pow(tau / (2.0 * kPi), 2);
      const double t0 = sim.time();
      sim.mutable_walls().imposed_offset = [=](double t) {
        const double u = (t - t0) / tau;
        return Vec3(0.0, 0.0, u <= 0.0 || u >= 1.0 ? 0.0 : 0.5 * lift * (1.0 - std::cos(2.0 * kPi * u)));
      };
      const std::string tap = fmt::format("{} tap {}/{}", layer, where.tap + 1, taps);
      const long steps = std::lround(tau / dt) + 1;
      const bool ran = run_for(sim, steps, plan, tap, where, progress, report);
      sim.mutable_walls().imposed_offset = nullptr;
      if (!ran) return stopped();
      out.steps += steps;
      if (!settle(sim, plan, p.settle_time, tap + " settling", where, progress, report, out.steps))
        return stopped();
      ++where.tap;  // done: the checkpoint resumes after it
      if (progress && !progress(tap, sim, where, true)) {
        report.status = RunStatus::Stopped;
        return stopped();
      }
    }
    where.tap = 0;
    where.settled = false;
  }
  // The moduli restored by stages (header), each settled; the last exactly the material's.
  const double r_min = 0.5 * p.size_min * m.diameter;
  const double mu = sim.law().friction;
  // The stiffening's settling damped at stiffening_damping / t_g, each stage
  // at most settle_time and stiffening_time t_g (header).
  const double t_g = m.inertial_time(sim.grains().total_mass() * p.gravity / geo.area);
  if (where.stiffened < stiffening_stages(p)) damp_every_grain(sim, p.stiffening_damping / t_g);
  while (where.stiffened < stiffening_stages(p)) {
    const HertzMindlinParams law = grain_law(m, plan, mu, stiffness_after(p, where.stiffened + 1));
    sim.set_law(law);
    sim.set_time_step(deposition_time_step(m, plan, law, r_min));
    const std::string stage = fmt::format("stiffening {}/{}", where.stiffened + 1, stiffening_stages(p));
    if (!settle(sim, plan, stiffening_settle_time(p, t_g), stage, where, progress, report, out.steps))
      return stopped();
    ++where.stiffened;  // done: the checkpoint resumes after it
    if (where.stiffened == stiffening_stages(p)) damp_every_grain(sim, 0.0);
    if (progress && !progress(stage, sim, where, true)) {
      report.status = RunStatus::Stopped;
      return stopped();
    }
  }
  if (p.deposition == Deposition::Lubricated) {
    // The friction restored before loading; every contact starts at F_T = 0 (MODEL.md s.2).
    HertzMindlinParams law = sim.law();
    law.friction = plan.friction;
    sim.set_law(law);
    sim.set_friction(plan.friction, true);
    for (Wall& w : sim.mutable_walls().walls) w.material.friction = p.wall.friction;
  }
  out.completed = true;
  out.grains = sim.grains().size();
  return out;
}

}  // namespace packwave
