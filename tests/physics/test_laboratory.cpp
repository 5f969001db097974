// The laboratory's sample against statics and Janssen's law (../shared/MODEL.md,
// section 10; protocols/laboratory.hpp): the floor of a container whose side
// carries no vertical force bears the weight per area; in a cylinder with
// wall friction the floor's stress follows Janssen's law with the K and the
// friction the side wall takes; and the trends of the deposition.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "analysis/laboratory_measures.hpp"
#include "protocols/laboratory.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_laboratory {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

LaboratoryPlan plan(Container container, double width, double height, double wall_friction,
                    double settle_force = 1e-4) {
  LaboratoryPlan p;
  p.params.container = container;
  p.params.deposition = Deposition::Pour;
  p.params.width = width;
  p.params.height = height;
  p.params.drop_height = 2.0;
  p.params.flux = 300.0;
  p.params.wall.friction = wall_friction;
  p.params.settle_time = 0.1;
  p.params.settle_energy = 1e-9;
  // At rest, the floor's force differs from the weight by the sum of the
  // grains' net forces, below N x 1e-4 m g here: 1e-4 of the weight.
  p.params.settle_force = settle_force;
  p.seed = 3;
  return p;
}

Simulation deposited(const LaboratoryPlan& p) {
  Simulation sim = make_container(kGlass, p, 1);
  DepositionProgress where;
  const DepositionOutcome out = deposit(sim, p, where);
  EXPECT_TRUE(out.completed) << out.message;
  return sim;
}

double weight(const Simulation& sim, double g) { return sim.grains().total_mass() * g; }

/// The steps each stage of the stiffening took in the deposition of `p`, and
/// its budget: `longest(sim)` seconds over the stage's time step.
struct StageSteps {
  std::vector<long> steps, budget;
};
StageSteps deposit_counting_stages(Simulation& sim, const LaboratoryPlan& p, DepositionProgress& where,
                                   const std::function<double(const Simulation&)>& longest) {
  StageSteps stages;
  long last = 0;
  const DepositionOutcome out =
      deposit(sim, p, where,
              [&](const std::string& stage, const Simulation& s, const DepositionProgress&, bool checkpoint) {
                if (!checkpoint) return true;
                if (stage.starts_with("stiffening")) {
                  stages.steps.push_back(s.step() - last);
                  stages.budget.push_back(std::lround(std::ceil(longest(s) / s.integration().time_step)));
                }
                last = s.step();
                return true;
              });
  EXPECT_TRUE(out.completed) << out.message;
  return stages;
}

}  // namespace

TEST(Laboratory, FloorOfAFrictionlessCylinderBearsTheWeight) {
  // mu_w = 0: the side's forces are horizontal, so at rest the floor takes all
  // the weight; what is left is the sum of the grains' net forces, below 1e-4
  // of the weight once settled (plan()): 1e-3 allowed.
  LaboratoryPlan p = plan(Container::Cylinder, 6.0, 5.0, 0.0);
  // Each stage of the stiffening, given the layer's settle_time (0.1 s, 30 t_g
  // here: stiffening_time above that), ends at rest within it: the damping of
  // that settling (stiffening_damping) stops the rattlers that roll on the
  // floor; without it (0) all three stages ran to settle_time.
  p.params.stiffening_time = 1000.0;
  Simulation sim = make_container(kGlass, p, 1);
  DepositionProgress where;
  const StageSteps stages =
      deposit_counting_stages(sim, p, where, [&](const Simulation&) { return p.params.settle_time; });
  ASSERT_EQ(stages.steps.size(), 3u);
  for (std::size_t k = 0; k < stages.steps.size(); ++k) EXPECT_LT(stages.steps[k], stages.budget[k]) << k;
  // The deposition counts them: its layer's settling and the three stages,
  // of which only the first, undamped (the deposition's own path), may end at
  // settle_time (it does here: the rattler); undamped stages gave 4.
  EXPECT_EQ(where.settlings, 4);
  EXPECT_LE(where.unsettled, 1);
  const double floor = -sim.walls().walls[sim.walls().find("floor")].force.z();
  EXPECT_NEAR(floor / weight(sim, p.params.gravity), 1.0, 1e-3);
  const LaboratoryMeasures m = measure_laboratory(sim, 0.0);
  EXPECT_NEAR(m.sigma_bottom * m.area / weight(sim, p.params.gravity), 1.0, 1e-3);
}

