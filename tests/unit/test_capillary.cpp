// Liquid bridges in the engine (dynamics/capillary.hpp): two beads against
// Willett et al.'s closed form written out here independently of the code,
// formation at contact and rupture at Lian's distance (the hysteresis), the
// Derjaguin radius of unequal beads, a bridge across the periodic boundary,
// the liquid conserved through many formations and ruptures, the same bits
// for any thread count and on resume, no bridge lost at a rebuild.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "core/errors.hpp"
#include "dynamics/replicate.hpp"
#include "io/state_file.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_capillary {
using namespace packwave;

namespace {

const Material kGlass = test::glass();
constexpr double kR = 0.175e-3;  // the glass's radius [m]
constexpr double kGamma = 0.032;
constexpr double kContent = 0.005;

CapillaryParams liquid(double content = kContent) {
  CapillaryParams p;
  p.liquid_content = content;
  p.bridge.surface_tension = kGamma;
  p.bridge.contact_angle = 0.0;
  return p;
}

/// Two grains of radii r0, r1 at rest in a fixed cubic cell of 10 diameters,
/// frictionless and undamped (only the normal elastic force and the bridge).
Simulation two_beads(double r0, double r1) {
  const double edge = 10.0 * kGlass.diameter;
  Grains g = Grains::make(kGlass, {r0, r1}, {Vec3(0.3, 0.5, 0.5), Vec3(0.7, 0.5, 0.5)});
  IntegrationParams ip;
  ip.time_step = 1e-9;
  ip.skin = 0.1 * kGlass.diameter;
  Simulation sim(kGlass, test::law_of(kGlass, 0.0, 0.0), PeriodicCell(Mat3::Identity() * edge), std::move(g),
                 ip, CellControl{CellDrive::fixed(), CellLaw{}});
  sim.set_capillary(liquid());
  return sim;
}

/// Grain 1 placed at gap `gap` from grain 0 along x (grain 0 at reduced x0),
/// forces evaluated there; returns the x force on grain 0.
double force_at_gap(Simulation& sim, double gap, double x0 = 0.3) {
  Grains& g = sim.mutable_grains();
  const double edge = sim.cell().matrix()(0, 0);
  const double d = g.radius[0] + g.radius[1] + gap;
  g.reduced[0] = Vec3(x0, 0.5, 0.5);
  double x1 = x0 + d / edge;
  if (x1 >= 1.0) x1 -= 1.0;
  g.reduced[1] = Vec3(x1, 0.5, 0.5);
  sim.evaluate_forces();
  return sim.grains().force[0].x();
}

/// Willett et al. (2000), eqs. 12-13, on the full gap s: 2 pi R gamma cos(theta)
/// / (1 + 2.1 S+ + 10 S+^2) with S+ = (s / 2) sqrt(R / V), R the Derjaguin radius.
double willett(double s, double r_star, double volume) {
  const double s_plus = 0.5 * std::max(s, 0.0) * std::sqrt(r_star / volume);
  return 2.0 * std::numbers::pi * r_star * kGamma / (1.0 + 2.1 * s_plus + 10.0 * s_plus * s_plus);
}

double grain_liquid(double r) { return kContent * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

}  // namespace

TEST(Capillary, TwoBeadsFollowWillettsLawWithTheHysteresisOfFormationAndRupture) {
  Simulation sim = two_beads(kR, kR);
  const double volume = 2.0 * grain_liquid(kR);  // each bead's liquid in its one bridge
  const double rupture = std::cbrt(volume);      // Lian et al., theta = 0
  // Approach: no bridge, no force, down to contact.
  for (const double gap : {0.9 * rupture, 0.5 * rupture, 0.1 * rupture, 1e-9 * kR}) {
    EXPECT_EQ(force_at_gap(sim, gap), 0.0) << gap;
    EXPECT_EQ(sim.bridges().bridges, 0);
  }
  // Contact: the pass that sees it touching forms the bridge; the next one pulls.
  const double h = 1e-6 * kR;
  const double hertz_only = force_at_gap(sim, -h);
  EXPECT_LT(hertz_only, 0.0);  // pushed away from grain 1
  EXPECT_EQ(sim.bridges().bridges, 1);
  const double with_bridge = force_at_gap(sim, -h);
  // In contact the bridge adds its constant 2 pi R gamma (theta = 0). Tolerance:
  // the two forces differ in the last bits of the Hertz force only.
  EXPECT_NEAR(with_bridge - hertz_only, 2.0 * std::numbers::pi * kR * kGamma, 1e-12 * std::abs(hertz_only));
  // Retraction: the closed form, to rounding (1e-13 relative: a few operations).
  for (const double f : {0.01, 0.1, 0.3, 0.6, 0.9, 0.999}) {
    const double gap = f * rupture;
    const double force = force_at_gap(sim, gap);
    EXPECT_NEAR(force, willett(gap, kR, volume), 1e-13 * willett(gap, kR, volume)) << f;
    EXPECT_EQ(sim.bridges().bridges, 1);
    EXPECT_EQ(sim.bridges().separated, 1);
  }
  // Just inside the rupture distance it holds, just outside it breaks for good.
  EXPECT_GT(force_at_gap(sim, rupture * (1.0 - 1e-9)), 0.0);
  EXPECT_EQ(sim.bridges().bridges, 1);
  EXPECT_EQ(force_at_gap(sim, rupture * (1.0 + 1e-9)), 0.0);
  EXPECT_EQ(sim.bridges().bridges, 0);
  EXPECT_EQ(force_at_gap(sim, 0.5 * rupture), 0.0);  // approach again: nothing before contact
  EXPECT_EQ(sim.bridges().formed, 1);
  EXPECT_EQ(sim.bridges().ruptured, 1);
  EXPECT_EQ(sim.bridges().lost, 0);
}

TEST(Capillary, ALiquidTheStateFileRefusesIsRefusedAndChangesNothing) {
  // set_capillary checks what the state file's reader checks (capillary_error):
  // no surface tension, or a liquid beyond the pendular bound, throws
  // InputError and leaves the grains wet as they were, their bridge pulling.
  Simulation sim = two_beads(kR, kR);
  force_at_gap(sim, -1e-6 * kR);  // the pass that sees them touching forms the bridge
  ASSERT_EQ(sim.bridges().bridges, 1);
  const double gap = 0.1 * std::cbrt(2.0 * grain_liquid(kR));  // a tenth of the rupture distance
  const double wet = force_at_gap(sim, gap);
  ASSERT_GT(wet, 0.0);  // the bridge pulls grain 0 towards grain 1 (+x)
  CapillaryParams none = liquid();
  none.bridge.surface_tension = 0.0;
  EXPECT_THROW(sim.set_capillary(none), InputError);
  CapillaryParams flooded = liquid(2.0 * kPendularLiquidContent);
  EXPECT_THROW(sim.set_capillary(flooded), InputError);
  EXPECT_EQ(sim.capillary().bridge.surface_tension, liquid().bridge.surface_tension);
  EXPECT_EQ(force_at_gap(sim, gap), wet);
  EXPECT_EQ(sim.bridges().bridges, 1);
  // Dry (no liquid) is a liquid the reader takes, whatever the tension.
  CapillaryParams dry;
  EXPECT_NO_THROW(sim.set_capillary(dry));
}

TEST(Capillary, UnequalBeadsPullWithTheDerjaguinRadius) {
  const double r1 = 0.6 * kR;
  Simulation sim = two_beads(kR, r1);
  force_at_gap(sim, -1e-6 * kR);  // forms the bridge
  const double volume = grain_liquid(kR) + grain_liquid(r1);
  const double r_star = 2.0 * kR * r1 / (kR + r1);
  const double gap = 0.2 * std::cbrt(volume);
  EXPECT_NEAR(force_at_gap(sim, gap), willett(gap, r_star, volume), 1e-13 * willett(gap, r_star, volume));
}

TEST(Capillary, TwoBeadsPullWithTheFitsForceWhenTheFitIsTheLaw) {
  // The engine evaluates the fit's law with its four exponents (the willett
  // law's batches do not load them): two beads apart against the law's own
  // function (contact/liquid_bridge.hpp, tested on its own in
  // test_liquid_bridge.cpp). Tolerance 1e-13 relative: the engine's pull is
  // (F / |r|) |r|, a rounding or two from F.
  Simulation sim = two_beads(kR, kR);
  CapillaryParams fit = liquid();
  fit.bridge.law = BridgeLaw::WillettFit;
  fit.bridge.contact_angle = 0.3;
  sim.set_capillary(fit);
  force_at_gap(sim, -1e-6 * kR);  // forms the bridge
  const double volume = 2.0 * grain_liquid(kR);
  const double rupture = fit.bridge.rupture_distance(volume);
  for (const double f : {0.05, 0.3, 0.7}) {
    const double gap = f * rupture;
    const double expected = bridge_force(fit.bridge, willett_fit(fit.bridge.contact_angle), gap, kR, volume);
    EXPECT_GT(expected, 0.0);
    EXPECT_NEAR(force_at_gap(sim, gap), expected, 1e-13 * expected) << f;
  }
  // The willett law at the same gap is another number: the fit's exponents were read.
  const double gap = 0.3 * rupture;
  EXPECT_GT(std::abs(bridge_force(fit.bridge, willett_fit(fit.bridge.contact_angle), gap, kR, volume) -
                     willett(gap, kR, volume) * std::cos(0.3)),
            1e-3 * willett(gap, kR, volume));
}

TEST(Capillary, ABridgeAcrossThePeriodicBoundaryPullsAsInside) {
  Simulation inside = two_beads(kR, kR);
  Simulation across = two_beads(kR, kR);
  const double gap = 0.3 * std::cbrt(2.0 * grain_liquid(kR));
  force_at_gap(inside, -1e-6 * kR, 0.3);
  force_at_gap(across, -1e-6 * kR, 0.97);  // grain 1 in the next image along x
  const double f_in = force_at_gap(inside, gap, 0.3);
  const double f_across = force_at_gap(across, gap, 0.97);
  ASSERT_EQ(across.bridges().bridges, 1);
  // The branch vectors differ in their last bits (positions near 1 against near 0).
  EXPECT_NEAR(f_across, f_in, 1e-9 * f_in);
  EXPECT_NEAR(f_in, willett(gap, kR, 2.0 * grain_liquid(kR)), 1e-9 * f_in);
}

TEST(Capillary, ABridgeIsKeptThroughRebuildsAndWraps) {
  // Two bridged beads apart (half the rupture distance), both moving at
  // 10 m/s along x: in 60 000 steps of 1 ns they cross the cell (wrapping)
  // and the list is rebuilt many times; the bridge stays, and pulls with the
  // closed form's force at the gap of the moment (the pull brings them
  // together by ~1e-6 m meanwhile, a few per cent of the gap).
  Simulation sim = two_beads(kR, kR);
  force_at_gap(sim, -1e-6 * kR, 0.85);  // forms the bridge
  const double volume = 2.0 * grain_liquid(kR);
  force_at_gap(sim, 0.5 * std::cbrt(volume), 0.85);  // grain 1 at x 0.955: both cross x = 1
  for (Vec3& v : sim.mutable_grains().velocity) v = Vec3(10.0, 0.0, 0.0);
  const long builds = sim.neighbors().builds();
  ASSERT_EQ(sim.run(60000).status, RunStatus::Completed);
  EXPECT_GT(sim.neighbors().builds(), builds + 10);
  for (const Vec3& s : sim.grains().reduced) EXPECT_LT(s.x(), 0.2);  // both wrapped into [0, 1)
  const BridgeSummary b = sim.bridges();
  EXPECT_EQ(b.bridges, 1);
  EXPECT_EQ(b.ruptured, 0);
  EXPECT_EQ(b.lost, 0);
  const Vec3 r = sim.branch(sim.neighbors().pairs()[static_cast<size_t>(sim.bridge_set().pairs()[0])]);
  const double gap = r.norm() - 2.0 * kR;
  EXPECT_GT(gap, 0.4 * std::cbrt(volume));
  EXPECT_NEAR(b.mean_force, willett(gap, kR, volume), 1e-9 * b.mean_force);
}

namespace {

/// A wet, loose, agitated packing: many bridges form and break.
Simulation wet_gas(int threads) {
  Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.5), 500, 0.50, 31, 0.2, 500.0,
                                      test::sheared_shape(), threads);
  sim.set_capillary(liquid(0.01));
  return sim;
}

}  // namespace

