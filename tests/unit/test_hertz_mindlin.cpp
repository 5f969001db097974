// Unit tests of the contact law alone (docs/physics.md, section 2), against analytic
// results. The law is driven by imposed kinematics: the branch vector sets the
// overlap h, the relative velocity sets the tangential displacement increments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_hertz_mindlin {
using namespace packwave;

namespace {

const Material kGlass = test::glass();
constexpr double kR = 0.175e-3;  // radius of both grains [m]

PairKinematics pair_along_z(double h, const Vec3& rel_velocity) {
  PairKinematics k;
  k.branch = Vec3(0, 0, 2 * kR - h);
  k.relative_velocity = rel_velocity;
  k.omega_i = Vec3::Zero();
  k.omega_j = Vec3::Zero();
  k.radius_i = kR;
  k.radius_j = kR;
  k.reduced_mass = 0.5 * kGlass.sphere_mass(kR);
  return k;
}

}  // namespace

TEST(HertzMindlin, NormalForceMatchesEqualSphereForm) {
  // docs/physics.md: for equal spheres F_N^e = (E~ sqrt(a) / 3) h^(3/2). Same formula
  // written two ways: agreement to rounding (1e-14 relative); through the law,
  // h = 2R - |r| loses about eps a / h of relative precision, so 1e-15 a / h.
  const auto law = test::law_of(kGlass, 0.3, 0.0);
  const double a = 2 * kR;
  for (double h : {1e-9, 1e-7, 3e-6}) {
    const double expected = law.plane_strain_modulus * std::sqrt(a) / 3.0 * std::pow(h, 1.5);
    EXPECT_NEAR(law.normal_force(0.25 * a, h), expected, 1e-14 * expected);
    const ContactResult c = hertz_mindlin(law, pair_along_z(h, Vec3::Zero()), {}, 1e-9);
    EXPECT_NEAR(c.normal_elastic, expected, 1e-15 * (a / h) * expected);
    EXPECT_NEAR(law.overlap_for_force(0.25 * a, expected), h, 1e-12 * h);
  }
}

TEST(HertzMindlin, NormalStiffnessIsTheDerivativeOfTheForce) {
  // K_N = dF_N/dh; central difference with step 1e-4 h has relative error
  // ~ (1e-4)^2 / 8 ~ 1e-9, so 1e-7 is a safe bound.
  const auto law = test::law_of(kGlass, 0.3, 0.0);
  const double rs = 0.5 * kR;
  for (double h : {1e-8, 1e-6}) {
    const double dh = 1e-4 * h;
    const double fd = (law.normal_force(rs, h + dh) - law.normal_force(rs, h - dh)) / (2 * dh);
    EXPECT_NEAR(law.normal_stiffness(rs, h), fd, 1e-7 * fd);
  }
}

TEST(HertzMindlin, TangentialLoadingFollowsMindlinThenCoulomb) {
  // At fixed overlap, a constant tangential velocity gives F_T = K_T u with
  // K_T = 2 (1 - nu) / (2 - nu) K_N until |F_T| = mu F_N^e, then sliding at the bound.
  const double mu = 0.3;
  const auto law = test::law_of(kGlass, mu, 0.0);
  const double h = 1e-6, dt = 1e-9, v = 1e-2;  // du = 1e-11 m per step; slides at u ~ 0.24 h
  const double kn = law.normal_stiffness(0.5 * kR, h);
  const double kt = 2 * (1 - 0.3) / (2 - 0.3) * kn;
  const double bound = mu * law.normal_force(0.5 * kR, h);
  ContactHistory hist;
  int slid_at = -1;
  for (int s = 1; s <= 200000 && slid_at < 0; ++s) {
    const ContactResult c = hertz_mindlin(law, pair_along_z(h, Vec3(v, 0, 0)), hist, dt);
    hist = c.history;
    const double u = s * v * dt;
    if (!c.sliding) {
      // Elastic: the sum of s equal increments; rounding only (1e-10 relative).
      EXPECT_NEAR(c.history.tangential_force.x(), kt * u, 1e-10 * kt * u);
    } else {
      slid_at = s;
      EXPECT_NEAR(c.history.tangential_force.norm(), bound, 1e-12 * bound);
      EXPECT_GE(kt * u, bound * (1 - 1e-9));  // sliding starts once K_T u reaches the bound
      EXPECT_LT(kt * (u - v * dt), bound);
    }
    // Force on i is along +x: j moving +x drags i along.
    EXPECT_GT(c.force_on_i.x(), 0.0);
  }
  ASSERT_GT(slid_at, 0) << "the contact never slid";
  // Further sliding keeps the force at the Coulomb bound.
  for (int s = 0; s < 100; ++s) hist = hertz_mindlin(law, pair_along_z(h, Vec3(v, 0, 0)), hist, dt).history;
  EXPECT_NEAR(hist.tangential_force.norm(), bound, 1e-12 * bound);
}

