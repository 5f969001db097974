// The linked-cell Verlet list against the all-pairs oracle, in strained and
// sheared cells, and the carrying of pairs across rebuilds and wrapping.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/rng.hpp"
#include "geometry/neighbor_list.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_neighbor_list {
using namespace packwave;

namespace {

struct Points {
  std::vector<Vec3> s;
  std::vector<double> r;
};

Points random_points(int n, std::uint64_t seed, double r0) {
  Points p;
  for (int k = 0; k < n; ++k) {
    p.s.emplace_back(random_uniform(seed, RngStream::Test, 0, k), random_uniform(seed, RngStream::Test, 1, k),
                     random_uniform(seed, RngStream::Test, 2, k));
    p.r.push_back(r0 * (0.8 + 0.4 * random_uniform(seed, RngStream::Test, 3, k)));
  }
  return p;
}

std::vector<NeighborPair> listed(const NeighborList& l) { return {l.pairs().begin(), l.pairs().end()}; }

}  // namespace

class CellShapes : public ::testing::TestWithParam<Mat3> {};

TEST_P(CellShapes, CellListFindsExactlyTheOraclePairs) {
  // Exact set equality with the O(N^2) search over images {-2..2}^3.
  const PeriodicCell cell(GetParam());
  Points p = random_points(600, 7, 0.05);
  const double skin = 0.02;
  NeighborList list;
  list.build(cell, p.s, p.r, skin);
  const auto oracle = all_pairs_within(cell, p.s, p.r, skin);
  ASSERT_FALSE(oracle.empty());
  EXPECT_EQ(listed(list), oracle);
}

namespace {
Mat3 diag(double x, double y, double z) { return Vec3(x, y, z).asDiagonal(); }
Mat3 sheared() {
  Mat3 h;
  h << 1.3, 0.35, -0.2, 0.0, 0.9, 0.25, 0.0, 0.0, 1.1;
  return h;
}
Mat3 general() {  // not upper triangular: a rotated, sheared cell
  return Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix() * sheared();
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(Shapes, CellShapes,
                         ::testing::Values(Mat3(Mat3::Identity()), diag(1.4, 0.8, 1.0), sheared(), general(),
                                           diag(0.25, 1.2, 1.0)));  // 0.25: fewer than 3 bins

TEST(NeighborList, SparsePackingUsesFewerWiderBins) {
  // 40 grains in a cell 60 cutoffs wide would ask for 60^3 bins; the list caps
  // the bins near 8 per grain (wider than the cutoff) and must still find
  // exactly the oracle's pairs. Clustered points make some pairs.
  Points p = random_points(40, 11, 0.004);
  for (auto& s : p.s) s *= 0.5;  // in half the cell
  for (size_t k = 0; k + 1 < p.s.size(); k += 2) p.s[k + 1] = p.s[k] + Vec3(0.006, 0.0, 0.003);
  const PeriodicCell cell(Mat3(Mat3::Identity()));
  const double skin = 0.0005;
  NeighborList list;
  list.build(cell, p.s, p.r, skin);
  const auto oracle = all_pairs_within(cell, p.s, p.r, skin);
  ASSERT_GE(oracle.size(), 10u);
  EXPECT_EQ(listed(list), oracle);
}

TEST(NeighborList, WrappingKeepsEveryPairAndItsImage) {
  // Translate every grain by the same vector, far enough that a third of them
  // cross the periodic boundaries (the coordinates move continuously, as in a
  // run; the rebuild wraps them): every pair maps to its previous self, with
  // the same branch vector.
  const PeriodicCell cell(sheared());
  Points p = random_points(400, 3, 0.06);
  NeighborList list;
  list.build(cell, p.s, p.r, 0.02);
  const auto before = listed(list);
  std::vector<Vec3> branch_before;
  for (const auto& q : before)
    branch_before.push_back(cell.matrix() * (p.s[q.j] + q.shift.as_vec() - p.s[q.i]));
  for (auto& s : p.s) s += Vec3(0.31, -0.27, 0.4);
  list.build(cell, p.s, p.r, 0.02);
  const auto after = listed(list);
  ASSERT_EQ(after.size(), before.size());
  const auto prev = list.previous_index();
  for (size_t q = 0; q < after.size(); ++q) {
    ASSERT_GE(prev[q], 0) << "pair " << q << " (" << after[q].i << "," << after[q].j << " shift "
                          << int(after[q].shift.x) << int(after[q].shift.y) << int(after[q].shift.z)
                          << ") lost its history";
    const auto& old = before[static_cast<size_t>(prev[q])];
    EXPECT_EQ(old.i, after[q].i);
    EXPECT_EQ(old.j, after[q].j);
    const Vec3 r = cell.matrix() * (p.s[after[q].j] + after[q].shift.as_vec() - p.s[after[q].i]);
    EXPECT_NEAR((r - branch_before[static_cast<size_t>(prev[q])]).norm(), 0.0, 1e-12);
  }
}

TEST(NeighborList, RebuildCriterionIsConservative) {
  // After any motion that the criterion accepts, the list still holds every
  // pair within contact (skin = 0): checked against the oracle at each step.
  PeriodicCell cell(Mat3::Identity());
  Points p = random_points(300, 11, 0.06);
  const double skin = 0.03;
  NeighborList list;
  list.build(cell, p.s, p.r, skin);
  int rebuilds = 0;
  for (int step = 0; step < 200; ++step) {
    for (size_t k = 0; k < p.s.size(); ++k)
      for (int a = 0; a < 3; ++a)
        p.s[k][a] += 1e-3 * (random_uniform(5, RngStream::Test, step * 3 + a, k) - 0.5);
    Mat3 h = cell.matrix();
    h(0, 1) += 1e-3;  // shear the cell a little every step
    h(2, 2) *= 0.999;
    cell.set_matrix(h);
    if (list.needs_rebuild(cell, p.s)) {
      list.build(cell, p.s, p.r, skin);
      ++rebuilds;
    }
    std::vector<Vec3> wrapped = p.s;
    for (auto& s : wrapped)
      for (int a = 0; a < 3; ++a) wrap_unit(s[a]);
    const auto touching = all_pairs_within(cell, wrapped, p.r, 0.0);
    // Every touching pair (in wrapped coordinates) is in the list (unwrapped):
    // compare by branch vector.
    std::vector<Vec3> in_list;
    for (const auto& q : list.pairs())
      in_list.push_back(cell.matrix() * (p.s[q.j] + q.shift.as_vec() - p.s[q.i]));
    for (const auto& t : touching) {
      const Vec3 r = cell.matrix() * (wrapped[t.j] + t.shift.as_vec() - wrapped[t.i]);
      bool found = false;
      for (size_t q = 0; q < in_list.size() && !found; ++q)
        found = list.pairs()[q].i == t.i && list.pairs()[q].j == t.j && (in_list[q] - r).norm() < 1e-9;
      ASSERT_TRUE(found) << "touching pair " << t.i << "-" << t.j << " missing at step " << step;
    }
  }
  EXPECT_GT(rebuilds, 2);
  EXPECT_LT(rebuilds, 200);
}

TEST(NeighborList, NarrowCellIsAnError) {
  const PeriodicCell cell(diag(0.05, 1, 1));
  Points p = random_points(10, 1, 0.06);
  NeighborList list;
  EXPECT_THROW(list.build(cell, p.s, p.r, 0.01), std::exception);
}

}  // namespace packwave_test_neighbor_list
