// Grain-wall contacts and gravity against closed forms (../shared/MODEL.md,
// section 10; dynamics/walls.hpp): a sphere resting on a plane and against the
// cylinder, a column of frictionless spheres on the floor, a dropped sphere's
// height without damping and its restitution with damping (against an
// independent integration of the contact's equation of motion), and the bits
// of a walled run: saved and resumed, with one or two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "core/errors.hpp"
#include "core/rng.hpp"
#include "io/state_file.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_walls {
using namespace packwave;

namespace {

const Material kGlass = test::glass();
const double kR = 0.5 * kGlass.diameter;

/// Grains at Cartesian positions x in a fixed box of edges `box`.
Simulation walled(const std::vector<Vec3>& x, const std::vector<double>& radii, const Vec3& box,
                  WallSet walls, double mu, double zeta, double dt, int threads = 1) {
  const Mat3 h = box.asDiagonal();
  std::vector<Vec3> s;
  for (const Vec3& p : x) s.push_back(h.inverse() * p);
  IntegrationParams ip;
  ip.time_step = dt;
  ip.skin = 0.1 * kGlass.diameter;
  Simulation sim(kGlass, test::law_of(kGlass, mu, zeta), PeriodicCell(h), Grains::make(kGlass, radii, s), ip,
                 CellControl{CellDrive::fixed(), CellLaw{}}, threads);
  sim.set_walls(std::move(walls));
  sim.compute_forces();
  return sim;
}

Wall floor_at(double z, double mu, double zeta) {
  Wall w;
  w.name = "floor";
  w.shape = WallShape::Plane;
  w.facing = 1.0;
  w.position = w.base = z;
  w.material.friction = mu;
  w.material.damping_ratio = zeta;
  return w;
}

/// E* of glass against duralumin, from MODEL.md s.10 written out here.
double e_star(const WallMaterial& w) {
  const double ng = kGlass.poisson_ratio;
  return 1.0 /
         ((1 - ng * ng) / kGlass.young_modulus + (1 - w.poisson_ratio * w.poisson_ratio) / w.young_modulus);
}

/// Hertz's overlap under a force f against a body of reduced radius r_star:
/// f = (4/3) E* sqrt(R*) h^(3/2).
double hertz_overlap(double f, double r_star, double es) {
  return std::pow(3.0 * f / (4.0 * es * std::sqrt(r_star)), 2.0 / 3.0);
}

}  // namespace

TEST(WallLaw, SameMaterialIsThePairLaw) {
  // A wall of the grains' own material: 2 E* = E~ and K_T / K_N = 2 (1 - nu) / (2 - nu).
  WallMaterial glass_wall{kGlass.young_modulus, kGlass.poisson_ratio, 0.3, 0.98};
  const HertzMindlinParams law = wall_law(kGlass, glass_wall, LeverArm::ContactPoint);
  const HertzMindlinParams pair = test::law_of(kGlass, 0.3, 0.98);
  EXPECT_NEAR(law.plane_strain_modulus / pair.plane_strain_modulus, 1.0, 1e-14);
  EXPECT_NEAR(law.tangential_ratio() / pair.tangential_ratio(), 1.0, 1e-14);
}

TEST(WallLaw, TwoMaterialsGiveTheGeneralModuli) {
  // K_T / K_N = 8 G* c / (2 E* c) = 4 G* / E* with 1/G* = (2 - nu_g)/G_g + (2 - nu_w)/G_w.
  const WallMaterial dural;
  const HertzMindlinParams law = wall_law(kGlass, dural, LeverArm::ContactPoint);
  const double gg = kGlass.young_modulus / (2 * (1 + kGlass.poisson_ratio));
  const double gw = dural.young_modulus / (2 * (1 + dural.poisson_ratio));
  const double g_star = 1.0 / ((2 - kGlass.poisson_ratio) / gg + (2 - dural.poisson_ratio) / gw);
  EXPECT_NEAR(law.plane_strain_modulus / (2 * e_star(dural)), 1.0, 1e-14);
  EXPECT_NEAR(law.tangential_ratio() / (4 * g_star / e_star(dural)), 1.0, 1e-12);
  EXPECT_NEAR(law.friction, dural.friction, 0.0);
}

