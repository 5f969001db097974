// Stress of a compressed face-centred cubic lattice against its closed form.
//
// Nearest neighbours at distance d = a - h carry F = (2/3) E~ sqrt(a/4) h^(3/2).
// Each grain has 12 neighbours (6 pairs), the volume per grain is d^3 / sqrt(2),
// and sigma = (1/V) sum_c F d n (x) n with <n (x) n> = I/3 over the 12 FCC
// directions, so sigma = P I with P = 2 sqrt(2) F / d^2.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/packing_stats.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_fcc_stress {
using namespace packwave;

TEST(FccStress, IsotropicStressMatchesTheClosedForm) {
  const Material m = test::glass();
  for (double rel_overlap : {1e-5, 1e-3, 2e-2}) {
    const double h = rel_overlap * m.diameter;
    const Simulation sim = test::fcc_lattice(m, test::law_of(m, 0.3, 0.98), 3, h, 1e-9);
    const double d = m.diameter - h;
    const double f = (2.0 / 3.0) * m.plane_strain_modulus() * std::sqrt(0.25 * m.diameter) * std::pow(h, 1.5);
    const double p = 2.0 * std::sqrt(2.0) * f / (d * d);
    // Rounding only: h = a - |r| carries a relative error ~ eps a / h, which the
    // force raises to the power 3/2, so the bound is 1e-14 a / h.
    const double tol = 1e-14 / rel_overlap * p;
    EXPECT_NEAR(sim.pressure(), p, tol);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(sim.stress()(r, c), r == c ? p : 0.0, tol);
    const PackingStats s = packing_stats(sim);
    EXPECT_EQ(s.contacts, 108 * 6);
    EXPECT_DOUBLE_EQ(s.z, 12.0);
    EXPECT_NEAR(s.fabric(0, 0), 1.0 / 3.0, 1e-12);
    // In equilibrium by symmetry: every net force vanishes.
    for (const auto& fg : sim.grains().force) EXPECT_LT(fg.norm(), 1e-14 / rel_overlap * f);
  }
}

}  // namespace packwave_test_fcc_stress