TEST(Laboratory, FloorOfAPeriodicBoxBearsTheWeight) {
  // With the stiffening's stages at their default length (stiffening_time,
  // 2 t_g, about 7 ms here, against the layer's settle_time of 0.1 s): the bed
  // they hand on is static enough that its floor bears the weight to 1e-3.
  const LaboratoryPlan p = plan(Container::Periodic, 6.0, 5.0, 0.3);
  Simulation sim = make_container(kGlass, p, 1);
  DepositionProgress where;
  const StageSteps stages = deposit_counting_stages(sim, p, where, [&](const Simulation& s) {
    // t_g = a sqrt(rho_s / sigma_g), sigma_g the bed's weight over the box's floor.
    const double area = s.cell().matrix()(0, 0) * s.cell().matrix()(1, 1);
    const double t_g = kGlass.inertial_time(weight(s, p.params.gravity) / area);
    return std::min(p.params.settle_time, p.params.stiffening_time * t_g);
  });
  ASSERT_EQ(stages.steps.size(), 3u);
  // Each stage within min(settle_time, stiffening_time t_g) (the settling
  // checks every check_interval steps and stops at that budget).
  for (std::size_t k = 0; k < stages.steps.size(); ++k) EXPECT_LE(stages.steps[k], stages.budget[k]) << k;
  const LaboratoryMeasures m = measure_laboratory(sim, 0.0);
  EXPECT_NEAR(m.sigma_bottom * m.area / weight(sim, p.params.gravity), 1.0, 1e-3);
}

TEST(Laboratory, FloorOfAFrictionalCylinderFollowsJanssen) {
  // Janssen: d sigma / dz = rho g - 4 mu K sigma / D, with mu the friction the
  // side mobilises (its vertical force over its normal forces: at most mu_w,
  // and far less in a poured bed) and K its lateral stress over the mean
  // vertical one (the profile's sigma_zz). Both are measured; the law takes
  // them constant along the height, which they are not: 10 % allowed. The
  // floor then bears visibly less than the weight (the side carries the rest).
  const LaboratoryPlan p = plan(Container::Cylinder, 6.0, 18.0, 0.3, 1e-2);
  const Simulation sim = deposited(p);
  const LaboratoryMeasures m = measure_laboratory(sim, 0.0);
  const WallSet& set = sim.walls();
  const int side = set.find("side");
  double normal = 0.0;
  for (double f : set.contacts[side].normal_force) normal += f;
  const double mu_eff = set.walls[side].force.z() < 0.0 ? -set.walls[side].force.z() / normal : 0.0;
  const std::vector<ProfileSlice> prof = laboratory_profile(sim, kGlass.diameter);
  double mean_szz = 0.0;
  for (const ProfileSlice& s : prof) mean_szz += s.sigma_zz / double(prof.size());
  const double k = m.sigma_lateral / mean_szz;
  const double h = m.top - m.floor, d = 2.0 * set.walls[side].radius;
  const double rho = m.phi * kGlass.density;
  const double janssen =
      rho * p.params.gravity * d / (4 * mu_eff * k) * (1 - std::exp(-4 * mu_eff * k * h / d));
  const double hydro = weight(sim, p.params.gravity) / m.area;
  std::printf("sigma_bottom %g  janssen %g  hydrostatic %g  K %g  mu_eff %g  phi %g  H/D %g\n",
              m.sigma_bottom, janssen, hydro, k, mu_eff, m.phi, h / d);
  EXPECT_NEAR(m.sigma_bottom / janssen, 1.0, 0.1);
  EXPECT_LT(m.sigma_bottom / hydro, 0.95);
  EXPECT_GT(mu_eff, 0.0);
  EXPECT_LE(mu_eff, p.params.wall.friction);
}

namespace {

/// The solid fraction between 1 a above the floor and 2 a below the bed's
/// top: the bulk, without the floor's layering or the loose surface.
double bulk_phi(const Simulation& sim) {
  const LaboratoryMeasures m = measure_laboratory(sim, 0.0);
  const double a = kGlass.diameter, z0 = m.floor + a, z1 = m.top - 2 * a;
  double solid = 0.0;
  for (Index k = 0; k < sim.grains().size(); ++k)
    solid += sphere_slab_volume(sim.grains().radius[k], (sim.cell().matrix() * sim.grains().reduced[k]).z(),
                                z0, z1);
  return solid / (m.area * (z1 - z0));
}

}  // namespace

TEST(Laboratory, TapsCompactTheBedAndLevelOff) {
  LaboratoryPlan p = plan(Container::Periodic, 6.0, 8.0, 0.3, 1e-2);
  p.params.deposition = Deposition::Layers;
  p.params.layers = 1;
  p.params.taps = 30;
  p.params.tap_duration = 10e-3;
  p.params.settle_time = 5e-3;
  Simulation sim = make_container(kGlass, p, 1);
  DepositionProgress where;
  std::vector<double> phi;
  const DepositionOutcome out =
      deposit(sim, p, where,
              [&](const std::string& stage, const Simulation& s, const DepositionProgress&, bool checkpoint) {
                if (checkpoint && stage.find("tap") != std::string::npos) phi.push_back(bulk_phi(s));
                if (checkpoint && stage.find("settled") != std::string::npos)
                  phi.insert(phi.begin(), bulk_phi(s));
                return true;
              });
  ASSERT_TRUE(out.completed);
  ASSERT_EQ(phi.size(), 31u);
  // Means over blocks of ten taps (a tap moves the bulk's Phi by about 1e-3,
  // its noise about as much): each block denser than the last, the second
  // gain smaller than the first, the first block denser than the poured bed.
  auto block = [&](int b) {
    double sum = 0.0;
    for (int k = 1 + 10 * b; k <= 10 * (b + 1); ++k) sum += phi[k];
    return sum / 10.0;
  };
  for (double f : phi) std::printf("%.4f ", f);
  std::printf("\n");
  EXPECT_GT(block(0), phi[0]);
  EXPECT_GT(block(1), block(0));
  EXPECT_GT(block(2), block(1));
  EXPECT_LT(block(2) - block(1), block(1) - block(0));
}