TEST(Walls, SphereRestingOnAPlaneHasHertzsOverlapUnderItsWeight) {
  // At rest, F_N^e(h) = m g exactly; the residual motion after 40 damped
  // oscillation periods leaves a relative error far below the 1e-6 asked.
  WallSet set;
  set.walls.push_back(floor_at(2 * kR, 0.3, 0.98));
  set.gravity = Vec3(0, 0, -9.81);
  const Vec3 box(6 * kR, 6 * kR, 8 * kR);
  Simulation sim = walled({Vec3(3 * kR, 3 * kR, 3 * kR)}, {kR}, box, set, 0.3, 0.98, 1e-7);
  sim.run(60000);
  const double h = kR - (sim.cell().matrix() * sim.grains().reduced[0]).z() + 2 * kR;
  const double m = sim.grains().mass[0];
  const double expected = hertz_overlap(m * 9.81, kR, e_star(WallMaterial{}));
  EXPECT_NEAR(h / expected, 1.0, 1e-6);
  EXPECT_NEAR(sim.walls().walls[0].force.z() / (-m * 9.81), 1.0, 1e-9);
}

TEST(Walls, SpherePressedOnTheCylinderHasTheOverlapOfItsEquivalentRadius) {
  // A lateral force m g_x against the cylinder's inside: R* = sqrt(R_a R_b),
  // 1/R_a = 1/R - 1/R_c, R_b = R (MODEL.md s.10).
  const double rc = 5 * kR;
  WallSet set;
  Wall side;
  side.name = "side";
  side.shape = WallShape::Cylinder;
  side.center_x = 6 * kR;
  side.center_y = 6 * kR;
  side.radius = rc;
  set.walls.push_back(side);
  set.gravity = Vec3(9.81, 0, 0);
  const Vec3 box(12 * kR, 12 * kR, 6 * kR);
  Simulation sim = walled({Vec3(6 * kR + rc - kR, 6 * kR, 3 * kR)}, {kR}, box, set, 0.3, 0.98, 1e-7);
  sim.run(60000);
  const Vec3 x = sim.cell().matrix() * sim.grains().reduced[0];
  const double h = kR - (rc - (x.x() - 6 * kR));
  const double ra = 1.0 / (1.0 / kR - 1.0 / rc);
  const double r_star = std::sqrt(ra * kR);
  const double m = sim.grains().mass[0];
  EXPECT_NEAR(h / hertz_overlap(m * 9.81, r_star, e_star(WallMaterial{})), 1.0, 1e-6);
  // and not that of a plane: the two differ by (R / R*)^(1/3) - 1, 3.8 % here.
  EXPECT_GT(std::abs(h / hertz_overlap(m * 9.81, kR, e_star(WallMaterial{})) - 1.0), 0.03);
}

TEST(Walls, ColumnOfFrictionlessSpheresCarriesTheWeightAbove) {
  // Each contact of a column of n equal spheres carries the weight of the
  // spheres above it, the floor all n: statics, exact at rest (1e-6 leaves
  // the residual motion of the damped settling).
  const int n = 10;
  WallSet set;
  set.walls.push_back(floor_at(2 * kR, 0.0, 0.98));
  set.gravity = Vec3(0, 0, -9.81);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int k = 0; k < n; ++k) {
    x.emplace_back(2 * kR, 2 * kR, 3 * kR + 2 * kR * k);
    r.push_back(kR);
  }
  Simulation sim = walled(x, r, Vec3(4 * kR, 4 * kR, 2 * kR * (n + 4)), set, 0.0, 0.98, 1e-7);
  sim.run(100000);
  const double w = sim.grains().mass[0] * 9.81;
  EXPECT_NEAR(sim.walls().contacts[0].normal_force[0] / (n * w), 1.0, 1e-6);
  const auto pairs = sim.neighbors().pairs();
  int checked = 0;
  for (size_t p = 0; p < pairs.size(); ++p) {
    if (!sim.contacts().touching[p]) continue;
    const Index lower = std::min(pairs[p].i, pairs[p].j);
    EXPECT_EQ(std::abs(pairs[p].j - pairs[p].i), 1);
    EXPECT_NEAR(sim.contacts().normal_force[p] / ((n - 1 - lower) * w), 1.0, 1e-6)
        << "contact above " << lower;
    ++checked;
  }
  EXPECT_EQ(checked, n - 1);
}

