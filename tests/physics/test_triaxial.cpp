// The triaxial test (protocols/pressure_path.hpp): the lateral stresses stay on
// target at every step, the axial strain lands on its target, and a dense and a
// loose sample behave as granular samples do (docs/physics.md, section 10): the
// dense one mobilises its peak stress ratio within a fraction of a percent of
// strain and dilates, the loose one contracts and mobilises far less.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "protocols/pressure_path.hpp"
#include "session/setup.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_triaxial {
using namespace packwave;

namespace {

struct Curve {
  std::vector<double> strain, q_over_p, eps_v;
};

/// A 500-grain sample of `protocol` (seed 3), then a triaxial test at
/// P = 100 kPa to 3 % axial strain along z in 15 steps.
Curve triaxial_curve(Protocol protocol) {
  const Config cfg;
  Simulation sim = test::prepared_sample(protocol, 500, 3);
  sim.set_friction(cfg.contact.friction, sim.law().friction != cfg.contact.friction);

  const double p = 1e5;
  const auto points = triaxial_points(p, 0.03, 15);
  Vec3 l0 = cell_lengths(sim.cell());
  const double r_min = *std::min_element(sim.grains().radius.begin(), sim.grains().radius.end());
  Curve c;
  const bool ok = follow_pressure_path(
      sim, Loading::Triaxial, 2, points, 0, l0,
      [&](double target) { return step_settings(cfg, r_min, target); },
      [&](const Simulation& s, const PathResult& r) {
        EXPECT_TRUE(r.outcome.equilibrium) << r.point.index;
        // The lateral stresses on target within the equilibrium tolerance
        // (1e-4 P), read from the stress tensor itself.
        EXPECT_NEAR(s.stress()(0, 0), p, 1e-4 * p) << r.point.index;
        EXPECT_NEAR(s.stress()(1, 1), p, 1e-4 * p) << r.point.index;
        const Vec3 l = cell_lengths(s.cell());
        const Vec3 eps = (l0 - l).cwiseQuotient(l0);
        // The axial strain is the step's target: (1 + L dt)^n lands on it to rounding.
        EXPECT_NEAR(eps[2], r.point.axial_strain, 1e-12) << r.point.index;
        const Mat3& sigma = s.stress();
        const double lateral = 0.5 * (sigma(0, 0) + sigma(1, 1));
        c.strain.push_back(eps[2]);
        c.q_over_p.push_back((sigma(2, 2) - lateral) / (sigma.trace() / 3.0));
        c.eps_v.push_back(eps.sum());
        return true;
      });
  EXPECT_TRUE(ok);
  return c;
}

}  // namespace

TEST(Triaxial, DenseSamplePeaksEarlyAndDilatesLooseSampleContracts) {
  const Curve dense = triaxial_curve(Protocol::A);
  const Curve loose = triaxial_curve(Protocol::D);
  ASSERT_EQ(dense.strain.size(), 16U);
  ASSERT_EQ(loose.strain.size(), 16U);
  // Step 0 is the isotropic consolidation: q = 0 within the stress tolerance.
  EXPECT_NEAR(dense.q_over_p[0], 0.0, 5e-4);
  EXPECT_NEAR(loose.q_over_p[0], 0.0, 5e-4);
  const double dense_peak = *std::max_element(dense.q_over_p.begin(), dense.q_over_p.end());
  const double loose_peak = *std::max_element(loose.q_over_p.begin(), loose.q_over_p.end());
  // Measured (500 grains, seed 3): the dense A sample at 0.87 after 0.2 %, its
  // peak 0.96 at 1.8 %; 0.82 after 0.2 % and 0.92 at 3 % with 1000 grains. The
  // bound 0.6 leaves room for another sample; a peak between 0.6 and 1.3 is
  // the range of frictional spheres at mu = 0.3 (friction angles 16-33 deg).
  EXPECT_GT(dense.q_over_p[1], 0.8 * dense_peak);
  EXPECT_GT(dense_peak, 0.6);
  EXPECT_LT(dense_peak, 1.3);
  // Dilation: measured eps_v -0.0168 at 3 % (500 grains), -0.0155 (1000);
  // the volume decreases no more after the first step and grows through the
  // second half of the test.
  EXPECT_LT(dense.eps_v.back(), -0.008);
  for (size_t k = 8; k < dense.eps_v.size(); ++k) EXPECT_LT(dense.eps_v[k], dense.eps_v[k - 4]) << k;
  // Contraction: measured eps_v +0.0136 at 3 %, positive from the first step.
  EXPECT_GT(loose.eps_v.back(), 0.006);
  for (size_t k = 1; k < loose.eps_v.size(); ++k) EXPECT_GT(loose.eps_v[k], 0.0) << k;
  for (size_t k = 8; k < loose.eps_v.size(); ++k) EXPECT_GT(loose.eps_v[k], loose.eps_v[k - 4]) << k;
  // The loose sample mobilises less: its largest q/p (0.45 measured) below
  // 0.75 of the dense peak, and at 0.2 % (0.22) below half of the dense value.
  EXPECT_LT(loose_peak, 0.75 * dense_peak);
  EXPECT_LT(loose.q_over_p[1], 0.5 * dense.q_over_p[1]);
}

}  // namespace packwave_test_triaxial
