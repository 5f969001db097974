// The pulse between pistons (wave/piston_pulse.hpp) against closed forms and an
// independent computation: a chain of equal spheres between a floor and a
// piston under a static load, whose linear dynamics is a chain of masses and
// springs (K the Hertz stiffness of the pair contacts at the load, K_w that
// of the two wall contacts), with the long-wavelength speed c = d sqrt(K/m)
// and the dispersion omega = 2 sqrt(K/m) |sin(k d / 2)|.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.hpp"
#include "support/packings.hpp"
#include "wave/piston_pulse.hpp"

using namespace packwave;

namespace {

const Material kGlass = test::glass();
const double kR = 0.5 * kGlass.diameter;

struct Chain {
  Simulation sim;
  double k_pair = 0.0, k_wall = 0.0, mass = 0.0, spacing = 0.0;
};

/// n spheres on the z axis of a box 4R wide (no lateral neighbour), a floor
/// under them and a piston over them under the force f, every contact at its
/// Hertz overlap for f: in equilibrium to rounding, without gravity.
Chain chain(int n, double f, double mu) {
  const HertzMindlinParams law = test::law_of(kGlass, mu, 0.0);
  WallMaterial wm;
  wm.friction = mu;
  wm.damping_ratio = 0.0;
  const HertzMindlinParams wl = wall_law(kGlass, wm, law.lever_arm);
  const double hp = law.overlap_for_force(0.5 * kR, f), hw = wl.overlap_for_force(kR, f);
  std::vector<Vec3> s;
  std::vector<double> r;
  const double spacing = 2.0 * kR - hp;
  const double floor = 2.0 * kR;
  const double height = 2.0 * (kR - hw) + (n - 1) * spacing;
  const Vec3 box(4.0 * kR, 4.0 * kR, floor + height + 4.0 * kR);
  for (int k = 0; k < n; ++k) {
    s.push_back(Vec3(0.5, 0.5, (floor + kR - hw + k * spacing) / box.z()));
    r.push_back(kR);
  }
  const double mass = kGlass.sphere_mass(kR);
  const double k_wall = wl.normal_stiffness(kR, hw);
  IntegrationParams ip;
  ip.time_step = 0.05 * std::sqrt(mass / k_wall);
  ip.skin = 0.1 * kGlass.diameter;
  Chain c{Simulation(kGlass, law, PeriodicCell(Mat3(box.asDiagonal())), Grains::make(kGlass, r, s), ip,
                     CellControl{CellDrive::fixed(), CellLaw{}}, 1)};
  c.k_pair = law.normal_stiffness(0.5 * kR, hp);
  c.k_wall = k_wall;
  c.mass = c.sim.grains().mass[0];
  c.spacing = spacing;
  WallSet set;
  Wall fl;
  fl.name = "floor";
  fl.facing = 1.0;
  fl.position = fl.base = floor;
  fl.area = box.x() * box.y();
  fl.material = wm;
  Wall top = fl;
  top.name = "piston";
  top.facing = -1.0;
  top.position = top.base = floor + height;
  top.drive = WallDrive::Stress;
  top.target_stress = f / top.area;
  set.walls = {fl, top};
  c.sim.set_walls(std::move(set));
  c.sim.compute_forces();
  return c;
}

PulseParams chain_params(double frequency) {
  PulseParams p;
  p.wave = WaveType::P;
  p.piston_frequency = frequency;
  p.damping_ratio = 0.0;
  p.inverted_pair = false;
  p.receivers = 8;
  return p;
}

}  // namespace

TEST(PistonPulse, ChainsAffineSpeedIsItsLongWavelengthSpeed) {
  // Affinely, each pair spring of a chain strains as the sample: C_affine /
  // rho = K l^2 / m per spring, the walls' two springs adding theirs over
  // the n + 1 of the height.
  const Chain c = chain(20, 0.05, 0.3);
  const AffineSpeed a = piston_affine_speed(c.sim, WaveType::P);
  const double lever = 0.5 * (a.height - 19 * c.spacing);  // R - h_w, each wall's
  const double expected =
      std::sqrt((19 * c.k_pair * c.spacing * c.spacing + 2 * c.k_wall * lever * lever) / (20 * c.mass));
  EXPECT_NEAR(a.velocity / expected, 1.0, 1e-9)
      << "V_affine " << a.velocity << " c " << c.spacing * std::sqrt(c.k_pair / c.mass);
}

TEST(PistonPulse, ChainsTimeOfFlightIsItsLongWavelengthSpeed) {
  // At a wavelength of 40 spacings the Ricker's band (up to 2.5 f) reaches
  // k d = 0.39, where the chain's group velocity is cos(k d / 2) = 0.98 c:
  // every picker, piston to piston and over the receivers, within 2 % of c.
  const Chain c = chain(60, 0.05, 0.3);
  const double speed = c.spacing * std::sqrt(c.k_pair / c.mass);
  const PulseParams p = chain_params(speed / (40.0 * c.spacing));
  const PistonPulseRecord rec = run_piston_pulse(c.sim, p);
  ASSERT_EQ(rec.status, PulseStatus::Ok) << rec.message;
  const PistonPulseAnalysis a = analyse_piston_pulse(rec, p);
  for (const double v : {a.first_break.velocity, a.envelope_peak.velocity, a.cross_correlation.velocity,
                         a.first_arrival.velocity, a.envelope_fit.velocity, a.correlation_fit.velocity})
    EXPECT_NEAR(v / speed, 1.0, 0.02);
  EXPECT_TRUE(a.warnings.empty()) << a.warnings.front();
}