TEST(Walls, UndampedDropReturnsToItsHeight) {
  // Without damping the impact is elastic: the grain comes back to the height
  // it fell from; velocity Verlet's energy error over the impact is of order
  // (dt / t_c)^2, about 1e-4 at dt = t_c / 100: 1e-3 of the fall allowed.
  WallSet set;
  set.walls.push_back(floor_at(2 * kR, 0.3, 0.0));
  set.gravity = Vec3(0, 0, -9.81);
  const double z0 = 3 * kR + 0.2 * kR;  // 0.2 R above the floor
  Simulation sim =
      walled({Vec3(3 * kR, 3 * kR, z0)}, {kR}, Vec3(6 * kR, 6 * kR, 8 * kR), set, 0.3, 0.0, 2e-8);
  // The fall takes sqrt(2 * 0.2 R / g) = 1.9 ms; follow it down and up again.
  double top_after = 0.0;
  bool touched = false, left = false;
  RunObserver watch{1, [&](const Simulation& s) {
                      const double z = (s.cell().matrix() * s.grains().reduced[0]).z();
                      const bool touching = s.walls().contacts[0].touching[0];
                      touched = touched || touching;
                      left = left || (touched && !touching);
                      if (left) top_after = std::max(top_after, z);
                      return !(left && s.grains().velocity[0].z() < 0.0);
                    }};
  sim.run(400000, &watch);
  ASSERT_TRUE(left);
  EXPECT_NEAR((top_after - (z0 - 0.2 * kR)) / (0.2 * kR), 1.0, 1e-3);
}

namespace {

/// Independent reference: the normal impact of a sphere on a rigid-backed
/// plane as the ODE m h'' = -(4/3) E* sqrt(R) h^(3/2) - 2 zeta sqrt(m K_N) h',
/// K_N = 2 E* sqrt(R h), the force never attractive, integrated by RK4 with
/// 2e5 steps per contact time: the rebound speed over the impact speed.
double restitution_reference(double m, double r, double es, double zeta, double v0) {
  auto accel = [&](double h, double v) {
    if (h <= 0.0) return 0.0;
    const double fe = (4.0 / 3.0) * es * std::sqrt(r) * std::pow(h, 1.5);
    const double alpha = 2.0 * zeta * std::sqrt(m * 2.0 * es * std::sqrt(r * h));
    return -std::max(0.0, fe + alpha * v) / m;
  };
  const double tc = 3.0 * std::pow(m * m / (r * es * es * v0), 0.2);
  const double dt = tc / 2e5;
  double h = 0.0, v = v0;
  for (long s = 0; s < 4000000; ++s) {
    const double k1h = v, k1v = accel(h, v);
    const double k2h = v + 0.5 * dt * k1v, k2v = accel(h + 0.5 * dt * k1h, v + 0.5 * dt * k1v);
    const double k3h = v + 0.5 * dt * k2v, k3v = accel(h + 0.5 * dt * k2h, v + 0.5 * dt * k2v);
    const double k4h = v + dt * k3v, k4v = accel(h + dt * k3h, v + dt * k3v);
    h += dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (v < 0.0 && (h <= 0.0 || accel(h, v) == 0.0)) return -v / v0;
  }
  return -1.0;
}

}  // namespace