namespace {

// Cycle: tangential displacement u1 at overlap h1, normal unloading to h2 at
// fixed u, tangential return to u = 0, normal reloading to h1; trapezoidal
// work done on the contact, 1e4 steps per leg.
struct LoadingCycle {
  double k1 = 0.0, k2 = 0.0, u1 = 0.0;              // K_T(h1), K_T(h2) [N/m], [m]
  double loaded = 0.0, unloaded = 0.0, back = 0.0;  // F_T.x after legs 1, 2, 3 [N]
  double work = 0.0;                                // [J]
};
LoadingCycle loading_cycle(TangentialUnloading unloading) {
  auto law = test::law_of(kGlass, 10.0, 0.0);  // no sliding in this cycle
  law.tangential_unloading = unloading;
  const double h1 = 2e-6, h2 = 1e-6, u1 = 2e-8, dt = 1e-9;
  const int steps = 10000;
  ContactHistory hist = hertz_mindlin(law, pair_along_z(h1, Vec3::Zero()), {}, dt).history;
  LoadingCycle c;
  c.u1 = u1;
  double h = h1;
  auto advance = [&](double dh, double du) {
    const Vec3 f_before = hist.tangential_force;
    const double fn_before = law.normal_force(0.5 * kR, h);
    h += dh;
    const ContactResult r = hertz_mindlin(law, pair_along_z(h, Vec3(du / dt, 0, -dh / dt)), hist, dt);
    hist = r.history;
    // The agent moves j by (du, 0, -dh): against -F_T tangentially, against F_N normally.
    c.work +=
        0.5 * (f_before.x() + hist.tangential_force.x()) * du + 0.5 * (fn_before + r.normal_elastic) * dh;
  };
  for (int s = 0; s < steps; ++s) advance(0.0, u1 / steps);
  c.loaded = hist.tangential_force.x();
  for (int s = 0; s < steps; ++s) advance((h2 - h1) / steps, 0.0);
  c.unloaded = hist.tangential_force.x();
  for (int s = 0; s < steps; ++s) advance(0.0, -u1 / steps);
  c.back = hist.tangential_force.x();
  for (int s = 0; s < steps; ++s) advance((h1 - h2) / steps, 0.0);
  c.k1 = law.tangential_ratio() * law.normal_stiffness(0.5 * kR, h1);
  c.k2 = law.tangential_ratio() * law.normal_stiffness(0.5 * kR, h2);
  return c;
}

}  // namespace

TEST(HertzMindlin, NoEnergyIsCreatedOverALoadingCycle) {
  // With the rescaling F_T *= K_T(h2)/K_T(h1) on unloading (step 2), the work
  // done on the contact over the cycle is W = (K_T(h1) - K_T(h2)) u1^2 / 2 >=
  // 0 (the energy stored in the spring is released in proportion); without
  // it, the contact would return more work than it received. Trapezoidal work
  // with 4e4 steps: 1e-3.
  const LoadingCycle c = loading_cycle(TangentialUnloading::Rescaled);
  // The rescaling compounds step by step into exactly K_T(h2)/K_T(h1).
  EXPECT_NEAR(c.unloaded, c.loaded * c.k2 / c.k1, 1e-9 * c.loaded);
  EXPECT_NEAR(c.back, 0.0, 1e-9 * c.loaded);  // no residual force
  const double expected = 0.5 * (c.k1 - c.k2) * c.u1 * c.u1;
  EXPECT_GT(c.work, 0.0);
  EXPECT_NEAR(c.work, expected, 1e-3 * expected);
}

