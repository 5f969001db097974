// The force pass of the simulation: invariants (Newton's third law, balance of
// angular momentum), agreement with the all-pairs reference path, independence
// from the thread count and from the neighbour-list skin.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "dynamics/pair_inputs.hpp"
#include "dynamics/reference_forces.hpp"
#include "io/state_file.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_simulation {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

Simulation frictional_packing(int threads = 1, double skin_diameters = 0.1) {
  Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 400, 0.62, 21, 1e-2, 50.0,
                                      test::sheared_shape(), threads);
  IntegrationParams ip = sim.integration();
  ip.skin = skin_diameters * kGlass.diameter;
  return Simulation(sim.material(), sim.law(), sim.cell(), sim.grains(), ip, sim.control(), threads);
}

double max_force(const Simulation& sim) {
  double m = 0.0;
  for (const auto& f : sim.grains().force) m = std::max(m, f.norm());
  return m;
}

}  // namespace

TEST(Simulation, ForcesObeyNewtonsThirdLaw) {
  Simulation sim = frictional_packing();
  sim.run(50);  // build up tangential forces
  Vec3 total = Vec3::Zero();
  double scale = 0.0;
  for (const auto& f : sim.grains().force) {
    total += f;
    scale += f.norm();
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(total.norm(), 1e-13 * scale);
}

TEST(Simulation, ContactTorquesBalanceAngularMomentum) {
  // Sum over grains of tau plus sum over pairs of r_ij x f_j is zero when the
  // lever arms add up to |r_ij| (the default contact point).
  Simulation sim = frictional_packing();
  sim.run(50);
  Vec3 total = Vec3::Zero();
  double scale = 0.0;
  for (const auto& t : sim.grains().torque) {
    total += t;
    scale += t.norm();
  }
  const auto pairs = sim.neighbors().pairs();
  for (size_t p = 0; p < pairs.size(); ++p) {
    const Vec3 r = sim.branch(pairs[p]);
    total += r.cross(Vec3(-sim.pair_contact(static_cast<Index>(p)).force_on_i));
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(total.norm(), 1e-12 * scale);
}

TEST(Simulation, FastPathMatchesTheAllPairsReference) {
  // Same contact law, same history: the only difference is the summation order
  // and the wrapped vs unwrapped coordinates, so 1e-9 of the largest force.
  Simulation sim = frictional_packing();
  sim.run(100);
  const ReferenceForces ref = reference_forces(sim);
  sim.compute_forces();
  const double fmax = max_force(sim);
  ASSERT_GT(fmax, 0.0);
  const double lever = kGlass.diameter;
  for (Index k = 0; k < sim.grains().size(); ++k) {
    EXPECT_NEAR((sim.grains().force[k] - ref.force[k]).norm(), 0.0, 1e-9 * fmax) << "grain " << k;
    EXPECT_NEAR((sim.grains().torque[k] - ref.torque[k]).norm(), 0.0, 1e-9 * fmax * lever) << "grain " << k;
  }
  EXPECT_LT((sim.stress() - ref.stress).norm(), 1e-9 * sim.stress().norm());
}

TEST(Simulation, ThePassTransposesRowsIntoLanesExactly) {
  // The force pass gathers each lane's vectors (branch, history, velocities,
  // spins, the pair's constants) as rows and transposes them into lanes
  // (dynamics/pair_inputs.hpp, rows_to_lanes): element k of row l must be
  // lane l of column k, bit for bit (a copy). Rows in a scattered order, as
  // the pairs' grains are; the three-column form on Vec3s, the last of them at
  // the end of its array (it must not need a fourth double).
  std::vector<double> records(4 * kLanes);
  for (size_t k = 0; k < records.size(); ++k) records[k] = 1.0 + 0.25 * double(k);
  std::vector<Vec3> vectors(kLanes);
  for (int l = 0; l < kLanes; ++l) vectors[l] = Vec3(10.0 * l + 1.0, 10.0 * l + 2.0, -(10.0 * l + 3.0));
  const double* rows4[kLanes];
  const double* rows3[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    rows4[l] = &records[4 * ((5 * l + 3) % kLanes)];  // a permutation: 5 is prime to 4 and 8
    rows3[l] = vectors[kLanes - 1 - l].data();
  }
  Lanes c4[4], c3[3];
  pass_detail::rows_to_lanes<4>(rows4, c4);
  pass_detail::rows_to_lanes<3>(rows3, c3);
  for (int l = 0; l < kLanes; ++l) {
    for (int k = 0; k < 4; ++k) EXPECT_EQ(c4[k][l], rows4[l][k]) << "lane " << l << ", column " << k;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(c3[k][l], rows3[l][k]) << "lane " << l << ", column " << k;
  }
}

TEST(Simulation, SameBitsForAnyThreadCount) {
  Simulation one = frictional_packing(1);
  Simulation two = frictional_packing(2);
  one.run(300);
  two.run(300);
  const auto& a = one.grains();
  const auto& b = two.grains();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.reduced.data(), b.reduced.data(), a.reduced.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.omega.data(), b.omega.data(), a.omega.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(one.stress().data(), two.stress().data(), sizeof(Mat3)), 0);
}

TEST(Simulation, SameBitsWithMiddleRanges) {
  // 1200 grains are five blocks of the force pass (kGrainBlock 256): with 3 or 4
  // ranges, a middle range has cross pairs both ways, so its grains' ghosts
  // are read by the ranges before it (as second grains) and after it (as first
  // grains, the incoming pairs); the bits must still be those of one thread.
  auto packing = [](int threads) {
    return test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 1200, 0.62, 23, 1e-2, 50.0,
                              test::sheared_shape(), threads);
  };
  Simulation one = packing(1);
  one.run(150);
  for (const int threads : {3, 4}) {
    Simulation many = packing(threads);
    many.run(150);
    const auto& a = one.grains();
    const auto& b = many.grains();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.reduced.data(), b.reduced.data(), a.reduced.size() * sizeof(Vec3)), 0) << threads;
    EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size() * sizeof(Vec3)), 0)
        << threads;
    EXPECT_EQ(std::memcmp(a.omega.data(), b.omega.data(), a.omega.size() * sizeof(Vec3)), 0) << threads;
    EXPECT_EQ(std::memcmp(one.stress().data(), many.stress().data(), sizeof(Mat3)), 0) << threads;
  }
}