TEST(Capillary, LiquidIsConservedThroughManyFormationsAndRuptures) {
  Simulation sim = wet_gas(1);
  double total = 0.0;
  for (const double r : sim.grains().radius)
    total += kContent * 2.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  for (int round = 0; round < 6; ++round) {
    ASSERT_EQ(sim.run(250).status, RunStatus::Completed);
    const BridgeSummary b = sim.bridges();
    // Tolerance 1e-12 relative: sums of about a thousand volumes in double.
    EXPECT_NEAR(b.liquid, total, 1e-12 * total);
    EXPECT_NEAR(b.liquid_in_bridges + b.liquid_on_grains, total, 1e-12 * total);
    long flags = 0;
    for (const auto f : sim.contacts().bridged) flags += f;
    EXPECT_EQ(flags, b.bridges);
    EXPECT_EQ(b.lost, 0);
  }
  const BridgeSummary b = sim.bridges();
  EXPECT_GT(b.formed, 500);
  EXPECT_GT(b.ruptured, 100);
  EXPECT_GT(b.separated, 0);
  EXPECT_GT(sim.neighbors().builds(), 3);
  // Newton's third law holds with the bridges (1e-13 of the summed magnitudes).
  Vec3 sum = Vec3::Zero();
  double scale = 0.0;
  for (const auto& f : sim.grains().force) {
    sum += f;
    scale += f.norm();
  }
  EXPECT_LT(sum.norm(), 1e-13 * scale);
}

