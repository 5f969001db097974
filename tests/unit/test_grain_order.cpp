// The numbering of the grains as the threads see it (dynamics/grain_order.hpp):
// a packing read in another program's order is renumbered along a Morton
// curve, which leaves its physics as it was and its thread ranges as narrow as
// those of a packing packwave made; the thread partition of a packing does not
// depend on its grains' absolute size; and it follows the measured balance of
// its ranges (dynamics/force_partition.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "dynamics/force_pass.hpp"
#include "dynamics/grain_order.hpp"
#include "dynamics/replicate.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_grain_order {
using namespace packwave;

namespace {

/// Pairs that two thread ranges share when `sim`'s list is split over `threads`.
Index cross_pairs(const Simulation& sim, int threads) {
  ForcePass pass;
  pass.partition(sim.neighbors().pairs(), sim.grains().size(), threads, sim.contacts().touching);
  return pass.cross_pair_count();
}

/// The same packing, its grains in the order `perm` (grain k of the copy is
/// grain perm[k] of `sim`), built afresh from positions, radii and velocities.
Simulation permuted(const Simulation& sim, const std::vector<Index>& perm) {
  const Grains& g = sim.grains();
  std::vector<double> radii;
  std::vector<Vec3> reduced;
  for (const Index k : perm) {
    radii.push_back(g.radius[k]);
    reduced.push_back(g.reduced[k]);
  }
  Grains out = Grains::make(sim.material(), radii, reduced);
  for (size_t k = 0; k < perm.size(); ++k) {
    out.velocity[k] = g.velocity[perm[k]];
    out.omega[k] = g.omega[perm[k]];
  }
  return Simulation(sim.material(), sim.law(), sim.cell(), std::move(out), sim.integration(), sim.control(),
                    sim.threads());
}

std::vector<Index> shuffled(Index n, unsigned seed) {
  std::vector<Index> perm(static_cast<size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(perm.begin(), perm.end(), rng);
  return perm;
}

const Material kGlass = test::glass();

/// Each grain's place (its reduced position, bit for bit) -> its index.
std::map<std::array<double, 3>, Index> places(const Simulation& sim) {
  std::map<std::array<double, 3>, Index> at;
  for (Index k = 0; k < sim.grains().size(); ++k) {
    const Vec3& s = sim.grains().reduced[k];
    at[{s.x(), s.y(), s.z()}] = k;
  }
  return at;
}

/// The touching contacts of the last pass and their mean normal force [N].
std::pair<long, double> touching_and_mean_force(const Simulation& sim) {
  double sum = 0.0;
  long touching = 0;
  for (size_t p = 0; p < sim.contacts().normal_force.size(); ++p)
    if (sim.contacts().touching[p]) {
      sum += sim.contacts().normal_force[p];
      ++touching;
    }
  return {touching, touching > 0 ? sum / double(touching) : 0.0};
}

}  // namespace

TEST(GrainOrder, AShuffledPackingIsRenumberedToTheThreadRangesOfAMadeOne) {
  const Simulation made =
      test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 3000, 0.62, 3, 0.0, 0.0);
  const Index n = made.grains().size();
  EXPECT_FALSE(grain_order_spread(made).scattered);  // packwave's gas is numbered along the curve
  Simulation sim = permuted(made, shuffled(n, 11));
  const GrainOrderSpread spread = grain_order_spread(sim);
  // A random order spreads a pair over N / 3 on average.
  EXPECT_NEAR(spread.current, double(n) / 3.0, 0.05 * double(n));
  ASSERT_TRUE(spread.scattered);
  const Index cross_made = cross_pairs(made, 2);
  const Index cross_shuffled = cross_pairs(sim, 2);
  // Half the pairs of a random order join the two halves; a made packing's
  // boundary is a plane through the cell (a few per cent of the pairs).
  EXPECT_GT(cross_shuffled, 5 * cross_made);

  ASSERT_TRUE(renumber_if_scattered(sim));
  EXPECT_FALSE(grain_order_spread(sim).scattered);
  EXPECT_FALSE(renumber_if_scattered(sim));  // once: a resumed run does not renumber again
  // The curve's boundary: within 1.5 times the made packing's (the two curves
  // differ by where they start; 1028 against 834 here).
  EXPECT_LT(cross_pairs(sim, 2), 3 * cross_made / 2);