TEST(PistonPulse, ChainsDispersionIsTheLatticesClosedForm) {
  // At 10 spacings the band reaches half the cut-off 2 sqrt(K/m): the phase
  // velocity of the receivers (the upper ones, muted before the floor's
  // reflection) against omega / k with omega = 2 sqrt(K/m) sin(k d / 2),
  // within 0.3 % (the points measured here are within 1e-4 of it below
  // 1.6 sqrt(K/m); the band's edges, where the spectrum is weak, are left out).
  const Chain c = chain(60, 0.05, 0.3);
  const double w0 = std::sqrt(c.k_pair / c.mass);
  const double speed = c.spacing * w0;
  const PulseParams p = chain_params(speed / (10.0 * c.spacing));
  const PistonPulseRecord rec = run_piston_pulse(c.sim, p);
  ASSERT_EQ(rec.status, PulseStatus::Ok) << rec.message;
  const PistonPulseAnalysis a = analyse_piston_pulse(rec, p);
  int checked = 0;
  for (const DispersionPoint& d : a.dispersion) {
    const double om = 2 * std::numbers::pi * d.frequency;
    if (om > 1.6 * w0) continue;
    const double k = 2.0 / c.spacing * std::asin(om / (2 * w0));
    EXPECT_NEAR(d.phase_velocity / (om / k), 1.0, 3e-3) << "at " << d.frequency << " Hz";
    ++checked;
  }
  EXPECT_GT(checked, 20);
  // Below the cut-off the first break travels at c, the envelope at the
  // group velocity of the band, slower.
  EXPECT_NEAR(a.first_break.velocity / speed, 1.0, 0.01);
  EXPECT_LT(a.envelope_peak.velocity, a.first_break.velocity);
}

TEST(PistonPulse, SourcesWorkIsTheSamplesEnergyAndTheResponseIsLinear) {
  // Undamped, the source's work is what the grains gain (elastic, with the
  // walls' contacts, and kinetic in Verlet's form): equal to 1e-4. The S
  // wave's work is of second order in its amplitude (no preload along x),
  // while the contacts' energies carry an absolute noise of F ulp(z), 1e-20 J
  // per contact, from the positions' rounding: measured at a peak strain of
  // 1e-7 the S balance scattered by 20 % with the time step; at 1e-5 it is
  // far above that noise. Half the amplitude gives half the detector's
  // signal within 1e-3 (the Hertz law's second order, of relative size the
  // pulse's strain over the contacts' h / d, measured 1.6e-4). P along the
  // chain, and S: the piston sliding across carries the top grain by friction.
  const Chain c = chain(30, 0.05, 0.3);
  const double speed = c.spacing * std::sqrt(c.k_pair / c.mass);
  for (const WaveType wave : {WaveType::P, WaveType::S}) {
    PulseParams p = chain_params(speed / (10.0 * c.spacing));
    p.wave = wave;
    if (wave == WaveType::S) p.amplitude = 1e-5;
    const PistonPulseRecord r = run_piston_pulse(c.sim, p);
    ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
    EXPECT_GT(r.energy.work, 0.0);
    EXPECT_NEAR((r.energy.final - r.energy.initial) / r.energy.work, 1.0, 1e-4) << to_string(wave);
    PulseParams half = p;
    half.amplitude *= 0.5;
    const PistonPulseRecord h = run_piston_pulse(c.sim, half);
    double peak = 0.0, diff = 0.0;
    for (size_t k = 0; k < r.ends.value[1].size(); ++k) {
      peak = std::max(peak, std::abs(r.ends.value[1][k]));
      diff = std::max(diff, std::abs(r.ends.value[1][k] - 2.0 * h.ends.value[1][k]));
    }
    EXPECT_GT(peak, 0.0);
    EXPECT_LT(diff / peak, 1e-3) << to_string(wave);
  }
}

TEST(PistonPulse, BadInputIsRefused) {
  const Chain c = chain(20, 0.05, 0.3);
  const double speed = c.spacing * std::sqrt(c.k_pair / c.mass);
  // A frequency whose wavelength, even at the affine speed, is under 2 diameters.
  EXPECT_THROW((void)run_piston_pulse(c.sim, chain_params(speed / (1.5 * kGlass.diameter))), InputError);
  // A state without a piston.
  Simulation open = c.sim;
  WallSet set = open.walls();
  set.walls.pop_back();
  open.set_walls(set);
  EXPECT_THROW((void)run_piston_pulse(open, chain_params(1e5)), InputError);
}