TEST(Capillary, SameBitsForAnyThreadCountAndOnResume) {
  Simulation one = wet_gas(1);
  Simulation two = wet_gas(2);
  one.run(600);
  two.run(300);
  Simulation resumed = decode_state(encode_state(two), "memory", 2);
  EXPECT_EQ(resumed.capillary().liquid_content, 0.01);
  resumed.run(300);
  const auto& a = one.grains();
  const auto& b = resumed.grains();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.reduced.data(), b.reduced.data(), a.reduced.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(one.stress().data(), resumed.stress().data(), sizeof(Mat3)), 0);
  EXPECT_EQ(one.contacts().bridged, resumed.contacts().bridged);
  EXPECT_GT(one.bridges().bridges, 0);
}

TEST(Capillary, TheBridgesStressIsTheirPartOfTheTotal) {
  // One pass on the same state wet and dry: the stresses differ by the
  // bridges' part, (1/V) sum f_j (x) r_ij, computed here from the pairs'
  // flags, Willett's closed form and the volumes of the equal split
  // (V_ij = L_i / n_i + L_j / n_j). Tolerance 1e-9 of its norm: the dry
  // simulation's list is built with another skin, so its contact stress is
  // the same sum in another order.
  Simulation wet = wet_gas(1);
  wet.run(200);
  Simulation dry = wet;
  dry.set_capillary(CapillaryParams{});
  const auto pairs = wet.neighbors().pairs();
  const auto& flags = wet.contacts().bridged;
  const Grains& g = wet.grains();
  std::vector<int> n(static_cast<size_t>(g.size()), 0);
  for (size_t p = 0; p < pairs.size(); ++p)
    if (flags[p]) ++n[pairs[p].i], ++n[pairs[p].j];
  Mat3 expected = Mat3::Zero();
  auto liquid_of = [](double r) { return 0.01 * 4.0 / 3.0 * std::numbers::pi * r * r * r; };
  for (size_t p = 0; p < pairs.size(); ++p) {
    if (!flags[p]) continue;
    const NeighborPair& pr = pairs[p];
    const double volume = liquid_of(g.radius[pr.i]) / n[pr.i] + liquid_of(g.radius[pr.j]) / n[pr.j];
    const Vec3 r = wet.branch(pr);
    const double gap = r.norm() - g.radius[pr.i] - g.radius[pr.j];
    if (gap > std::cbrt(volume)) continue;
    const double r_star = 2.0 * g.radius[pr.i] * g.radius[pr.j] / (g.radius[pr.i] + g.radius[pr.j]);
    const double s_plus = 0.5 * std::max(gap, 0.0) * std::sqrt(r_star / volume);
    const double f = 2.0 * std::numbers::pi * r_star * kGamma / (1.0 + 2.1 * s_plus + 10.0 * s_plus * s_plus);
    expected -= (f / r.norm()) * r * r.transpose();
  }
  expected /= wet.cell().volume();
  ASSERT_LT(expected.trace(), 0.0);  // tensile
  wet.compute_forces();
  dry.compute_forces();
  EXPECT_LT((wet.stress() - dry.stress() - expected).norm(), 1e-9 * expected.norm());
  EXPECT_EQ(dry.bridges().bridges, 0);
}