TEST(Walls, DampedImpactHasTheRestitutionOfTheContactModel) {
  // No gravity: a grain thrown at the floor at 0.1 m/s leaves it at e v0;
  // e against the independent integration, within 0.3 % (the step is
  // t_c / 100 here: velocity Verlet's error on the rebound speed is of order
  // (dt / t_c)^2 plus the half step at which the contact opens, 1e-3 or less).
  for (const double zeta : {0.1, 0.5}) {
    WallSet set;
    set.walls.push_back(floor_at(2 * kR, 0.3, zeta));
    Simulation sim = walled({Vec3(3 * kR, 3 * kR, 3 * kR + 0.001 * kR)}, {kR}, Vec3(6 * kR, 6 * kR, 8 * kR),
                            set, 0.3, zeta, 1e-8);
    sim.mutable_grains().velocity[0] = Vec3(0, 0, -0.1);
    bool touched = false;
    RunObserver watch{1, [&](const Simulation& s) {
                        if (s.walls().contacts[0].touching[0]) touched = true;
                        return !(touched && !s.walls().contacts[0].touching[0]);
                      }};
    sim.run(100000, &watch);
    ASSERT_TRUE(touched);
    const double e = sim.grains().velocity[0].z() / 0.1;
    const double ref = restitution_reference(sim.grains().mass[0], kR, e_star(WallMaterial{}), zeta, 0.1);
    ASSERT_GT(ref, 0.0);
    EXPECT_NEAR(e / ref, 1.0, 3e-3) << "zeta " << zeta;
    EXPECT_LT(ref, 1.0);
  }
}

namespace {

/// A few hundred grains falling in a cylinder onto a floor, a piston above
/// under a stress: every kind of wall, gravity, frictional grains.
Simulation falling_in_a_cylinder(int threads) {
  const double rc = 6 * kR;
  const Vec3 box(14 * kR, 14 * kR, 40 * kR);
  WallSet set;
  set.walls.push_back(floor_at(2 * kR, 0.3, 0.5));
  Wall side;
  side.name = "side";
  side.shape = WallShape::Cylinder;
  side.center_x = side.center_y = 7 * kR;
  side.radius = rc;
  set.walls.push_back(side);
  Wall piston = floor_at(36 * kR, 0.3, 0.5);
  piston.name = "piston";
  piston.facing = -1.0;
  piston.drive = WallDrive::Stress;
  piston.area = std::numbers::pi * rc * rc;
  piston.target_stress = 50.0;
  piston.mass = 1e-6;
  piston.damping_rate = 1e3;
  set.walls.push_back(piston);
  set.gravity = Vec3(0, 0, -9.81);
  set.gravity_ramp = 1e-5;
  std::vector<Vec3> x;
  std::vector<double> r;
  std::uint64_t draw = 0;
  auto uniform = [&draw] { return random_uniform(7, RngStream::Test, draw++, 0); };
  // 14 layers of the 21 sites of a square grid of pitch 2.1 R that keep a gap to the side.
  for (int k = 0; k < 14; ++k)
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j) {
        if (i * i + j * j > 5) continue;
        x.emplace_back(7 * kR + 2.1 * kR * i, 7 * kR + 2.1 * kR * j, 4 * kR + 2.1 * kR * k);
        r.push_back(kR * (0.85 + 0.15 * uniform()));
      }
  Simulation sim = walled(x, r, box, set, 0.3, 0.5, 5e-8, threads);
  for (Index k = 0; k < sim.grains().size(); ++k)
    sim.mutable_grains().velocity[k] =
        Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 0.4 - Vec3(0, 0, 0.5);
  return sim;
}

void expect_same_bits(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.grains().size(), b.grains().size());
  const size_t n = a.grains().reduced.size() * sizeof(Vec3);
  EXPECT_EQ(std::memcmp(a.grains().reduced.data(), b.grains().reduced.data(), n), 0);
  EXPECT_EQ(std::memcmp(a.grains().velocity.data(), b.grains().velocity.data(), n), 0);
  for (size_t w = 0; w < a.walls().walls.size(); ++w) {
    EXPECT_EQ(a.walls().walls[w].position, b.walls().walls[w].position);
    EXPECT_EQ(a.walls().walls[w].force, b.walls().walls[w].force);
  }
}

}  // namespace

TEST(Walls, SameBitsWithOneOrTwoThreads) {
  Simulation one = falling_in_a_cylinder(1);
  Simulation two = falling_in_a_cylinder(2);
  one.run(8000);
  two.run(8000);
  ASSERT_GT(one.walls().contacts[1].touching.size(), 0u);
  expect_same_bits(one, two);
}

