// The enthalpy minimiser of the frictionless end game (protocols/enthalpy_minimiser.hpp):
// against the analytic equilibrium of a face-centred cubic lattice at pressure P, and
// on random packings against the all-pairs forces and the dynamical end game.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/packing_stats.hpp"
#include "core/rng.hpp"
#include "dynamics/contact_view.hpp"
#include "dynamics/reference_forces.hpp"
#include "protocols/enthalpy_minimiser.hpp"
#include "protocols/preparation.hpp"
#include "session/setup.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_minimiser {
using namespace packwave;

namespace {

/// The overlap h of the FCC lattice at isotropic pressure P: each grain has 12
/// contacts along (+-1, +-1, 0)/sqrt 2 and permutations, 6 per grain, so
/// sigma_aa = (1/V) sum F d n_a^2 = 2 N F d / V with V / N = d^3 / sqrt 2:
/// P = 2 sqrt(2) F_N^e(h) / d^2, d = a - h. Solved by bisection on h.
double fcc_overlap(const HertzMindlinParams& law, double a, double p) {
  double lo = 0.0, hi = 0.01 * a;
  for (int k = 0; k < 200; ++k) {
    const double h = 0.5 * (lo + hi);
    const double d = a - h;
    (2.0 * std::sqrt(2.0) * law.normal_force(0.25 * a, h) / (d * d) < p ? lo : hi) = h;
  }
  return 0.5 * (lo + hi);
}

class EachMethod : public ::testing::TestWithParam<MinimiserMethod> {};

TEST_P(EachMethod, FindsTheAnalyticEquilibriumOfTheFccLattice) {
  const Material m = test::glass();
  const HertzMindlinParams law = test::law_of(m, 0.0, 0.98);
  const double p = 1e5;
  const double h_star = fcc_overlap(law, m.diameter, p);
  const int cells = 3;
  // Start at 1.6 times the overlap of P, the cell stretched unevenly and every
  // grain displaced at random by up to 0.3 h*: wrong in volume, shape and
  // positions. dt: the dynamics' step of this stiffness (time_step.hpp's rule).
  const double dt = 0.15 * std::sqrt(m.sphere_mass(0.5 * m.diameter) /
                                     law.normal_stiffness(0.25 * m.diameter, 5.0 * h_star));
  Simulation sim = test::fcc_lattice(m, law, cells, 1.6 * h_star, dt);
  Mat3 stretch = Mat3::Identity();
  stretch(0, 0) = 1.0 + 0.2 * h_star / m.diameter;
  stretch(1, 1) = 1.0 - 0.1 * h_star / m.diameter;
  sim.set_cell_matrix(stretch * sim.cell().matrix());
  Grains& g = sim.mutable_grains();
  const Mat3 hinv = sim.cell().inverse();
  for (Index k = 0; k < g.size(); ++k) {
    const auto u = [&](int c) { return random_uniform(11, RngStream::Test, 3 * k + c, 0) - 0.5; };
    const Vec3 d(u(0), u(1), u(2));
    g.reduced[k] += hinv * (0.6 * h_star * d);
  }
  sim.evaluate_forces();
  const EquilibriumTolerances tol;
  MinimiserParams params;
  params.method = GetParam();
  const MinimiserOutcome out = minimise_enthalpy(sim, p, tol, params);
  ASSERT_TRUE(out.converged()) << out.message;
  EXPECT_LT(out.residuals.force, params.margin * tol.force);
  EXPECT_LT(out.residuals.stress, params.margin * tol.stress);
  EXPECT_LT(out.enthalpy_end, out.enthalpy_start);
  // The lattice comes back: each edge 3 sqrt(2) (a - h*). A stress error
  // delta P moves h by (2/3) h delta P / P (F ~ h^(3/2)), the edge by that over
  // a: with delta P / P < 5e-5, under 1e-7 of the edge; 1e-6 allows for the
  // grains' residual displacements (|F| < 5e-5 a^2 P over a contact stiffness).
  const double edge = cells * std::sqrt(2.0) * (m.diameter - h_star);
  for (int ax = 0; ax < 3; ++ax) EXPECT_NEAR(sim.cell().matrix()(ax, ax), edge, 1e-6 * edge) << ax;
  // Every contact at h*, within the same (2/3) delta P / P, plus the residual
  // displacements: 1e-3 of h*.
  Index contacts = 0;
  for (const ContactView& c : touching_contacts(sim)) {
    EXPECT_NEAR(c.overlap, h_star, 1e-3 * h_star);
    ++contacts;
  }
  EXPECT_EQ(contacts, 6 * sim.grains().size());
  // And its enthalpy is the lattice's: 6 N (2/5) F h* + P V. At a minimum H is
  // stationary, so the residual error enters at second order: 1e-9 of P V.
  const double n = static_cast<double>(sim.grains().size());
  const double h_lattice = 6.0 * n * law.normal_energy(0.25 * m.diameter, h_star) + p * edge * edge * edge;
  EXPECT_NEAR(out.enthalpy_end, h_lattice, 1e-9 * p * sim.cell().volume());
  // At rest, and the forces are those of an independent computation.
  EXPECT_EQ(sim.kinetic_energy(), 0.0);
  const ReferenceForces ref = reference_forces(sim, false);
  for (Index k = 0; k < sim.grains().size(); ++k)
    EXPECT_LT(ref.force[k].norm(), params.margin * tol.force * m.diameter * m.diameter * p * (1 + 1e-6));
}

INSTANTIATE_TEST_SUITE_P(EnthalpyMinimiser, EachMethod,
                         ::testing::Values(MinimiserMethod::Lbfgs, MinimiserMethod::Fire),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(EnthalpyMinimiser, RefusesAFrictionalLaw) {
  const Material m = test::glass();
  Simulation sim = test::fcc_lattice(m, test::law_of(m, 0.3, 0.98), 2, 1e-6, 1e-9);
  EXPECT_THROW((void)minimise_enthalpy(sim, 1e4, EquilibriumTolerances{}, MinimiserParams{}),
               std::invalid_argument);
}

/// Procedure A at 300 grains with one end game or the other.
struct Prepared {
  Simulation sim;
  PreparationOutcome out;
};
Prepared prepare_a(EndGame end_game, std::uint64_t seed) {
  Config cfg;
  cfg.preparation.grains = 300;
  cfg.preparation.seed = static_cast<std::int64_t>(seed);
  cfg.preparation.end_game = end_game;
  const PreparationPlan plan = preparation_plan(cfg, Protocol::A);
  Simulation sim = make_gas_simulation(cfg, assembly_friction(plan));
  PreparationOutcome out = prepare_packing(sim, plan);
  return {std::move(sim), std::move(out)};
}

TEST(EnthalpyMinimiser, EndsProcedureAInTheStrictEquilibrium) {
  const Prepared min = prepare_a(EndGame::Minimise, 4);
  ASSERT_TRUE(min.out.equilibrium) << min.out.failed_stage;
  ASSERT_TRUE(min.out.minimiser.has_value());
  EXPECT_TRUE(min.out.minimiser->converged()) << min.out.minimiser->message;
  // Stages: the dynamics up to the jam, the minimiser at the preload (10 P0 by
  // default), its unloading to P0, the settling from rest.
  ASSERT_TRUE(min.out.preload.has_value());
  EXPECT_TRUE(min.out.preload->converged()) << min.out.preload->message;
  EXPECT_EQ(min.out.preload_pressure, MinimiserParams{}.preload * Config{}.preparation.pressure);
  ASSERT_EQ(min.out.stages.size(), 4u);
  EXPECT_EQ(min.out.stages[1].stage, "minimisation");
  EXPECT_EQ(min.out.stages[2].stage, "unloading");
  EXPECT_EQ(min.out.stages[3].stage, "settling");
  long evaluations = 0;
  for (const StageCost& c : min.out.stages) evaluations += c.evaluations;
  EXPECT_EQ(min.out.force_evaluations, evaluations);
  EXPECT_EQ(min.out.force_evaluations,
            min.out.steps + min.out.preload->evaluations + min.out.minimiser->evaluations);
  // The criterion, checked here from the state, and the all-pairs forces.
  const Config cfg;
  const double p = cfg.preparation.pressure, a = cfg.material.diameter;
  EXPECT_TRUE(equilibrium_residuals(min.sim, p).satisfied(cfg.equilibrium));
  const ReferenceForces ref = reference_forces(min.sim, false);
  for (Index k = 0; k < min.sim.grains().size(); ++k)
    EXPECT_LT(ref.force[k].norm(), (1.0 + 1e-2) * cfg.equilibrium.force * a * a * p) << k;

  // The same gas by the dynamical end game: the same kind of state. At 300
  // grains the samples of A scatter by about 0.003 in Phi and 0.05 in z*
  // (docs/physics.md, section 5, "end game"), so these bounds are a few
  // standard deviations of one sample, not of a mean.
  const Prepared dyn = prepare_a(EndGame::Dynamics, 4);
  ASSERT_TRUE(dyn.out.equilibrium);
  EXPECT_FALSE(dyn.out.minimiser.has_value());
  const PackingStats s_min = packing_stats(min.sim), s_dyn = packing_stats(dyn.sim);
  EXPECT_NEAR(s_min.phi, s_dyn.phi, 0.01);
  EXPECT_NEAR(s_min.z_star, s_dyn.z_star, 0.2);
  EXPECT_EQ(dyn.out.force_evaluations, dyn.out.steps);
}

}  // namespace

}  // namespace packwave_test_minimiser
