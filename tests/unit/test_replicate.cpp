// Replicated packings (dynamics/replicate.hpp): the copy of a periodic packing
// repeated k_x x k_y x k_z times is the same packing, so one force evaluation
// gives every copy of a grain the force and torque of the original grain, and
// the same stress; the copy keeps every contact and its history.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.hpp"
#include "dynamics/replicate.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_replicate {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

/// A sheared frictional packing with tangential histories (200 steps of
/// dynamics after the affine compression of a gas).
Simulation moving_packing() {
  Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 300, 0.62, 5, 1e-2, 50.0,
                                      test::sheared_shape());
  EXPECT_EQ(sim.run(200).status, RunStatus::Completed);
  return sim;
}

/// Index of the original grain that copy k of `big` repeats (nearest position
/// modulo the tiles).
std::vector<Index> originals(const Simulation& small, const Simulation& big, const std::array<int, 3>& k) {
  std::vector<Index> of(static_cast<size_t>(big.grains().size()), -1);
  for (Index c = 0; c < big.grains().size(); ++c) {
    Vec3 s = big.grains().reduced[c];
    for (int a = 0; a < 3; ++a) s[a] = s[a] * k[a] - std::floor(s[a] * k[a] + 1e-12);
    double best = 1e300;
    for (Index i = 0; i < small.grains().size(); ++i) {
      Vec3 d = small.grains().reduced[i] - s;
      for (int a = 0; a < 3; ++a) d[a] -= std::round(d[a]);
      if (d.squaredNorm() < best) {
        best = d.squaredNorm();
        of[static_cast<size_t>(c)] = i;
      }
    }
  }
  return of;
}

}  // namespace

TEST(Replicate, EveryCopyFeelsTheForceOfItsOriginal) {
  Simulation small = moving_packing();
  const std::array<int, 3> k{2, 1, 3};
  Simulation big = replicate(small, k);
  ASSERT_EQ(big.grains().size(), 6 * small.grains().size());
  EXPECT_EQ(big.neighbors().pairs().size(), 6 * small.neighbors().pairs().size());
  EXPECT_NEAR(big.solid_fraction(), small.solid_fraction(), 1e-12);
  // The same step of the contact law on both (histories included).
  small.compute_forces();
  big.compute_forces();
  const std::vector<Index> of = originals(small, big, k);
  double f_scale = 0.0;  // the mean contact normal force sets the scale of the forces
  Index contacts = 0;
  for (size_t p = 0; p < small.contacts().normal_force.size(); ++p)
    if (small.contacts().touching[p]) {
      f_scale += small.contacts().normal_force[p];
      ++contacts;
    }
  ASSERT_GT(contacts, 300);
  f_scale /= contacts;
  // Tolerance 1e-9 of the mean contact force: the copies' positions differ from
  // the originals' by the rounding of (s + a) / k (1e-16 of the cell), which
  // changes the overlaps (1e-3 of a radius) by 1e-13 of themselves; reversed
  // pairs round their forces differently (1e-16). 1e-9 leaves four decades.
  std::vector<int> copies(static_cast<size_t>(small.grains().size()), 0);
  for (Index c = 0; c < big.grains().size(); ++c) {
    const Index i = of[static_cast<size_t>(c)];
    ASSERT_GE(i, 0);
    ++copies[static_cast<size_t>(i)];
    EXPECT_DOUBLE_EQ(big.grains().radius[c], small.grains().radius[i]);
    EXPECT_LT((big.grains().force[c] - small.grains().force[i]).norm(), 1e-9 * f_scale) << "copy " << c;
    EXPECT_LT((big.grains().torque[c] - small.grains().torque[i]).norm(),
              1e-9 * f_scale * small.grains().radius[i])
        << "copy " << c;
  }
  for (int n : copies) EXPECT_EQ(n, 6);  // each original copied once per tile
  EXPECT_LT((big.stress() - small.stress()).norm(), 1e-9 * small.stress().norm());
  // And they stay together over steps of dynamics.
  ASSERT_EQ(small.run(50).status, RunStatus::Completed);
  ASSERT_EQ(big.run(50).status, RunStatus::Completed);
  EXPECT_LT((big.stress() - small.stress()).norm(), 1e-6 * small.stress().norm());
}

TEST(Replicate, OnceIsTheSamePacking) {
  Simulation small = moving_packing();
  Simulation same = replicate(small, {1, 1, 1});
  EXPECT_EQ(same.neighbors().pairs().size(), small.neighbors().pairs().size());
  small.compute_forces();
  same.compute_forces();
  EXPECT_LT((same.stress() - small.stress()).norm(), 1e-9 * small.stress().norm());
}

TEST(Replicate, RejectsBadCounts) {
  Simulation small = moving_packing();
  EXPECT_THROW((void)replicate(small, {0, 1, 1}), InputError);
  EXPECT_THROW((void)replicate(small, {1, 1, 1001}), InputError);
}

}  // namespace packwave_test_replicate