TEST(Walls, SavedAndResumedRunRepeatsTheBits) {
  Simulation sim = falling_in_a_cylinder(1);
  sim.run(4000);
  Simulation resumed = decode_state(encode_state(sim), "walls.pwstate", 1);
  ASSERT_EQ(resumed.walls().walls.size(), 3u);
  EXPECT_EQ(resumed.walls().walls[2].drive, WallDrive::Stress);
  sim.run(4000);
  resumed.run(4000);
  expect_same_bits(sim, resumed);
  int touching = 0;
  for (const auto& c : sim.walls().contacts)
    for (auto t : c.touching) touching += t;
  EXPECT_GT(touching, 0);
}

TEST(Walls, StateWithAWallInsideAGrainIsRefused) {
  // io/state_validation.cpp: a state whose wall starts inside a grain (its
  // overlap beyond validation.max_overlap of the radius, or the centre past the
  // wall) is bad input, named by the wall and the grain; the state as made is not.
  Simulation sim = falling_in_a_cylinder(1);
  EXPECT_NO_THROW((void)decode_state(encode_state(sim), "ok.pwstate", 1));
  WallSet set = sim.walls();
  set.walls[0].position = set.walls[0].base = 4.5 * kR;  // the floor through the lowest layer's centres
  sim.set_walls(std::move(set));
  try {
    (void)decode_state(encode_state(sim), "inside.pwstate", 1);
    ADD_FAILURE() << "a floor through the grains was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("inside.pwstate: wall 'floor' starts inside grain"), std::string::npos) << what;
  }
}