TEST(HertzMindlin, KeptTangentialForceCreatesEnergyOnUnloading) {
  // contact.tangential_unloading = "kept", the diagnostic without step 2: F_T
  // stays K_T(h1) u1 through the normal unloading, the return at K_T(h2)
  // leaves (K_T(h1) - K_T(h2)) u1, and the cycle gives back what the rescaled
  // law keeps: W = -(K_T(h1) - K_T(h2)) u1^2 / 2 (same steps and tolerance).
  const LoadingCycle c = loading_cycle(TangentialUnloading::Kept);
  EXPECT_NEAR(c.loaded, c.k1 * c.u1, 1e-9 * c.loaded);
  EXPECT_NEAR(c.unloaded, c.loaded, 1e-12 * c.loaded);
  EXPECT_NEAR(c.back, (c.k1 - c.k2) * c.u1, 1e-6 * c.loaded);
  const double expected = -0.5 * (c.k1 - c.k2) * c.u1 * c.u1;
  EXPECT_NEAR(c.work, expected, 1e-3 * std::abs(expected));
}

namespace {

// Rotate a loaded pair rigidly by pi/2 about the y axis (perpendicular to the
// normal), in `steps` steps, and return F_T in the pair's frame relative to its
// initial value (rotated back).
Vec3 rigid_rotation_drift(LeverArm lever, double& ft0_norm) {
  auto law = test::law_of(kGlass, 0.3, 0.0);
  law.lever_arm = lever;
  const double h = 1e-6, dt = 1e-9;
  ContactHistory hist;
  for (int s = 0; s < 2000; ++s)
    hist = hertz_mindlin(law, pair_along_z(h, Vec3(1e-3, 0, 0)), hist, dt).history;
  const Vec3 ft0 = hist.tangential_force;
  ft0_norm = ft0.norm();
  const int steps = 20000;
  const double omega = (std::numbers::pi / 2) / (steps * dt);
  const Vec3 spin(0, omega, 0);
  Eigen::AngleAxisd rot(0.0, Vec3::UnitY());
  for (int s = 1; s <= steps; ++s) {
    rot = Eigen::AngleAxisd(s * omega * dt, Vec3::UnitY());
    PairKinematics k = pair_along_z(h, Vec3::Zero());
    k.branch = rot * k.branch;
    k.relative_velocity = spin.cross(k.branch);  // v_j - v_i of a rigid rotation
    k.omega_i = spin;
    k.omega_j = spin;
    hist = hertz_mindlin(law, k, hist, dt).history;
  }
  return rot.inverse() * hist.tangential_force - ft0;
}

}  // namespace

TEST(HertzMindlin, RigidRotationLeavesTheForceInThePairFrame) {
  // With the mid-overlap contact point (default), the contact-point velocity of
  // a rigid rotation is zero, and step 1 turns F_T with the pair: after a
  // quarter turn in 20000 steps, F_T in the pair frame is unchanged to 1e-9 of
  // its magnitude (rounding of 20000 projections).
  double ft0 = 0.0;
  const Vec3 drift = rigid_rotation_drift(LeverArm::ContactPoint, ft0);
  EXPECT_LT(drift.norm(), 1e-9 * ft0);
}

TEST(HertzMindlin, RadiusLeverArmIsNotObjective) {
  // Documents the reason for the default: with lever arms R (the papers' formula
  // as written) the same rotation adds K_T h theta ~ 1.2 F_N theta to F_T, far
  // above the 1e-6 of the default (here it saturates at the Coulomb bound).
  double ft0 = 0.0;
  const Vec3 drift = rigid_rotation_drift(LeverArm::Radius, ft0);
  EXPECT_GT(drift.norm(), 0.1 * ft0);
}