TEST(Capillary, AReplicatedPackingKeepsItsBridges) {
  // replicate() (dynamics/replicate.hpp) copies each pair's bridge: 8 times
  // the bridges, the same capillary stress (intensive; tolerance 1e-12 of its
  // norm, the sum of 8 times the terms in another order).
  Simulation wet = wet_gas(1);
  wet.run(200);
  const Simulation copy = replicate(wet, {2, 2, 2});
  const BridgeSummary a = wet.bridges(), b = copy.bridges();
  ASSERT_GT(a.bridges, 0);
  EXPECT_EQ(b.bridges, 8 * a.bridges);
  EXPECT_EQ(b.separated, 8 * a.separated);
  EXPECT_EQ(copy.capillary().liquid_content, wet.capillary().liquid_content);
  EXPECT_LT((b.stress - a.stress).norm(), 1e-12 * a.stress.norm());
}

TEST(Capillary, AGrainIsHeldToAWallByABridgeOfItsOwnLiquid) {
  // One grain over a floor (a plane at z = 0): no force on approach; once it
  // has touched, Willett's pull with the Derjaguin radius of a sphere on a
  // plane, 2 R, and the grain's whole liquid (its one bridge), toward the
  // floor, the floor feeling the opposite; broken past Lian's distance.
  // Tolerance 1e-13 relative: a few operations from the same numbers.
  const double edge = 10.0 * kGlass.diameter;
  Grains g = Grains::make(kGlass, {kR}, {Vec3(0.5, 0.5, 0.5)});
  IntegrationParams ip;
  ip.time_step = 1e-9;
  ip.skin = 0.1 * kGlass.diameter;
  Simulation sim(kGlass, test::law_of(kGlass, 0.0, 0.0), PeriodicCell(Mat3::Identity() * edge), std::move(g),
                 ip, CellControl{CellDrive::fixed(), CellLaw{}});
  WallSet walls;
  Wall floor;
  floor.name = "floor";
  floor.shape = WallShape::Plane;
  floor.facing = 1.0;
  floor.position = floor.base = 0.1 * edge;
  walls.walls.push_back(floor);
  sim.set_walls(walls);
  sim.set_capillary(liquid());
  const double volume = grain_liquid(kR);
  const double rupture = std::cbrt(volume);
  auto at_gap = [&](double gap) {
    sim.mutable_grains().reduced[0] = Vec3(0.5, 0.5, (0.1 * edge + kR + gap) / edge);
    sim.evaluate_forces();
    return sim.grains().force[0].z();
  };
  EXPECT_EQ(at_gap(0.5 * rupture), 0.0);  // approach: nothing before contact
  EXPECT_GT(at_gap(-1e-6 * kR), 0.0);     // touching: pushed up by the floor, the bridge forms
  EXPECT_EQ(sim.bridges().wall_bridges, 1);
  for (const double f : {0.05, 0.4, 0.95}) {
    const double gap = f * rupture;
    const double pull = -at_gap(gap);
    EXPECT_NEAR(pull, willett(gap, 2.0 * kR, volume), 1e-13 * pull) << f;
    EXPECT_NEAR(sim.walls().walls[0].force.z(), pull, 1e-13 * pull);  // the floor pulled up
    const BridgeSummary b = sim.bridges();
    EXPECT_NEAR(b.liquid_in_bridges + b.liquid_on_grains, b.liquid, 1e-15 * b.liquid);
    EXPECT_NEAR(b.liquid_in_bridges, volume, 1e-15 * volume);
  }
  // Saved and read back with its bridge to the floor.
  const Simulation back = decode_state(encode_state(sim), "memory");
  EXPECT_EQ(back.bridges().wall_bridges, 1);
  EXPECT_EQ(at_gap(rupture * (1.0 + 1e-9)), 0.0);
  EXPECT_EQ(sim.bridges().wall_bridges, 0);
  EXPECT_NEAR(sim.bridges().liquid_on_grains, volume, 1e-15 * volume);
}

