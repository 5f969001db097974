// Stress control of the cell: a frictional granular gas compressed to 10 kPa
// reaches the static equilibrium of docs/physics.md, section 4, the strain rate never
// exceeds the inertia-number cap, and the equilibrium holds when checked
// independently with the all-pairs reference forces; the shape changes of the
// cell relax with their own damping.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/packing_stats.hpp"
#include "dynamics/equilibrium.hpp"
#include "dynamics/reference_forces.hpp"
#include "protocols/compression.hpp"
#include "session/setup.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_stress_control {
using namespace packwave;

TEST(StressControl, CompressionReachesEquilibriumAtTheTargetPressure) {
  Config cfg;
  cfg.preparation.grains = 150;
  cfg.preparation.seed = 2;
  Simulation sim = make_gas_simulation(cfg, 0.3);
  const double p = cfg.preparation.pressure;
  const double cap = cfg.material.strain_rate_for_inertia(cfg.cell.law.max_inertia_number, p);
  double worst_rate = 0.0;
  const CompressionOutcome out = compress_to_equilibrium(
      sim, compression_for(cfg, p), [&](const Simulation& s, const EquilibriumResiduals&) {
        worst_rate = std::max(worst_rate, s.velocity_gradient().cwiseAbs().maxCoeff());
        return true;
      });
  ASSERT_TRUE(out.equilibrium) << "force " << out.residuals.force << " kinetic " << out.residuals.kinetic;
  EXPECT_LE(worst_rate, cap * (1 + 1e-12));
  EXPECT_GT(worst_rate, 0.5 * cap);  // the gas phase is compressed at the cap
  // Each diagonal stress within 1e-4 P of the target.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sim.stress()(a, a), p, 1e-4 * p);
  // Independent check: forces recomputed by the all-pairs path at this state
  // (dt = 0: the tangential forces of the last pass; 1e-2 of the tolerance for
  // the damping taken with full-step velocities, as in test_procedures.cpp).
  const ReferenceForces ref = reference_forces(sim, false);
  const double a = cfg.material.diameter;
  for (const auto& f : ref.force) EXPECT_LT(f.norm(), (1.0 + 1e-2) * cfg.equilibrium.force * a * a * p);
  EXPECT_NEAR(ref.stress.trace() / 3, p, 2e-4 * p);
  const PackingStats s = packing_stats(sim);
  EXPECT_GT(s.phi, 0.5);
  EXPECT_GT(s.z_star, 4.0);
}

TEST(StressControl, MixedControlHoldsTheStrainAxis) {
  // x and y under stress control, z at a fixed strain rate of zero: the z cell
  // vector never changes while x and y reach their target.
  Config cfg;
  cfg.preparation.grains = 80;
  Simulation sim = make_gas_simulation(cfg, 0.3);
  const double lz = sim.cell().matrix()(2, 2);
  CellControl c{CellDrive::isotropic_pressure(1e4), {}};
  c.drive.mode[2] = AxisControl::Strain;
  sim.set_control(c);
  sim.run(300000);
  EXPECT_EQ(sim.cell().matrix()(2, 2), lz);
  EXPECT_LT(sim.cell().matrix()(0, 0), 0.95 * lz);  // x was compressed
  // Not run to full equilibrium: within 2 % of the target.
  EXPECT_NEAR(sim.stress()(0, 0), 1e4, 0.02e4);
  EXPECT_NEAR(sim.stress()(1, 1), 1e4, 0.02e4);
}

TEST(StressControl, ShapeChangesHaveTheirOwnDamping) {
  // The law of cell_control.hpp with a constant push: grains without contact
  // and at rest carry no stress, so with tensile targets T_a each stress axis
  // is pushed by g_a = -T_a / M_a and damped at full strength (sigma/target
  // clipped to [0, 1] is 1 for a negative target). Its steady rates are then,
  // exactly, mean(g) / gamma for the mean over the axes and
  // (g_a - mean(g)) / gamma_dev for each axis's departure from it, with
  // gamma = 2 damping_ratio sqrt(B_est / M_a) and gamma_dev the same with
  // deviatoric_damping_ratio. Only the cell's slow expansion (0.1 % in volume,
  // checked below) and the axes' slightly unequal lengths (M_a ~ l_a^2 / V)
  // move these steady rates; measured: by 3e-5 of the mean rate and 5e-4 of the
  // largest departure, hence the tolerance of 2e-3 of each.
  Config cfg;
  cfg.preparation.grains = 80;
  const double p = 1e4;
  for (double deviatoric : {1.0, 0.1}) {
    Simulation sim = make_gas_simulation(cfg, 0.3);
    CellControl c{CellDrive::isotropic_pressure(p), {}};
    c.law.max_inertia_number = 1.0;
    c.drive.target_stress = Vec3(-0.101 * p, -0.1 * p, -0.099 * p);
    c.law.reference_pressure = p;
    c.law.deviatoric_damping_ratio = deviatoric;
    sim.set_control(c);
    double mass = 0.0;
    for (double m : sim.grains().mass) mass += m;
    const double dt = sim.integration().time_step;
    auto cell_mass = [&](int a) {
      const double len = sim.cell().matrix().col(a).norm();
      return c.law.mass_factor * mass / sim.cell().volume() * len * len;
    };
    const double b_est = expected_bulk_modulus(cfg.material, p);
    const double gamma_dev = 2.0 * deviatoric * std::sqrt(b_est / cell_mass(0));
    const double volume0 = sim.cell().volume();
    sim.run(static_cast<long>(15.0 / (gamma_dev * dt)));  // 15 relaxation times of the slower part
    ASSERT_EQ(sim.stress().norm(), 0.0);                  // no contact was made
    EXPECT_LT(std::abs(sim.cell().volume() / volume0 - 1.0), 3e-3);
    Vec3 g;
    Vec3 rate;
    for (int a = 0; a < 3; ++a) {
      g[a] = -c.drive.target_stress[a] / cell_mass(a);
      rate[a] = sim.velocity_gradient()(a, a);
    }
    const double mean_g = g.mean();
    const double gamma = 2.0 * c.law.damping_ratio * std::sqrt(b_est / cell_mass(0));
    EXPECT_NEAR(rate.mean(), mean_g / gamma, 2e-3 * mean_g / gamma) << "deviatoric ratio " << deviatoric;
    const double gamma_dev_now = 2.0 * deviatoric * std::sqrt(b_est / cell_mass(0));
    const double scale = std::abs(g[0] - mean_g) / gamma_dev_now;  // the largest departure
    for (int a = 0; a < 3; ++a) {
      const double expected = (g[a] - mean_g) / (2.0 * deviatoric * std::sqrt(b_est / cell_mass(a)));
      EXPECT_NEAR(rate[a] - rate.mean(), expected, 2e-3 * scale) << "axis " << a;
    }
  }
}

}  // namespace packwave_test_stress_control
