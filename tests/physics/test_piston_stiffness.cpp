// The piston's stiffness of a walled sample (elasticity/piston_stiffness.hpp)
// against closed forms: a chain of spheres between a floor and a piston is
// its contacts in series; an FCC crystal between them, its (100) faces on
// the walls and periodic across, is its layers in series (no grain relaxes
// under the piston's push: every grain's environment is symmetric across),
// each layer's grain tied to the next by 4 contacts at 45 degrees,
// K_layer = 4 [(K_N + K_T) / 2 - F_N / (2 r)] (the geometric term's share
// along z of -(F_N / r)(I - n n^T)), and the crystal's interior is the
// periodic crystal's C_zzzz = K_layer / a (elasticity/stiffness.hpp); a wet
// grain held to the piston by a liquid bridge is its contact and the
// bridge's dF/ds in series.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "elasticity/piston_stiffness.hpp"
#include "support/packings.hpp"
#include "support/walled.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_piston_stiffness {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

StiffnessOptions with_geometric(bool geometric) {
  StiffnessOptions o;
  o.geometric = geometric;
  return o;
}

/// K_layer of the header.
double layer_stiffness(const test::FccColumn& c, bool geometric) {
  const double d = c.lattice / std::sqrt(2.0);
  return 2.0 * (c.k_normal + c.k_tangential) - (geometric ? 2.0 * c.pair_force / d : 0.0);
}

}  // namespace

TEST(PistonStiffness, ChainIsItsContactsInSeries) {
  // The chain's lateral mechanisms (rolling, and buckling with the geometric
  // term) are decoupled from z by symmetry: they are regularised (said in
  // the message) and K_zz is the springs in series to within what the
  // shift (1e-10 of the mean diagonal on every unknown) moves a chain of n
  // springs, of order n^2 1e-10: 1e-7 (measured 2.4e-8 at n = 20).
  const int n = 20;
  const test::Chain c = test::chain(kGlass, n, 0.05, 0.3);
  const PistonStiffness s = compute_piston_stiffness(c.sim);
  // A chain under load buckles: the geometric term of its compressive
  // forces (-F_N / d across each contact) makes its lateral mechanisms
  // unstable, so its matrix is computed without it (status no-geometric);
  // K_zz does not see the term, being decoupled from the lateral modes.
  ASSERT_EQ(s.status, ModuliStatus::NoGeometric) << s.message;
  EXPECT_TRUE(s.geometric_dropped);
  const double series = 1.0 / (2.0 / c.k_wall + (n - 1) / c.k_pair);
  EXPECT_NEAR(s.stiffness(2, 2) / series, 1.0, 1e-7);
  EXPECT_TRUE(s.regularized);
  EXPECT_NEAR(s.modulus, s.sample.height / s.sample.area * s.stiffness(2, 2), 1e-9 * s.modulus);
  EXPECT_NEAR(s.v_p, std::sqrt(s.modulus / s.sample.density), 1e-9 * s.v_p);
  EXPECT_EQ(s.grains, n);
  EXPECT_EQ(s.contacts, n - 1);
  EXPECT_EQ(s.wall_contacts, 2);
  EXPECT_EQ(s.piston_contacts, 1);
  // Affinely every contact strains as the column: K_aff = sum_c K_c (l_z / H)^2.
  const double lever = 0.5 * (s.sample.height - (n - 1) * c.spacing);
  const double h = s.sample.height;
  const double affine =
      ((n - 1) * c.k_pair * c.spacing * c.spacing + 2.0 * c.k_wall * lever * lever) / (h * h);
  EXPECT_NEAR(s.affine_stiffness(2, 2) / affine, 1.0, 1e-9);
  EXPECT_GT(s.affine_stiffness(2, 2), s.stiffness(2, 2));
}

TEST(PistonStiffness, ChainWithoutTangentialStiffnessHasNoNetwork) {
  // Without K_T a grain needs 4 contacts (the rattler rule): none is held,
  // and the result says so instead of a modulus.
  const test::Chain c = test::chain(kGlass, 10, 0.05, 0.3);
  StiffnessOptions o;
  o.tangential = false;
  const PistonStiffness s = compute_piston_stiffness(c.sim, o);
  EXPECT_EQ(s.status, ModuliStatus::NoNetwork);
  EXPECT_NE(s.message.find("piston"), std::string::npos) << s.message;
  EXPECT_EQ(s.modulus, 0.0);
}