TEST(Capillary, ABridgeToAWallTakesTheShareOfTheLiquidItHasNow) {
  // A grain bridged to the floor, then to a second grain: its liquid is
  // shared by its two bridges (V = L / 2 each, MODEL.md section 14), and the
  // floor's pull at a gap is Willett's with that volume; once the grains
  // part beyond rupture, the whole liquid again. Inside a cylinder (the side
  // wall of radius R_c, the grain at a gap from it) the Derjaguin radius is
  // 2 R* of the wall's contact law, R* = sqrt(R_a R), 1/R_a = 1/R - 1/R_c
  // (dynamics/walls.hpp). Tolerance 1e-13 relative: a few operations from the
  // same numbers, computed here from the closed form.
  const double edge = 10.0 * kGlass.diameter, z_floor = 0.1 * edge;
  for (const WallShape shape : {WallShape::Plane, WallShape::Cylinder}) {
    const bool plane = shape == WallShape::Plane;
    Grains g = Grains::make(kGlass, {kR, kR}, {Vec3(0.5, 0.5, 0.5), Vec3(0.9, 0.9, 0.5)});
    IntegrationParams ip;
    ip.time_step = 1e-9;
    ip.skin = 0.1 * kGlass.diameter;
    Simulation sim(kGlass, test::law_of(kGlass, 0.0, 0.0), PeriodicCell(Mat3::Identity() * edge),
                   std::move(g), ip, CellControl{CellDrive::fixed(), CellLaw{}});
    WallSet walls;
    Wall w;
    w.name = plane ? "floor" : "side";
    w.shape = shape;
    w.facing = 1.0;
    w.position = w.base = z_floor;
    w.center_x = w.center_y = 0.5 * edge;
    w.radius = 0.4 * edge;
    walls.walls.push_back(w);
    sim.set_walls(walls);
    sim.set_capillary(liquid());
    const double volume = grain_liquid(kR);
    const double r_a = 1.0 / (1.0 / kR - 1.0 / w.radius), r_star = plane ? kR : std::sqrt(r_a * kR);
    // Grain 0 at `gap` from the wall (over the floor, or on the cylinder's
    // +x side), grain 1 at `pair_gap` from grain 0 across the wall's normal,
    // or (`far`) at the cell's centre, clear of both.
    const double far = -1.0;
    auto pull = [&](double gap, double pair_gap) {
      Grains& gr = sim.mutable_grains();
      const Vec3 x0 = plane ? Vec3(0.5 * edge, 0.5 * edge, z_floor + kR + gap)
                            : Vec3(0.5 * edge + w.radius - kR - gap, 0.5 * edge, 0.5 * edge);
      const Vec3 across = plane ? Vec3::UnitX() : Vec3::UnitZ();
      gr.reduced[0] = x0 / edge;
      gr.reduced[1] =
          pair_gap == far ? Vec3(0.5, 0.5, 0.5) : Vec3((x0 + (2.0 * kR + pair_gap) * across) / edge);
      sim.evaluate_forces();
      return plane ? -sim.grains().force[0].z() : sim.grains().force[0].x();
    };
    pull(-1e-6 * kR, far);  // touching the wall: its bridge forms
    EXPECT_EQ(sim.bridges().wall_bridges, 1) << w.name;
    const double gap = 0.3 * std::cbrt(volume);
    EXPECT_NEAR(pull(gap, far), willett(gap, 2.0 * r_star, volume),
                1e-13 * willett(gap, 2.0 * r_star, volume))
        << w.name;
    pull(gap, -1e-6 * kR);  // the grains touch: their bridge forms, each grain's liquid in two
    EXPECT_EQ(sim.bridges().bridges, 1) << w.name;
    const double shared = willett(gap, 2.0 * r_star, 0.5 * volume);
    EXPECT_NEAR(pull(gap, 0.5 * std::cbrt(volume)), shared, 1e-13 * shared) << w.name;
    pull(gap, far);  // parted beyond rupture: the whole liquid back in the wall's bridge
    EXPECT_EQ(sim.bridges().bridges, 0) << w.name;
    EXPECT_NEAR(pull(gap, far), willett(gap, 2.0 * r_star, volume),
                1e-13 * willett(gap, 2.0 * r_star, volume))
        << w.name;
  }
}