TEST(Laboratory, SlowerPouringGivesADenserBed) {
  // The same box poured at 30 and at 1000 kg/m^2/s, untapped.
  double phi[2];
  const double flux[2] = {30.0, 1000.0};
  for (int k = 0; k < 2; ++k) {
    LaboratoryPlan p = plan(Container::Periodic, 6.0, 8.0, 0.3, 1e-2);
    p.params.flux = flux[k];
    p.params.drop_height = 5.0;
    p.params.settle_time = 0.02;  // the bed's Phi is set by then: the weight tests settle further
    phi[k] = bulk_phi(deposited(p));
  }
  std::printf("phi at flux 30: %.4f, at flux 1000: %.4f\n", phi[0], phi[1]);
  EXPECT_GT(phi[0], phi[1]);
}

namespace {

/// Mean touching contacts per grain, walls included (laboratory_measures.hpp's count).
double coordination(const Simulation& sim) {
  double sum = 0.0;
  for (int c : contact_counts(sim, touching_contacts(sim))) sum += c;
  return sum / double(sim.grains().size());
}

}  // namespace

TEST(Laboratory, SoftenedDepositionMakesTheSameBed) {
  // protocols/laboratory.hpp: at deposition_stiffness 1e-3 the bed stays in
  // the rigid limit and the restitution is the damping ratio's. The same three
  // pourings at 1e-3 and at 1 (the material's moduli throughout), then loaded
  // to 30 kPa in the oedometer. Deposited, the softened beds have more
  // contacts (those it closed at its 100 times larger overlaps stay closed:
  // 4.5 against 4.3 per grain, printed) but the same Phi; at 30 kPa, where the
  // oedometer's path begins, the same coordination and Phi. Tolerances from
  // the spread of single beds (printed, standard deviations at 30 kPa: Phi
  // 0.0003-0.003, coordination 0.02-0.04): the mean of three within 0.005 in Phi (the
  // softened beds came 0.003 denser here and in a 10 x 10 a cylinder,
  // docs/laboratory.md), within 0.1 in coordination. The softened bed ends
  // with the material's law exactly.
  const int seeds = 3;
  double phi[2] = {0.0, 0.0}, phi30[2] = {0.0, 0.0}, z30[2] = {0.0, 0.0};
  for (int soft = 0; soft < 2; ++soft)
    for (int s = 0; s < seeds; ++s) {
      LaboratoryPlan p = plan(Container::Periodic, 6.0, 8.0, 0.3, 1e-2);
      p.params.settle_time = 0.02;
      p.params.deposition_stiffness = soft ? 1e-3 : 1.0;
      p.seed = 11 + static_cast<std::uint64_t>(s);
      Simulation sim = deposited(p);
      if (soft) {
        EXPECT_EQ(sim.law().plane_strain_modulus, kGlass.plane_strain_modulus());
      }
      const double ph = bulk_phi(sim), c = coordination(sim);
      const OedometerStep st = oedometer_step(sim, p, 30e3);
      EXPECT_TRUE(st.equilibrium) << st.message;
      const double ph30 = bulk_phi(sim), c30 = coordination(sim);
      std::printf(
          "stiffness %g seed %d: deposited phi %.4f coordination %.3f; at 30 kPa phi %.4f coordination "
          "%.3f\n",
          p.params.deposition_stiffness, s, ph, c, ph30, c30);
      phi[soft] += ph / seeds;
      phi30[soft] += ph30 / seeds;
      z30[soft] += c30 / seeds;
    }
  std::printf(
      "means (stiff, soft): deposited phi %.4f %.4f; at 30 kPa phi %.4f %.4f coordination %.3f %.3f\n",
      phi[0], phi[1], phi30[0], phi30[1], z30[0], z30[1]);
  EXPECT_NEAR(phi[1], phi[0], 0.005);
  EXPECT_NEAR(phi30[1], phi30[0], 0.005);
  EXPECT_NEAR(z30[1], z30[0], 0.1);
}

}  // namespace packwave_test_laboratory