TEST(PistonStiffness, FccColumnIsItsLayersInSeries) {
  // 12 layers of 8 grains at h = 1e-3 d: K_zz per grain column is 2 wall
  // contacts and 11 layer ties in series, to rounding (1e-9: a sparse
  // Cholesky of a well-conditioned system), with and without the geometric
  // term; across, x and y alike and not coupled to z.
  const test::FccColumn c = test::fcc_column(kGlass, 12, 2, 1e-3 * kGlass.diameter, 0.3);
  for (const bool geometric : {false, true}) {
    const PistonStiffness s = compute_piston_stiffness(c.sim, with_geometric(geometric));
    ASSERT_EQ(s.status, ModuliStatus::Ok) << s.message;
    EXPECT_FALSE(s.regularized) << s.message;
    const double column = 1.0 / (2.0 / c.k_wall + (c.layers - 1) / layer_stiffness(c, geometric));
    EXPECT_NEAR(s.stiffness(2, 2) / (c.per_layer * column), 1.0, 1e-9) << "geometric " << geometric;
    EXPECT_NEAR(s.stiffness(0, 0) / s.stiffness(1, 1), 1.0, 1e-9);
    EXPECT_LT(std::abs(s.stiffness(0, 2)), 1e-9 * s.stiffness(2, 2));
    EXPECT_EQ(s.grains, c.layers * c.per_layer);
    EXPECT_EQ(s.wall_contacts, 2 * c.per_layer);
  }
}

TEST(PistonStiffness, FccInteriorIsThePeriodicCrystal) {
  // The periodic crystal at the same overlap (stiffness.hpp, condensed by its
  // own path) has C_zzzz = K_layer / a: the walled matrix's layer tie is the
  // periodic matrix's, geometric term included, to rounding.
  const double h = 1e-3 * kGlass.diameter;
  const test::FccColumn c = test::fcc_column(kGlass, 4, 2, h, 0.3);
  const HertzMindlinParams law = test::law_of(kGlass, 0.3, 0.0);
  Simulation crystal = test::fcc_lattice(kGlass, law, 2, h, 1e-9);
  crystal.compute_forces();
  const Moduli m = compute_moduli(crystal);
  ASSERT_EQ(m.status, ModuliStatus::Ok) << m.message;
  EXPECT_NEAR(m.stiffness(2, 2) / (layer_stiffness(c, true) / c.lattice), 1.0, 1e-9);
}

TEST(PistonStiffness, WetGrainHeldToThePistonByABridgeIsItsSpringsInSeries) {
  // One wet grain between the floor and the piston (a chain of one), its
  // bridges to both formed in contact (each with half the grain's liquid).
  // Touching both, the bridges only lower the contacts' pre-stress, which a
  // plane's block does not see: K_zz is the dry chain's to rounding. With the
  // piston lifted to a gap s inside the rupture distance, the piston holds
  // the grain by its bridge alone: K_zz = 1 / (1 / K_floor + 1 / F'(s)), F'
  // the derivative of Willett's pull with the Derjaguin radius 2 R, written
  // here from the closed form and differentiated by a central difference
  // (relative step 1e-5: truncation ~1e-10, rounding ~1e-11 of F'). The
  // rolling mode on the floor is regularised (1e-10 of the mean diagonal,
  // as in the chain above): tolerance 1e-7.
  test::Chain c = test::chain(kGlass, 1, 0.05, 0.3);
  const PistonStiffness dry = compute_piston_stiffness(c.sim);
  CapillaryParams wet;
  wet.liquid_content = 0.005;
  wet.bridge.surface_tension = 0.032;
  c.sim.set_capillary(wet);
  c.sim.compute_forces();
  ASSERT_EQ(c.sim.bridges().wall_bridges, 2);
  const PistonStiffness touching = compute_piston_stiffness(c.sim);
  EXPECT_NEAR(touching.stiffness(2, 2) / dry.stiffness(2, 2), 1.0, 1e-12);
  EXPECT_EQ(touching.wall_contacts, 2);

  const double r = 0.5 * kGlass.diameter;
  const double volume = 0.5 * 0.005 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double rupture = std::cbrt(volume);
  const double gap = 0.2 * rupture;
  const int piston = c.sim.walls().find("piston");
  const double top = (c.sim.cell().matrix() * c.sim.grains().reduced[0]).z() + r;
  c.sim.mutable_walls().walls[static_cast<size_t>(piston)].position = top + gap;
  c.sim.compute_forces();
  ASSERT_EQ(c.sim.bridges().wall_bridges, 2);  // still held: inside the rupture distance
  auto pull = [&](double s) {
    const double r_d = 2.0 * r;
    const double s_plus = 0.5 * s * std::sqrt(r_d / volume);
    return 2.0 * std::numbers::pi * r_d * 0.032 / (1.0 + 2.1 * s_plus + 10.0 * s_plus * s_plus);
  };
  const double ds = 1e-5 * gap;
  const double slope = (pull(gap + ds) - pull(gap - ds)) / (2.0 * ds);  // dF/ds < 0
  ASSERT_LT(slope, 0.0);
  const PistonStiffness apart = compute_piston_stiffness(c.sim);
  EXPECT_EQ(apart.piston_contacts, 1) << apart.message;
  const double series = 1.0 / (1.0 / c.k_wall + 1.0 / slope);
  EXPECT_NEAR(apart.stiffness(2, 2) / series, 1.0, 1e-7) << apart.message;
  EXPECT_LT(apart.stiffness(2, 2), 0.0);  // a bridge being pulled apart softens: no P wave through it
  EXPECT_EQ(apart.v_p, 0.0);
}

}  // namespace packwave_test_piston_stiffness