TEST(Capillary, WetGrainsOnAFloorKeepTheirLiquidAndTheirBitsWithAnyThreads) {
  // An agitated wet gas falling on a floor under gravity (20 000 steps of
  // 2 ns, 1 m/s down: the lowest tenth of a diameter reaches the floor):
  // bridges between grains and with the floor form and break; the liquid is conserved (1e-12:
  // sums of ~1000 volumes) and the bits do not depend on the threads.
  auto make = [](int threads) {
    Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.5), 500, 0.50, 41, 0.2, 500.0,
                                        Mat3::Identity(), threads);
    for (Vec3& v : sim.mutable_grains().velocity) v.z() -= 1.0;  // falling onto the floor
    double z_min = 1e300;
    for (const Vec3& s : sim.grains().reduced) z_min = std::min(z_min, s.z());
    WallSet walls;
    Wall floor;
    floor.name = "floor";
    floor.shape = WallShape::Plane;
    floor.facing = 1.0;
    floor.position = floor.base = z_min * sim.cell().matrix()(2, 2) - 0.5 * kGlass.diameter;
    walls.walls.push_back(floor);
    walls.gravity = Vec3(0.0, 0.0, -200.0);
    sim.set_walls(walls);
    sim.set_capillary(liquid(0.01));
    return sim;
  };
  Simulation one = make(1), two = make(2);
  ASSERT_EQ(one.run(20000).status, RunStatus::Completed);
  ASSERT_EQ(two.run(20000).status, RunStatus::Completed);
  const BridgeSummary b = one.bridges();
  EXPECT_GT(b.wall_bridges, 0);
  EXPECT_GT(b.bridges, 0);
  EXPECT_NEAR(b.liquid_in_bridges + b.liquid_on_grains, b.liquid, 1e-12 * b.liquid);
  EXPECT_EQ(std::memcmp(one.grains().reduced.data(), two.grains().reduced.data(),
                        one.grains().reduced.size() * sizeof(Vec3)),
            0);
  EXPECT_EQ(one.walls().contacts[0].bridged, two.walls().contacts[0].bridged);
  EXPECT_EQ(std::memcmp(one.walls().walls[0].force.data(), two.walls().walls[0].force.data(), sizeof(Vec3)),
            0);
}

}  // namespace packwave_test_capillary
