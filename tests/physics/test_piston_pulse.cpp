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
#include "elasticity/stiffness.hpp"
#include "io/state_file.hpp"
#include "support/packings.hpp"
#include "support/walled.hpp"
#include "wave/piston_pulse.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_piston_pulse {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

using test::Chain;

Chain chain(int n, double f, double mu) { return test::chain(kGlass, n, f, mu); }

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

TEST(PistonPulse, FccCrystalsSpeedIsItsC11AndItsLayersDisperse) {
  // An FCC crystal of 60 (100) layers between the walls, periodic across
  // (tests/support/walled.hpp): along z it is a chain of layers a / 2 apart,
  // each grain tied to the next layer by K_layer (test_piston_stiffness.cpp),
  // so c = sqrt(C_zzzz / rho) of the periodic crystal at the same overlap
  // (its stiffness matrix, elasticity/stiffness.hpp) and omega = 2
  // sqrt(K_layer / m) sin(k a / 4). At 40 layer spacings the receivers' fits
  // within 2 % of c, as the chain's; at 10, the receivers' phase velocity
  // within 0.3 % of the lattice's below 1.6 sqrt(K_layer / m).
  const double h = 1e-3 * kGlass.diameter;
  const test::FccColumn c = test::fcc_column(kGlass, 60, 2, h, 0.3);
  Simulation crystal = test::fcc_lattice(kGlass, test::law_of(kGlass, 0.3, 0.0), 2, h, 1e-9);
  crystal.compute_forces();
  const Moduli m = compute_moduli(crystal);
  ASSERT_EQ(m.status, ModuliStatus::Ok) << m.message;
  const double speed = std::sqrt(m.stiffness(2, 2) / m.density);
  const double spacing = 0.5 * c.lattice;
  PulseParams p = chain_params(speed / (40.0 * spacing));
  const PistonPulseAnalysis a = analyse_piston_pulse(run_piston_pulse(c.sim, p), p);
  for (const double v : {a.first_arrival.velocity, a.envelope_fit.velocity, a.correlation_fit.velocity})
    EXPECT_NEAR(v / speed, 1.0, 0.02);
  // Piston to piston the time includes the two wall contacts, softer than a
  // layer's ties, each a delay of order 1 / omega_0 on the 60 / omega_0 of
  // the crystal (measured 3 % by the first break, 4 % by cross-correlation);
  // the detector's envelope peaks on the floor's ringing, later: the
  // laboratory's own picks are the first break and the correlation.
  EXPECT_NEAR(a.first_break.velocity / speed, 0.97, 0.02);
  EXPECT_NEAR(a.cross_correlation.velocity / speed, 0.96, 0.02);
  const double w0 = speed / spacing;  // sqrt(K_layer / m)
  p = chain_params(speed / (10.0 * spacing));
  const PistonPulseRecord rec = run_piston_pulse(c.sim, p);
  ASSERT_EQ(rec.status, PulseStatus::Ok) << rec.message;
  int checked = 0;
  for (const DispersionPoint& d : analyse_piston_pulse(rec, p).dispersion) {
    const double om = 2 * std::numbers::pi * d.frequency;
    if (om > 1.6 * w0) continue;
    const double k = 2.0 / spacing * std::asin(om / (2 * w0));
    EXPECT_NEAR(d.phase_velocity / (om / k), 1.0, 3e-3) << "at " << d.frequency << " Hz";
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(PistonPulse, RandomColumnsTimeOfFlightIsItsStaticSpeed) {
  // A random column periodic across, 6 x 6 by 60 diameters, poured and
  // loaded to 100 kPa by packwave laboratory (tests/data/lab_column_6x60.toml:
  // 2 426 grains, 15 on the piston): at a wavelength of 8 diameters (6.4
  // measured), short against H and long against d, the time of flight
  // piston to piston by cross-correlation against sqrt(M / rho) and sqrt(G_p
  // / rho) of the same sample's stiffness (elasticity/piston_stiffness.hpp).
  // Measured from 4 to 19 diameters: P 0.2 to 1.1 % above, S 2.4 to 2.8 %
  // below (docs/laboratory.md); the bounds, 3 % and 5 %, hold that spread
  // and what is left of the dispersion, the 15 piston contacts' compliance
  // and the sliding contacts the matrix keeps stuck.
  const Simulation s = load_state(std::string(PACKWAVE_TEST_DATA) + "/lab_column_6x60.pwstate");
  const PistonStiffness st = compute_piston_stiffness(s);
  // Its matrix with the geometric term is indefinite (the pre-stress of its
  // force chains); the static speeds are those without it, status
  // no-geometric, and the pulse agrees with them (issue 37).
  ASSERT_EQ(st.status, ModuliStatus::NoGeometric) << st.message;
  for (const WaveType wave : {WaveType::P, WaveType::S}) {
    PulseParams p;
    p.wave = wave;
    p.amplitude = 1e-6;
    p.piston_frequency = 0.0;
    p.wavelength = 8.0;
    const PistonPulseRecord rec = run_piston_pulse(s, p);
    ASSERT_EQ(rec.status, PulseStatus::Ok) << rec.message;
    const PistonPulseAnalysis a = analyse_piston_pulse(rec, p);
    const double reference = wave == WaveType::P ? st.v_p : st.v_s;
    EXPECT_NEAR(a.cross_correlation.velocity / reference, 1.0, wave == WaveType::P ? 0.03 : 0.05)
        << to_string(wave) << " " << a.cross_correlation.velocity << " against " << reference;
  }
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

}  // namespace packwave_test_piston_pulse