TEST(HertzMindlin, SeparatedGrainsForgetTheirHistory) {
  const auto law = test::law_of(kGlass, 0.3, 0.98);
  ContactHistory hist;
  hist.tangential_force = Vec3(1e-4, 0, 0);
  hist.tangential_stiffness = 1e5;
  const ContactResult c = hertz_mindlin(law, pair_along_z(-1e-9, Vec3::Zero()), hist, 1e-9);
  EXPECT_FALSE(c.touching);
  EXPECT_EQ(c.history.tangential_force, Vec3::Zero());
  EXPECT_EQ(c.history.tangential_stiffness, 0.0);
  EXPECT_EQ(c.force_on_i, Vec3::Zero());
}

TEST(HertzMindlin, DampingNeverMakesTheForceAttractive) {
  // Fast separation: F_N^e + F_N^v < 0 would pull; the total is clamped at 0.
  const auto law = test::law_of(kGlass, 0.3, 0.98);
  const ContactResult c = hertz_mindlin(law, pair_along_z(1e-8, Vec3(0, 0, 10.0)), {}, 1e-9);
  ASSERT_TRUE(c.touching);
  EXPECT_EQ(c.normal_total, 0.0);
  EXPECT_GT(c.normal_elastic, 0.0);
}

TEST(HertzMindlin, TorquesMatchTheLeverArms) {
  // tau_i = l_i n x F_T with l_i = R_i - h/2 (default): check one configuration by hand.
  const auto law = test::law_of(kGlass, 0.3, 0.0);
  const double h = 1e-6;
  const ContactResult c = hertz_mindlin(law, pair_along_z(h, Vec3(1e-3, 0, 0)), {}, 1e-9);
  const Vec3 ft = c.history.tangential_force;
  const Vec3 expected = (kR - 0.5 * h) * Vec3::UnitZ().cross(ft);
  EXPECT_NEAR((c.torque_i - expected).norm(), 0.0, 1e-15 * ft.norm() * kR);
  EXPECT_NEAR((c.torque_j - expected).norm(), 0.0, 1e-15 * ft.norm() * kR);
}

TEST(HertzMindlin, LanesGiveTheBitsOfTheScalarLaw) {
  // The force pass runs the law on four contacts side by side; the single
  // contact API runs it alone. Every operation is element-wise and IEEE-exact,
  // so a contact must get the same bits in any lane and alone. The contacts
  // mix every branch of the law: new contacts, carried forces with small and
  // large rotations (the series and the square root of step 1), K_T rising and
  // falling, sliding and sticking, separating fast (F_N clipped to 0).
  const auto law = test::law_of(kGlass, 0.3, 0.98);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) { return Vec3(s * u(rng), s * u(rng), s * u(rng)); };
  std::vector<PairKinematics> ks;
  std::vector<ContactHistory> hs;
  for (int c = 0; c < 64; ++c) {
    PairKinematics k;
    const double h = std::pow(10.0, -9.0 + 3.0 * (u(rng) + 1.0) / 2.0);
    k.radius_i = kR * (1.0 + 0.2 * u(rng));
    k.radius_j = kR * (1.0 + 0.2 * u(rng));
    k.branch = (k.radius_i + k.radius_j - h) * vec(1.0).normalized();
    k.relative_velocity = vec(c % 7 == 0 ? 5.0 : 1e-3);
    k.omega_i = vec(c % 5 == 0 ? 1e4 : 1.0);
    k.omega_j = vec(1.0);
    k.reduced_mass = 0.5 * kGlass.sphere_mass(kR);
    ks.push_back(k);
    ContactHistory hist;
    if (c % 4 != 0) {  // every fourth contact is new
      const Vec3 n = k.branch.normalized();
      const double tilt = c % 3 == 0 ? 1e-2 : 1e-7;  // large and small rotations of the tangent plane
      Vec3 t = vec(1.0);
      t -= t.dot(n) * n;
      const double kn = law.normal_stiffness(reduced_radius(k.radius_i, k.radius_j), h);
      hist.tangential_force = (c % 6 == 1 ? 2.0 : 0.1) * law.friction *
                              law.normal_force(reduced_radius(k.radius_i, k.radius_j), h) *
                              (t.normalized() + tilt * n);
      hist.tangential_stiffness = law.tangential_ratio() * kn * (c % 2 == 0 ? 1.3 : 0.8);
    }
    hs.push_back(hist);
  }
  const double dt = 1e-7;
  for (size_t base = 0; base + kLanes <= ks.size(); base += kLanes) {
    LawInput<Lanes> in{};
    for (int l = 0; l < kLanes; ++l) set_lane(in, l, law_input(ks[base + l], hs[base + l]));
    const LawOutput<Lanes> lanes = hertz_mindlin_touching(law, in, dt);
    for (int l = 0; l < kLanes; ++l) {
      const ContactResult one = hertz_mindlin(law, ks[base + l], hs[base + l], dt);
      ASSERT_TRUE(one.touching);
      const double got[] = {
          lanes.force_on_i.x[l],         lanes.force_on_i.y[l],       lanes.force_on_i.z[l],
          lanes.torque_i.x[l],           lanes.torque_i.y[l],         lanes.torque_i.z[l],
          lanes.torque_j.x[l],           lanes.torque_j.y[l],         lanes.torque_j.z[l],
          lanes.tangential_force.x[l],   lanes.tangential_force.y[l], lanes.tangential_force.z[l],
          lanes.tangential_stiffness[l], lanes.normal_total[l]};
      const double want[] = {one.force_on_i.x(),
                             one.force_on_i.y(),
                             one.force_on_i.z(),
                             one.torque_i.x(),
                             one.torque_i.y(),
                             one.torque_i.z(),
                             one.torque_j.x(),
                             one.torque_j.y(),
                             one.torque_j.z(),
                             one.history.tangential_force.x(),
                             one.history.tangential_force.y(),
                             one.history.tangential_force.z(),
                             one.history.tangential_stiffness,
                             one.normal_total};
      EXPECT_EQ(std::memcmp(got, want, sizeof(got)), 0) << "contact " << base + l;
      EXPECT_EQ(lanes.sliding[l] != 0, one.sliding) << "contact " << base + l;
    }
  }
}