TEST(Simulation, AutoThreadsFollowTheGrainCount) {
  // One thread per 2000 grains, at least one, at most what OpenMP offers; a
  // simulation asked for 0 threads takes that count, and its bits are those of
  // any count (the test above).
  const int cores = std::max(1, omp_get_max_threads());
  EXPECT_EQ(auto_threads(10), 1);
  EXPECT_EQ(auto_threads(1999), 1);
  EXPECT_EQ(auto_threads(4000), std::min(2, cores));
  EXPECT_EQ(auto_threads(1000000), cores);
  Simulation s = frictional_packing(0);
  EXPECT_EQ(s.threads(), auto_threads(s.grains().size()));
  s.set_threads(3);
  EXPECT_EQ(s.threads(), 3);
  s.set_threads(0);
  EXPECT_EQ(s.threads(), auto_threads(s.grains().size()));
}

TEST(Simulation, MeasuredAutoThreadsChoosesWithoutMovingTheSimulation) {
  // Below 4000 grains auto offers one thread, and nothing is tried; above, the
  // trials run on copies: the simulation keeps its step, time and state, and
  // the choice is one thread or auto's count (which is faster is the machine's
  // business, not a test's).
  Simulation s = frictional_packing(0);
  EXPECT_EQ(measured_auto_threads(s, 20), 1);
  const Simulation dense =
      test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 4000, 0.6, 3, 0.0, 0.0);
  const std::string before = encode_state(dense);
  const int chosen = measured_auto_threads(dense, 5);
  EXPECT_TRUE(chosen == 1 || chosen == auto_threads(4000)) << chosen;
  EXPECT_EQ(encode_state(dense), before);
}

TEST(Simulation, ContactHistorySurvivesNeighbourRebuilds) {
  // Two skins rebuild the list at different steps; if history were lost at a
  // rebuild, tangential forces (hence forces) would differ at order one. With
  // history carried, only rounding differs: 1e-6 of the largest force.
  Simulation thin = frictional_packing(1, 0.005);
  Simulation thick = frictional_packing(1, 0.5);
  thin.run(1500);
  thick.run(1500);
  EXPECT_GT(thin.neighbors().builds(), thick.neighbors().builds() + 3);
  const double fmax = max_force(thick);
  for (Index k = 0; k < thin.grains().size(); ++k)
    ASSERT_NEAR((thin.grains().force[k] - thick.grains().force[k]).norm(), 0.0, 1e-6 * fmax) << "grain " << k;
}

TEST(Simulation, BlowUpIsReportedNotHidden) {
  // A time step 100 times too large: the run must stop with NumericalTrouble.
  Simulation sim = frictional_packing();
  sim.set_time_step(2e-6);
  const RunReport r = sim.run(2000);
  EXPECT_EQ(r.status, RunStatus::NumericalTrouble);
  EXPECT_FALSE(r.message.empty());
  EXPECT_LT(r.steps, 2000);
}

}  // namespace packwave_test_simulation
