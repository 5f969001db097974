// Energy conservation of an elastic, frictionless granular gas.
//
// With zeta = 0 and mu = 0 the dynamics is Hamiltonian: kinetic energy plus
// the Hertz energy (2/5) F_N h of every contact is conserved by velocity Verlet
// up to bounded O(dt^2) fluctuations, with no drift.
#include <gtest/gtest.h>

#include <cmath>

#include "dynamics/contact_view.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_energy {
using namespace packwave;

namespace {

double total_energy(const Simulation& sim) {
  double e = sim.kinetic_energy();
  for (const ContactView& c : touching_contacts(sim))
    if (c.carries_force()) e += sim.law().normal_energy(c.reduced_radius, c.overlap);
  return e;
}

}  // namespace

TEST(Energy, ElasticFrictionlessGasConservesEnergy) {
  const Material m = test::glass();
  // Velocities ~1 m/s: contact time ~1e-6 s; dt = 2e-8 s is t_c / 50.
  Simulation sim = test::dense_random(m, test::law_of(m, 0.0, 0.0), 300, 0.30, 9, 1.0, 0.0);
  sim.set_time_step(2e-8);
  const double e0 = total_energy(sim);
  double worst = 0.0;
  long contacts_sampled = 0;  // touching pairs at the 200 sampling instants
  for (int chunk = 0; chunk < 200; ++chunk) {
    sim.run(100);
    worst = std::max(worst, std::abs(total_energy(sim) - e0) / e0);
    for (auto t : sim.contacts().touching) contacts_sampled += t;
  }
  // ~4 contacts at any instant, each lasting ~50 steps: >1000 collisions in all.
  EXPECT_GT(contacts_sampled, 400);
  // Measured 1.6e-5 at this step; bound 2e-4 (fluctuation, not drift).
  EXPECT_LT(worst, 2e-4);
  EXPECT_LT(std::abs(total_energy(sim) - e0) / e0, 2e-4);
}

}  // namespace packwave_test_energy