  // The same packing: every grain at its place with its radius, its list's
  // pairs, and the force the original feels. Tolerance 1e-12 of the mean
  // contact force: the forces are the same sums in another order (rounding of
  // some tens of terms, 1e-15 each).
  ASSERT_EQ(sim.grains().size(), n);
  EXPECT_EQ(sim.neighbors().pairs().size(), made.neighbors().pairs().size());
  const std::map<std::array<double, 3>, Index> at = places(made);
  const auto [touching, mean_force] = touching_and_mean_force(made);
  ASSERT_GT(touching, 3000);
  for (Index k = 0; k < n; ++k) {
    const Vec3& s = sim.grains().reduced[k];
    const auto it = at.find({s.x(), s.y(), s.z()});
    ASSERT_NE(it, at.end()) << "grain " << k << " is nowhere in the original";
    const Index i = it->second;
    EXPECT_EQ(sim.grains().radius[k], made.grains().radius[i]);
    EXPECT_LT((sim.grains().force[k] - made.grains().force[i]).norm(), 1e-12 * mean_force) << "grain " << k;
  }
}

TEST(GrainOrder, AWalledWetSampleIsRenumberedWithItsContactsAndBridgesToTheWalls) {
  // A laboratory's sample is numbered in the order its beads were poured
  // (protocols/laboratory.cpp): a shuffled wet packing on a floor, under
  // gravity, whose grains touch and are bridged to the floor, is renumbered
  // with each grain's contact with the floor (its history, normal force,
  // touching and bridge flags) moved with it; then each grain feels the force
  // it felt, to 1e-12 of its own force plus the mean contact force (the same
  // sums in another order), and the floor the same total force.
  const Simulation made =
      test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 1500, 0.62, 4, 0.0, 0.0);
  Simulation sim = permuted(made, shuffled(made.grains().size(), 7));
  WallSet walls;
  Wall floor;
  floor.name = "floor";
  floor.shape = WallShape::Plane;
  floor.facing = 1.0;
  floor.position = floor.base = 0.0;  // the grains whose centres are within a radius of z = 0 touch it
  floor.material.friction = 0.3;
  walls.walls.push_back(floor);
  walls.gravity = Vec3(0.0, 0.0, -9.81);
  sim.set_walls(walls);
  CapillaryParams wet;
  wet.liquid_content = 0.005;
  wet.bridge.surface_tension = 0.072;  // water
  sim.set_capillary(wet);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(sim.run(10).status, RunStatus::Completed);  // bridges form
  ASSERT_GT(sim.bridges().wall_bridges, 20);
  ASSERT_GT(sim.bridges().bridges, 1000);
  ASSERT_TRUE(grain_order_spread(sim).scattered);

  Simulation re = sim;
  ASSERT_TRUE(renumber_if_scattered(re));
  EXPECT_FALSE(grain_order_spread(re).scattered);
  EXPECT_EQ(re.bridges().bridges, sim.bridges().bridges);
  EXPECT_EQ(re.bridges().wall_bridges, sim.bridges().wall_bridges);
  const Index n = sim.grains().size();
  const std::map<std::array<double, 3>, Index> at = places(sim);
  std::vector<Index> original(static_cast<size_t>(n));
  const WallContacts& before = sim.walls().contacts[0];
  const WallContacts& after = re.walls().contacts[0];
  for (Index k = 0; k < n; ++k) {
    const Vec3& s = re.grains().reduced[k];
    const auto it = at.find({s.x(), s.y(), s.z()});
    ASSERT_NE(it, at.end()) << "grain " << k << " is nowhere in the original";
    const Index i = original[k] = it->second;
    EXPECT_EQ(after.touching[k], before.touching[i]) << k;
    EXPECT_EQ(after.bridged[k], before.bridged[i]) << k;
    EXPECT_EQ(after.normal_force[k], before.normal_force[i]) << k;
    EXPECT_EQ(after.history[k].tangential_force, before.history[i].tangential_force) << k;
  }
  sim.evaluate_forces();
  re.evaluate_forces();
  const double mean_force = touching_and_mean_force(sim).second;
  for (Index k = 0; k < n; ++k) {
    const Vec3& f = sim.grains().force[original[k]];
    EXPECT_LT((re.grains().force[k] - f).norm(), 1e-12 * (f.norm() + mean_force)) << "grain " << k;
  }
  const Vec3 floor_force = sim.walls().walls[0].force;
  EXPECT_LT((re.walls().walls[0].force - floor_force).norm(), 1e-12 * floor_force.norm());

  // Not periodic across its walls: it is not repeated.
  EXPECT_THROW((void)replicate(sim, {2, 1, 1}), InputError);
}

