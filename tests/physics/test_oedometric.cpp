// The oedometric path (protocols/pressure_path.hpp): the lateral cell lengths
// never change, the axial stress reaches its target, and on an FCC lattice
// along [100] the oedometric stiffness d sigma_zz / d eps_zz is the C33 of the
// moduli solve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/packing_stats.hpp"
#include "elasticity/stiffness.hpp"
#include "protocols/pressure_path.hpp"
#include "session/setup.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_oedometric {
using namespace packwave;

namespace {

/// Compress `sim` oedometrically along z to sigma_zz = target [Pa].
CompressionOutcome oedometric_step(Simulation& sim, double target) {
  const Config cfg;
  const StepSettings st = step_settings(cfg, 0.5 * cfg.material.diameter, target);
  sim.set_time_step(st.time_step);
  sim.set_free_grain_damping(st.free_grain_damping);
  sim.set_global_damping(st.global_damping);
  CompressionParams cp = st.compression;
  cp.drive = loading_drive(Loading::Oedometric, 2, target);
  return compress_to_equilibrium(sim, cp);
}

}  // namespace

TEST(Oedometric, LateralLengthsStayExactlyAndTheAxialStressIsOnTarget) {
  // A 200-grain frictional assembly (procedure D) loaded from 10 kPa to 100 kPa
  // and back: the lateral columns of H are those of the start, bit for bit
  // (strain control at rate 0), and sigma_zz is within the equilibrium
  // tolerance 1e-4 of its target at every step.
  Simulation sim = test::prepared_sample(Protocol::D, 200, 5);
  const Mat3 h0 = sim.cell().matrix();
  for (double target : {3e4, 1e5, 3e4, 1e4}) {
    const CompressionOutcome out = oedometric_step(sim, target);
    ASSERT_TRUE(out.equilibrium) << target;
    EXPECT_EQ(sim.cell().matrix().col(0), h0.col(0));
    EXPECT_EQ(sim.cell().matrix().col(1), h0.col(1));
    EXPECT_NEAR(sim.stress()(2, 2), target, 1e-4 * target);
  }
  // Under the axial load the lateral stresses are lower than the axial one (K0 < 1).
  ASSERT_TRUE(oedometric_step(sim, 1e5).equilibrium);
  const double k0 = 0.5 * (sim.stress()(0, 0) + sim.stress()(1, 1)) / sim.stress()(2, 2);
  EXPECT_GT(k0, 0.2);
  EXPECT_LT(k0, 0.99);
}

TEST(Oedometric, LatticeStiffnessIsC33) {
  // An FCC lattice is a Bravais lattice: it deforms affinely, so the static
  // oedometric slope along [100] is the C33 of the stiffness matrix, up to the
  // pre-stress terms of the Cauchy stress (relative order P / C ~ 4e-4 here)
  // and the equilibrium tolerance of the two steps (each stress within 1e-4
  // of its target, over a change of 0.1 of it: 2e-3 of the slope at most).
  // Central difference of +-5 % of the stress: the Hertz non-linearity cancels
  // to second order (the third-order term is ~ (0.05 / 1.5)^2 / 6 ~ 2e-4).
  // Measured: 1.8e-3 (printed). Bound: 1 %.
  const Material m = test::glass();
  const Simulation start = test::fcc_lattice(m, test::law_of(m, 0.3, 0.98), 3, 1e-3 * m.diameter, 1e-9);
  const double p0 = start.stress()(2, 2);
  const double lz = start.cell().matrix()(2, 2);
  double sigma[2], strain[2];
  for (int side = 0; side < 2; ++side) {
    Simulation sim = start;
    const double target = p0 * (side == 0 ? 1.05 : 0.95);
    ASSERT_TRUE(oedometric_step(sim, target).equilibrium);
    sigma[side] = sim.stress()(2, 2);
    strain[side] = (lz - sim.cell().matrix()(2, 2)) / lz;  // compression positive
  }
  StiffnessOptions opt;
  const Moduli mod = compute_moduli(start, opt);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  const double slope = (sigma[0] - sigma[1]) / (strain[0] - strain[1]);
  std::printf("oedometric slope %.6g Pa, C33 %.6g Pa (relative difference %.2e)\n", slope,
              mod.stiffness(2, 2), slope / mod.stiffness(2, 2) - 1.0);
  EXPECT_NEAR(slope, mod.stiffness(2, 2), 1e-2 * mod.stiffness(2, 2));
}

