// Velocities in any direction from the Christoffel equation
// (elasticity/christoffel.hpp), against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "elasticity/christoffel.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_christoffel {
using namespace packwave;

namespace {

Mat6 isotropic(double bulk, double shear) {
  Mat6 c = Mat6::Zero();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) c(a, b) = a == b ? bulk + 4.0 * shear / 3.0 : bulk - 2.0 * shear / 3.0;
  for (int a = 3; a < 6; ++a) c(a, a) = shear;
  return c;
}

}  // namespace

TEST(Christoffel, IsotropicMediumHasTheSameSpeedsInEveryDirection) {
  // P = sqrt((B + 4G/3) / rho), S1 = S2 = sqrt(G / rho); rounding of a 3 x 3
  // eigen-solve: 1e-12 relative.
  const double b = 1.2e8, g = 7e7, rho = 1600.0;
  const Mat6 c = isotropic(b, g);
  for (int k = 0; k < 20; ++k) {
    const Vec3 n(random_normal(k, RngStream::Test, 0, 0), random_normal(k, RngStream::Test, 1, 0),
                 random_normal(k, RngStream::Test, 2, 0));
    const WaveVelocities v = wave_velocities(c, rho, n);
    EXPECT_NEAR(v.p, std::sqrt((b + 4.0 * g / 3.0) / rho), 1e-12 * v.p);
    EXPECT_NEAR(v.s1, std::sqrt(g / rho), 1e-12 * v.p);
    EXPECT_NEAR(v.s2, std::sqrt(g / rho), 1e-12 * v.p);
    EXPECT_NEAR(std::abs(v.p_polarization.dot(v.direction)), 1.0, 1e-12);
  }
  EXPECT_NEAR(anisotropy_index(c), 0.0, 1e-12);
}

TEST(Christoffel, CubicLatticeFollowsTheClosedFormsAlongItsAxes) {
  // The C of a compressed FCC lattice (the moduli solve, tests/physics/test_moduli.cpp)
  // is cubic: along [100] rho V^2 = C11 (P) and C44 (S, twice); along [110]
  // (C11 + C12 + 2 C44) / 2 (P), C44 and (C11 - C12) / 2 (S); along [111]
  // (C11 + 2 C12 + 4 C44) / 3 (P) and (C11 - C12 + C44) / 3 (S, twice).
  // Tolerance 1e-6 relative (the bound; rounding gives 1e-12).
  const Material m = test::glass();
  const Simulation sim = test::fcc_lattice(m, test::law_of(m, 0.3, 0.98), 2, 1e-4 * m.diameter, 1e-9);
  const Moduli mod = compute_moduli(sim);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  const Mat6& c = mod.stiffness;
  const double rho = mod.density, c11 = c(0, 0), c12 = c(0, 1), c44 = c(3, 3);
  ASSERT_GT(c11 - c12, 0.0);
  auto check = [&](const Vec3& n, double p2, double s1_2, double s2_2) {
    const WaveVelocities v = wave_velocities(c, rho, n);
    EXPECT_NEAR(v.p, std::sqrt(p2 / rho), 1e-6 * v.p) << n.transpose();
    EXPECT_NEAR(v.s1, std::sqrt(std::max(s1_2, s2_2) / rho), 1e-6 * v.p) << n.transpose();
    EXPECT_NEAR(v.s2, std::sqrt(std::min(s1_2, s2_2) / rho), 1e-6 * v.p) << n.transpose();
  };
  check(Vec3(1, 0, 0), c11, c44, c44);
  check(Vec3(0, 0, 1), c11, c44, c44);
  check(Vec3(1, 1, 0), (c11 + c12 + 2 * c44) / 2, c44, (c11 - c12) / 2);
  check(Vec3(1, 1, 1), (c11 + 2 * c12 + 4 * c44) / 3, (c11 - c12 + c44) / 3, (c11 - c12 + c44) / 3);
  // A cubic crystal is anisotropic unless 2 C44 = C11 - C12 (Zener ratio 1).
  EXPECT_GT(anisotropy_index(c), 1e-3);
}

}  // namespace packwave_test_christoffel
