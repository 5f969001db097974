// Stress control of the cell: a frictional granular gas compressed to 10 kPa
// reaches the static equilibrium of MODEL.md section 4, the strain rate never
// exceeds the inertia-number cap, and the equilibrium holds when checked
// independently with the all-pairs reference forces.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/packing_stats.hpp"
#include "config/setup.hpp"
#include "dynamics/equilibrium.hpp"
#include "protocols/compression.hpp"

using namespace packwave;

TEST(StressControl, CompressionReachesEquilibriumAtTheTargetPressure) {
  Config cfg;
  cfg.preparation.grains = 150;
  cfg.preparation.seed = 2;
  Simulation sim = make_gas_simulation(cfg, 0.3);
  const double p = cfg.preparation.pressure;
  const double cap = cfg.material.strain_rate_for_inertia(cfg.cell.max_inertia_number, p);
  double worst_rate = 0.0;
  const CompressionOutcome out = compress_to_equilibrium(sim, compression_for(cfg, p),
                                                         [&](const Simulation& s, const EquilibriumResiduals&) {
                                                           worst_rate = std::max(worst_rate, s.velocity_gradient().cwiseAbs().maxCoeff());
                                                           return true;
                                                         });
  ASSERT_TRUE(out.equilibrium) << "force " << out.residuals.force << " kinetic " << out.residuals.kinetic;
  EXPECT_LE(worst_rate, cap * (1 + 1e-12));
  EXPECT_GT(worst_rate, 0.5 * cap);  // the gas phase is compressed at the cap
  // Each diagonal stress within 1e-4 P of the target.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sim.stress()(a, a), p, 1e-4 * p);
  // Independent check: forces recomputed by the all-pairs path.
  const ReferenceForces ref = reference_forces(sim);
  const double a = cfg.material.diameter;
  for (const auto& f : ref.force) EXPECT_LT(f.norm(), cfg.equilibrium.force * a * a * p);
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
  CellControl c = CellControl::isotropic_pressure(1e4);
  c.mode[2] = AxisControl::Strain;
  sim.set_control(c);
  sim.run(300000);
  EXPECT_EQ(sim.cell().matrix()(2, 2), lz);
  EXPECT_LT(sim.cell().matrix()(0, 0), 0.95 * lz);  // x was compressed
  // Not run to full equilibrium: within 2 % of the target.
  EXPECT_NEAR(sim.stress()(0, 0), 1e4, 0.02e4);
  EXPECT_NEAR(sim.stress()(1, 1), 1e4, 0.02e4);
}
