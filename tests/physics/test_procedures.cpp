// The preparation procedures and compression paths at small N (docs/physics.md
// sections 4-6): what each step of a procedure does mechanically. The paper's
// numbers need N = 4000 and are reported in docs/results.md, not asserted here.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/packing_stats.hpp"
#include "dynamics/reference_forces.hpp"
#include "protocols/mixing.hpp"
#include "protocols/preparation.hpp"
#include "protocols/pressure_path.hpp"
#include "session/setup.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_procedures {
using namespace packwave;

namespace {

Config small_config(std::uint64_t seed = 3) {
  Config cfg;
  cfg.preparation.grains = 200;
  cfg.preparation.seed = seed;
  cfg.mixing.max_steps = 300000;
  return cfg;
}

/// Runs a procedure and checks, independently of the run's own bookkeeping,
/// that the state it reports as equilibrated is one.
Simulation prepared(Protocol protocol, PreparationOutcome* outcome = nullptr, std::uint64_t seed = 3) {
  const Config cfg = small_config(seed);
  const PreparationPlan plan = preparation_plan(cfg, protocol);
  Simulation sim = make_gas_simulation(cfg, assembly_friction(plan));
  const PreparationOutcome out = prepare_packing(sim, plan);
  EXPECT_TRUE(out.equilibrium) << to_string(protocol) << " stopped in " << out.failed_stage;
  const EquilibriumResiduals r = equilibrium_residuals(sim, cfg.preparation.pressure);
  EXPECT_TRUE(r.satisfied(cfg.equilibrium));
  // The all-pairs path at the reported state (the tangential forces the last
  // pass left, dt = 0). It takes the damping with the full-step velocities, the
  // pass with the half-step ones: measured, this moves a net force by 1e-3 to
  // 1.2e-2 of the tolerance (the latter: grain 156 of the C sample, seed 4,
  // since its A state is minimised; the next evaluation, with one more
  // tangential increment, would move it by up to 0.8 of it), hence 3e-2 of it here.
  const ReferenceForces ref = reference_forces(sim, false);
  const double a = cfg.material.diameter, p = cfg.preparation.pressure;
  const double tol = cfg.equilibrium.force * a * a * p;
  for (Index k = 0; k < sim.grains().size(); ++k) {
    EXPECT_LT((ref.force[k] - sim.grains().force[k]).norm(), 3e-2 * tol) << "grain " << k;
    EXPECT_LT(ref.force[k].norm(), (1.0 + 1e-2) * tol) << "grain " << k;
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sim.stress()(k, k), p, cfg.equilibrium.stress * p);
  if (outcome) *outcome = out;
  return sim;
}

const Simulation& state_a() {
  static const Simulation sim = prepared(Protocol::A);
  return sim;
}

}  // namespace

TEST(Procedures, FrictionlessAssemblyIsIsostatic) {
  // mu = 0: the backbone is isostatic in the rigid limit, z* -> 6 (Roux 2000);
  // at 10 kPa (h/a ~ 5e-5) and N = 200, within [5.8, 6.3].
  const PackingStats s = packing_stats(state_a());
  EXPECT_GT(s.z_star, 5.8);
  EXPECT_LT(s.z_star, 6.3);
  EXPECT_GT(s.phi, 0.62);  // near random close packing
  EXPECT_LT(s.phi, 0.66);
}

TEST(Procedures, DilationOpensEveryContactAndMixingKeepsTheVolume) {
  Simulation sim = state_a();
  const double v0 = sim.cell().volume();
  MixingParams mp;
  mp.max_steps = 20000;
  const MixingOutcome m = dilate_and_mix(sim, mp);
  EXPECT_EQ(m.contacts_after_dilation, 0);
  EXPECT_NEAR(sim.cell().volume(), v0 * std::pow(1.005, 3),
              1e-12 * v0);  // constant volume after the dilation
  EXPECT_GT(m.msd, 0.0);
  EXPECT_EQ(sim.law().friction, 0.0);
  EXPECT_EQ(sim.law().damping_ratio, 0.0);
  // Elastic frictionless collisions and no damping: the total energy is kept
  // but for the integration error of the time step. Measured here (200 grains,
  // 20 000 steps): a relative change of +1.1e-4 with the default dt_factor
  // 0.15, +2.4e-3 with 0.3 (at 1000 grains over 40 000 steps: -1.1e-4 and
  // +7.5e-3); the bound 1e-3 tells the two apart.
  ASSERT_GT(m.energy_start, 0.0);
  EXPECT_NEAR(m.energy_end / m.energy_start, 1.0, 1e-3);
}

TEST(Procedures, VibratedAssemblyIsDenseButPoorlyCoordinated) {
  // The paper's finding for C against A, which holds already at N = 200:
  // nearly the same Phi (within 0.02) and a much lower z* (by more than 0.7).
  // It is a finding about amorphous packings, and 200 identical spheres mixed
  // at Phi = 0.62 (above the hard-sphere freezing point) may start to
  // crystallise: seed 3 did, with the force pass of December 2026 (Phi = 0.683
  // and a shear stress of 0.35 P the diagonal control leaves alone). So the C
  // sample is seed 4, and the test checks that it stayed amorphous: shear
  // stresses below 0.2 P (4000-grain samples carry 1-2 % of P, which at 200
  // grains scales to about sqrt(20) times more, 8 % for this seed; the
  // crystallised one had 35 %).
  PreparationOutcome out;
  const Simulation c = prepared(Protocol::C, &out, 4);
  const Mat3& sigma = c.stress();
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) EXPECT_LT(std::abs(sigma(a, b)), 0.2 * sigma.trace() / 3.0);
  ASSERT_TRUE(out.mixing.has_value());
  EXPECT_EQ(out.mixing->contacts_after_dilation, 0);
  const PackingStats sc = packing_stats(c), sa = packing_stats(state_a());
  EXPECT_NEAR(sc.phi, sa.phi, 0.02);
  EXPECT_LT(sc.z_star, sa.z_star - 0.7);
  EXPECT_DOUBLE_EQ(c.law().friction, 0.3);
}

TEST(Procedures, PressureCycleReturnsToItsStartingPressure) {
  Simulation sim = state_a();
  sim.set_friction(0.3, true);
  const Config cfg = small_config();
  const auto points = path_points({1e4, 1e5, 1e6}, true);
  ASSERT_EQ(points.size(), 5U);
  std::vector<PathResult> results;
  Vec3 lengths = cell_lengths(sim.cell());
  const bool ok = follow_pressure_path(
      sim, Loading::Isotropic, 2, points, 0, lengths,
      [&](double p) { return step_settings(cfg, 0.5 * cfg.material.diameter, p); },
      [&](const Simulation&, const PathResult& r) {
        results.push_back(r);
        return true;
      });
  ASSERT_TRUE(ok);
  ASSERT_EQ(results.size(), 5U);
  for (const auto& r : results) {
    EXPECT_TRUE(r.outcome.equilibrium);
    EXPECT_NEAR(r.stats.pressure, r.point.pressure, 2e-4 * r.point.pressure);
  }
  EXPECT_TRUE(results.back().point.unloading);
  EXPECT_NEAR(results.back().stats.pressure, 1e4, 2e-4 * 1e4);
  // Denser under pressure, and the cycle is not perfectly reversible but close.
  EXPECT_GT(results[2].stats.phi, results[0].stats.phi);
  EXPECT_NEAR(results[4].stats.phi, results[0].stats.phi, 2e-3);
}

}  // namespace packwave_test_procedures