TEST(Walls, TheScreeningOfTheGrainsKeepsEveryContactWithItsBits) {
  // add_body_forces tells most grains apart from each wall before wall_gap,
  // and runs the law on the others in lanes (dynamics/walls.cpp). Against
  // every grain put through wall_gap and the scalar law, as it was before
  // (written out here): grains near each
  // wall at gaps of -1e-3 r to +1e-3 r, at the cylinder's screening bound
  // (axis distance R_c - r times 1 -+ 1e-12 and -+ 1e-9) and anywhere inside,
  // some with a contact at the last pass that has now opened. The same
  // forces, torques, histories, flags, counts and reactions, bit for bit.
  const double rc = 8 * kR, height = 12 * kR, cx = 9 * kR, cy = 9 * kR;
  WallSet set;
  set.walls.push_back(floor_at(kR, 0.3, 0.5));
  Wall top = floor_at(kR + height, 0.3, 0.5);
  top.name = "piston";
  top.facing = -1.0;
  set.walls.push_back(top);
  Wall side;
  side.name = "side";
  side.shape = WallShape::Cylinder;
  side.center_x = cx;
  side.center_y = cy;
  side.radius = rc;
  side.material.friction = 0.3;
  side.material.damping_ratio = 0.5;
  set.walls.push_back(side);
  const int n = 600;
  std::vector<Vec3> x;
  std::vector<double> radii;
  auto u = [](int k, int c) { return random_uniform(7, RngStream::Test, static_cast<std::uint64_t>(c), k); };
  for (int k = 0; k < n; ++k) {
    const double r = kR * (0.8 + 0.4 * u(k, 0));
    const double phi = 2 * std::numbers::pi * u(k, 1);
    const double gap = r * 1e-3 * (2 * u(k, 2) - 1);
    double rho = (rc - 2 * r) * std::sqrt(u(k, 3));
    double z = kR + r + (height - 2 * r) * u(k, 4);
    switch (k % 6) {
      case 0:
        z = kR + r + gap;
        break;  // at the floor
      case 1:
        z = kR + height - r - gap;
        break;  // at the piston
      case 2:
        rho = rc - r - gap;
        break;   // at the side
      case 3: {  // at the side's screening bound
        const double eps[4] = {-1e-12, 1e-12, -1e-9, 1e-9};
        rho = (rc - r) * (1 + eps[(k / 6) % 4]);
        break;
      }
      default:
        break;  // inside
    }
    x.emplace_back(cx + rho * std::cos(phi), cy + rho * std::sin(phi), z);
    radii.push_back(r);
  }
  const Vec3 box(18 * kR, 18 * kR, 14 * kR);
  Simulation sim = walled(x, radii, box, set, 0.3, 0.5, 1e-8);
  Grains g = sim.grains();
  for (int k = 0; k < n; ++k) {
    g.velocity[k] = Vec3(u(k, 5) - 0.5, u(k, 6) - 0.5, u(k, 7) - 0.5) * 1e-2;
    g.omega[k] = Vec3(u(k, 8) - 0.5, u(k, 9) - 0.5, u(k, 10) - 0.5) * 10.0;
    g.force[k] = g.torque[k] = Vec3::Zero();
  }
  std::vector<WallContacts> contacts = sim.walls().contacts;
  for (WallContacts& c : contacts)  // contacts of the last pass, some now open
    for (int k = 0; k < n; k += 5) {
      c.touching[k] = 1;
      c.history[k] = {Vec3(1e-4, -2e-4, 3e-5), 1e3};
      c.normal_force[k] = 1e-3;
    }
  std::vector<HertzMindlinParams> laws;
  for (const Wall& w : set.walls) laws.push_back(wall_law(kGlass, w.material, LeverArm::ContactPoint));
  const BodyForceInput in{&sim.walls(), laws.data(), 1e-8, Vec3::Zero()};
  Grains ref = g;
  std::vector<WallContacts> ref_contacts = contacts;
  std::vector<std::uint16_t> counts(n, 0), ref_counts(n, 0);
  std::vector<Vec3> reaction(3, Vec3::Zero()), ref_reaction(3, Vec3::Zero());
  add_body_forces(in, 0, n, x.data(), g, contacts, counts.data(), reaction.data());
  long touching = 0;
  for (size_t w = 0; w < set.walls.size(); ++w) {
    const Wall& wall = sim.walls().walls[w];
    WallContacts& c = ref_contacts[w];
    for (int k = 0; k < n; ++k) {
      const WallGap at = wall_gap(wall, x[k], radii[k]);
      if (!at.touching) {
        c.touching[k] = 0;
        c.history[k] = {};
        c.normal_force[k] = 0.0;
        continue;
      }
      ++touching;
      const LawInput<double> li{lanes_of(at.branch),
                                lanes_of(Vec3(-ref.velocity[k])),
                                lanes_of(ref.omega[k]),
                                Vec3T<double>{0.0, 0.0, 0.0},
                                radii[k],
                                0.0,
                                at.reduced_radius,
                                ref.mass[k],
                                lanes_of(c.history[k].tangential_force),
                                c.history[k].tangential_stiffness};
      const LawOutput<double> res = hertz_mindlin_touching(laws[w], li, 1e-8);
      ref.force[k] += vec_of(res.force_on_i);
      ref.torque[k] += vec_of(res.torque_i);
      ref_reaction[w] -= vec_of(res.force_on_i);
      c.history[k] = {vec_of(res.tangential_force), res.tangential_stiffness};
      c.normal_force[k] = res.normal_total;
      c.touching[k] = 1;
      ++ref_counts[k];
    }
  }
  EXPECT_GT(touching, n / 6);  // the walls' grains at negative gaps, and some at the bound
  EXPECT_EQ(std::memcmp(g.force.data(), ref.force.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(g.torque.data(), ref.torque.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(counts, ref_counts);
  EXPECT_EQ(std::memcmp(reaction.data(), ref_reaction.data(), 3 * sizeof(Vec3)), 0);
  for (size_t w = 0; w < set.walls.size(); ++w) {
    EXPECT_EQ(contacts[w].touching, ref_contacts[w].touching) << w;
    EXPECT_EQ(contacts[w].normal_force, ref_contacts[w].normal_force) << w;
    EXPECT_EQ(
        std::memcmp(contacts[w].history.data(), ref_contacts[w].history.data(), n * sizeof(ContactHistory)),
        0)
        << w;
  }
}

}  // namespace packwave_test_walls