TEST(HertzMindlin, ElasticLawGivesTheValuesOfTheLaw) {
  // Where only the elastic normal force is left (mu = 0, and zeta = 0 or the
  // contact at rest), the force pass runs hertz_mindlin_elastic instead of the
  // full law. It must give the full law's values (==) for every output the
  // pass keeps, in lanes and alone: for an energy minimiser's contacts (at
  // rest, normal damping on), for the elastic gas of procedure C's mixing
  // (moving and spinning, zeta = 0), with and without a tangential force
  // carried from an earlier frictional step (cut to a zero by mu = 0). At rest
  // without a carried force, the same bits (memcmp): elsewhere the sign of a
  // zero may differ (hertz_mindlin.hpp).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double s) { return Vec3(s * u(rng), s * u(rng), s * u(rng)); };
  struct Case {
    double zeta;
    bool moving, carried;
  };
  for (const Case cs : {Case{0.98, false, false}, Case{0.98, false, true}, Case{0.0, false, false},
                        Case{0.0, true, false}, Case{0.0, true, true}}) {
    const auto law = test::law_of(kGlass, 0.0, cs.zeta);
    std::vector<LawInput<double>> ks;
    for (int c = 0; c < 64; ++c) {
      PairKinematics k;
      // Overlaps from 1e-9 to 1e-6 m, and one contact barely touching.
      const double h = c == 3 ? 1e-15 : std::pow(10.0, -9.0 + 3.0 * (u(rng) + 1.0) / 2.0);
      k.radius_i = kR * (1.0 + 0.2 * u(rng));
      k.radius_j = kR * (1.0 + 0.2 * u(rng));
      // Some branches along an axis: normals with zero components.
      const Vec3 dir = c % 8 == 1 ? Vec3(0, 0, -1) : vec(1.0).normalized();
      k.branch = (k.radius_i + k.radius_j - h) * dir;
      if (!touching(k.branch, k.radius_i + k.radius_j)) continue;  // the pass's domain
      k.relative_velocity = cs.moving ? vec(1.0) : Vec3::Zero();
      k.omega_i = cs.moving ? vec(1e3) : Vec3::Zero();
      k.omega_j = cs.moving ? vec(1e3) : Vec3::Zero();
      k.reduced_mass = 0.5 * kGlass.sphere_mass(kR);
      ContactHistory hist;
      if (c % 4 != 0) hist.tangential_stiffness = law.tangential_ratio() * 1e5 * (1.0 + u(rng) * 0.5);
      if (cs.carried && c % 4 != 0) hist.tangential_force = 1e-4 * vec(1.0);
      ks.push_back(law_input(k, hist));
    }
    ASSERT_GE(ks.size(), size_t(60));
    const double dt = 1e-7;
    auto outputs = [](const LawOutput<double>& o) {
      return std::vector<double>{
          o.force_on_i.x,         o.force_on_i.y,       o.force_on_i.z,       o.torque_i.x,
          o.torque_i.y,           o.torque_i.z,         o.torque_j.x,         o.torque_j.y,
          o.torque_j.z,           o.tangential_force.x, o.tangential_force.y, o.tangential_force.z,
          o.tangential_stiffness, o.normal_total,       o.normal_elastic,     o.overlap};
    };
    const bool bits = !cs.moving && !cs.carried;
    for (size_t base = 0; base + kLanes <= ks.size(); base += kLanes) {
      LawInput<Lanes> in{};
      for (int l = 0; l < kLanes; ++l) set_lane(in, l, ks[base + l]);
      const LawOutput<Lanes> lanes = hertz_mindlin_elastic(law, in);
      for (int l = 0; l < kLanes; ++l) {
        LawOutput<double> lane;
        lane.force_on_i = {lanes.force_on_i.x[l], lanes.force_on_i.y[l], lanes.force_on_i.z[l]};
        lane.torque_i = {lanes.torque_i.x[l], lanes.torque_i.y[l], lanes.torque_i.z[l]};
        lane.torque_j = {lanes.torque_j.x[l], lanes.torque_j.y[l], lanes.torque_j.z[l]};
        lane.tangential_force = {lanes.tangential_force.x[l], lanes.tangential_force.y[l],
                                 lanes.tangential_force.z[l]};
        lane.tangential_stiffness = lanes.tangential_stiffness[l];
        lane.normal_total = lanes.normal_total[l];
        lane.normal_elastic = lanes.normal_elastic[l];
        lane.overlap = lanes.overlap[l];
        EXPECT_EQ(lanes.sliding[l], 0);
        const std::vector<double> want = outputs(hertz_mindlin_touching(law, ks[base + l], dt));
        for (const auto& got : {outputs(lane), outputs(hertz_mindlin_elastic(law, ks[base + l]))}) {
          EXPECT_EQ(got, want) << "contact " << base + l << ", zeta " << cs.zeta;
          if (bits) {
            EXPECT_EQ(std::memcmp(got.data(), want.data(), want.size() * sizeof(double)), 0)
                << "contact " << base + l << ", zeta " << cs.zeta;
          }
        }
      }
    }
  }
}