namespace {

/// The FCC lattice with friction `mu`, loaded oedometrically to 1.1 of its
/// stress and back; the relative change of its axial length over the cycle,
/// in units of the cycle's strain amplitude, and the stress error.
struct CycleReturn {
  double length_error = 0.0;  ///< |l_end - l_start| / (l_start * amplitude)
  double bound = 0.0;         ///< 2e-4 sigma / C33 in units of the amplitude
  double stress_error = 0.0;  ///< |sigma_end - sigma_start| / sigma [-]
};

CycleReturn oedometric_cycle(double mu) {
  const Material m = test::glass();
  Simulation sim = test::fcc_lattice(m, test::law_of(m, mu, 0.98), 3, 1e-3 * m.diameter, 1e-9);
  const double p0 = sim.stress()(2, 2);
  const Mat3 h0 = sim.cell().matrix();
  const Moduli mod = compute_moduli(sim, StiffnessOptions{});
  EXPECT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  EXPECT_TRUE(oedometric_step(sim, p0).equilibrium);  // the start, at the tolerance of the path
  const double lz0 = sim.cell().matrix()(2, 2);
  const double sigma0 = sim.stress()(2, 2);
  double top = lz0;
  for (double target : {1.1 * p0, p0}) {
    EXPECT_TRUE(oedometric_step(sim, target).equilibrium) << target;
    EXPECT_EQ(packing_stats(sim).sliding_fraction, 0.0) << target;
    if (target > p0) top = sim.cell().matrix()(2, 2);
  }
  EXPECT_EQ(sim.cell().matrix().col(0), h0.col(0));
  EXPECT_EQ(sim.cell().matrix().col(1), h0.col(1));
  const double amplitude = (lz0 - top) / lz0;
  return {std::abs(sim.cell().matrix()(2, 2) - lz0) / lz0 / amplitude,
          2e-4 * p0 / mod.stiffness(2, 2) / amplitude, std::abs(sim.stress()(2, 2) - sigma0) / p0};
}

}  // namespace

TEST(Oedometric, UnloadingReloadingCycleReturnsWhereNoContactSlid) {
  // No contact reaches the Coulomb bound on this cycle (the tangential
  // increments stay below 0.1 F_N against mu = 0.3), so the sample returns to
  // its starting cell. Both ends are within the equilibrium tolerance (1e-4 of
  // the stress) of the same target, so their strains differ by at most
  // 2e-4 sigma / C33 (0.11 % of the cycle's amplitude here; measured 0.035 %) when the law is
  // path-independent: the frictionless lattice (normal Hertz forces only).
  const CycleReturn normal = oedometric_cycle(0.0);
  std::printf("mu = 0: returned within %.3g of the amplitude (bound %.3g)\n", normal.length_error,
              normal.bound);
  EXPECT_LT(normal.length_error, normal.bound);
  EXPECT_LT(normal.stress_error, 2e-4);
  // With friction, the incremental tangential law (dF_T = K_T(F_N) dU_T, its
  // stiffness following F_N, docs/physics.md section 2) is not exactly
  // path-independent even without sliding (Elata & Berryman 1996): the cycle
  // returns to the stress, and to the length within a small hysteresis,
  // measured 0.41 % of the amplitude; bound 2 %.
  const CycleReturn frictional = oedometric_cycle(0.3);
  std::printf("mu = 0.3: returned within %.3g of the amplitude\n", frictional.length_error);
  EXPECT_LT(frictional.length_error, 2e-2);
  EXPECT_LT(frictional.stress_error, 2e-4);
}

}  // namespace packwave_test_oedometric