TEST(GrainOrder, ARenumberedPackingRunsTheSameBitsOnAnyThreadCount) {
  const Simulation made =
      test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 1500, 0.62, 4, 1e-2, 50.0);
  std::vector<Simulation> runs;
  for (const int threads : {1, 2, 3}) {
    Simulation sim = permuted(made, shuffled(made.grains().size(), 5));
    ASSERT_TRUE(renumber_if_scattered(sim));
    sim.set_threads(threads);
    ASSERT_EQ(sim.run(100).status, RunStatus::Completed);
    runs.push_back(std::move(sim));
  }
  for (size_t r = 1; r < runs.size(); ++r)
    for (Index k = 0; k < made.grains().size(); ++k) {
      ASSERT_EQ(runs[r].grains().reduced[k], runs[0].grains().reduced[k])
          << "threads " << r + 1 << " grain " << k;
      ASSERT_EQ(runs[r].grains().velocity[k], runs[0].grains().velocity[k]);
    }
}

TEST(GrainOrder, ThePartitionOfAPackingDoesNotDependOnItsGrainsSize) {
  // The same packing of 0.1 mm and of 0.35 mm beads (the gas and its affine
  // compression in units of the diameter; the skin 0.1 d): the same pairs, the
  // same thread ranges, the same cross pairs and ghosts, and it stays so as
  // both run (time steps in proportion to the size, so the same motion in
  // diameters per step).
  const Material small = test::glass(0.1e-3);
  const Material large = test::glass(0.35e-3);
  Simulation a = test::dense_random(small, test::law_of(small, 0.3, 0.98), 2000, 0.62, 6, 0.0, 0.0);
  Simulation b = test::dense_random(large, test::law_of(large, 0.3, 0.98), 2000, 0.62, 6, 0.0, 0.0);
  EXPECT_EQ(a.neighbors().pairs().size(), b.neighbors().pairs().size());
  const Index cross = cross_pairs(b, 2);
  EXPECT_GT(cross, 0);
  EXPECT_EQ(cross_pairs(a, 2), cross);
  ForcePass pa;
  ForcePass pb;
  pa.partition(a.neighbors().pairs(), a.grains().size(), 2, a.contacts().touching);
  pb.partition(b.neighbors().pairs(), b.grains().size(), 2, b.contacts().touching);
  EXPECT_EQ(pa.ghost_count(), pb.ghost_count());
  a.set_time_step(2e-9 * 0.1 / 0.35);
  b.set_time_step(2e-9);
  a.set_threads(2);
  b.set_threads(2);
  ASSERT_EQ(a.run(300).status, RunStatus::Completed);
  ASSERT_EQ(b.run(300).status, RunStatus::Completed);
  EXPECT_EQ(a.neighbors().builds(), b.neighbors().builds());
  EXPECT_EQ(cross_pairs(a, 2), cross_pairs(b, 2));
}

TEST(GrainOrder, TheSplitFollowsTheMeasuredBalanceOfTheRanges) {
  // Range 1 took twice range 0's time for the same cost: equal times want
  // shares 2/3 and 1/3; one rebalance goes half way there.
  const std::vector<double> even{0.5, 0.5};
  std::vector<double> next =
      ForcePass::next_cost_shares(even, std::vector<double>{1.0, 2.0}, std::vector<double>{1.0, 1.0});
  ASSERT_EQ(next.size(), 2U);
  EXPECT_NEAR(next[0], 0.5 + 0.5 * (2.0 / 3.0 - 0.5), 1e-15);
  EXPECT_NEAR(next[1], 0.5 + 0.5 * (1.0 / 3.0 - 0.5), 1e-15);
  // A thread that stalled (100 times slower) does not empty its range: its
  // target is held at half the even share, then the shares are normalised.
  next = ForcePass::next_cost_shares(even, std::vector<double>{1.0, 100.0}, std::vector<double>{1.0, 1.0});
  const double a = 0.5 + 0.5 * (100.0 / 101.0 - 0.5);
  const double b = 0.5 + 0.5 * (0.25 - 0.5);
  EXPECT_NEAR(next[0], a / (a + b), 1e-15);
  EXPECT_NEAR(next[1], b / (a + b), 1e-15);
  // Nothing measured: nothing changes.
  next = ForcePass::next_cost_shares(even, std::vector<double>{0.0, 1.0}, std::vector<double>{1.0, 1.0});
  EXPECT_EQ(next, even);

  // The partition aims at the shares: on 8000 grains (32 blocks of 256) the
  // ranges' costs are the shares of the total within the cost of about one
  // block (1/32 of it).
  const Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 8000, 0.62, 8, 0.0, 0.0);
  for (const double first : {0.5, 0.3, 0.7}) {
    ForcePass pass;
    pass.set_cost_shares({first, 1.0 - first});
    pass.partition(sim.neighbors().pairs(), sim.grains().size(), 2, sim.contacts().touching);
    const auto costs = pass.range_costs();
    const double total = double(costs[0] + costs[1]);
    EXPECT_NEAR(double(costs[0]) / total, first, 1.0 / 32.0) << "share " << first;
  }
}

}  // namespace packwave_test_grain_order