TEST(HertzMindlin, CarriedForceKeepsItsMagnitudeOnRotation) {
  // Step 1 rescales F_T to its old magnitude after the projection; for small
  // rotations by the series 1 + x/2 + 3x^2/8, for large ones by the square
  // root. Both must keep |F_T| to rounding (1e-15 relative), so with K_T
  // unchanged and no motion, |F_T| after the step equals |F_T| before.
  const auto law = test::law_of(kGlass, 10.0, 0.0);  // no sliding
  for (double tilt : {1e-9, 1e-5, 1e-3, 0.3}) {
    PairKinematics k = pair_along_z(1e-7, Vec3::Zero());
    ContactHistory h;
    h.tangential_force = Vec3(1e-3, 2e-3, 1e-3 * tilt);
    h.tangential_stiffness = law.tangential_ratio() * law.normal_stiffness(0.5 * kR, 1e-7);
    const ContactResult r = hertz_mindlin(law, k, h, 1e-7);
    EXPECT_NEAR(r.history.tangential_force.norm(), h.tangential_force.norm(),
                1e-15 * h.tangential_force.norm())
        << "tilt " << tilt;
    EXPECT_NEAR(r.history.tangential_force.z(), 0.0, 1e-18) << "tilt " << tilt;  // in the tangent plane
  }
}

}  // namespace packwave_test_hertz_mindlin
