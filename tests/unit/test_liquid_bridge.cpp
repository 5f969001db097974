// The liquid bridge's law alone (contact/liquid_bridge.hpp, docs/physics.md
// section 14) against the published forms computed here independently: Willett
// et al. (2000)'s closed form on the full gap and on the half gap, their fit's
// value where ln S+ = 0, Lian et al. (1993)'s rupture distance, the Derjaguin
// radius of unequal beads and of a bead on a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "contact/liquid_bridge.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_liquid_bridge {
using namespace packwave;

namespace {

constexpr double kR = 0.175e-3;             // bead radius [m] (0.35 mm beads)
constexpr double kGamma = 0.032;            // surface tension [N/m]
constexpr double kV = 1e-3 * kR * kR * kR;  // V* = V / R^3 = 1e-3

LiquidBridgeParams params(BridgeLaw law, double theta = 0.0) {
  LiquidBridgeParams p;
  p.surface_tension = kGamma;
  p.contact_angle = theta;
  p.law = law;
  return p;
}

double force(const LiquidBridgeParams& p, double gap, double radius = kR, double volume = kV) {
  return bridge_force(p, willett_fit(p.contact_angle), gap, radius, volume);
}

}  // namespace

TEST(LiquidBridge, ClosedFormAtItsOwnPoints) {
  // At contact and in overlap 2 pi R gamma cos(theta); at s^ = s sqrt(R/V) = 1
  // the denominator is 1 + 1.05 + 2.5 = 4.55. A few roundings: 1e-14.
  for (const double theta : {0.0, std::numbers::pi / 6.0}) {
    const LiquidBridgeParams p = params(BridgeLaw::Willett, theta);
    const double f0 = 2.0 * std::numbers::pi * kR * kGamma * std::cos(theta);
    EXPECT_NEAR(force(p, 0.0), f0, 1e-14 * f0);
    EXPECT_EQ(force(p, -1e-6), force(p, 0.0));  // the constant force at contact
    const double unit = std::sqrt(kV / kR);     // the gap where s^ = 1
    EXPECT_NEAR(force(p, unit), f0 / 4.55, 1e-14 * f0);
    // Willett et al. write it on the half gap S+ = s^ / 2 with 2.1 and 10:
    // the same function at every gap (the known bug mixes the two forms).
    for (const double s : {0.1 * unit, 0.7 * unit, 2.0 * unit}) {
      const double s_plus = 0.5 * s * std::sqrt(kR / kV);
      const double half_form = f0 / (1.0 + 2.1 * s_plus + 10.0 * s_plus * s_plus);
      EXPECT_NEAR(force(p, s), half_form, 1e-14 * f0) << s;
    }
  }
}

TEST(LiquidBridge, RupturesExactlyAtLianDistance) {
  // s_c = (1 + theta / 2) V^(1/3) (theta in radians): the bridge still pulls
  // at s_c and not one ulp beyond, for both laws.
  for (const BridgeLaw law : {BridgeLaw::Willett, BridgeLaw::WillettFit})
    for (const double theta : {0.0, 0.4}) {
      const LiquidBridgeParams p = params(law, theta);
      // The formula within 4 ulps (this file, at -O1, and the library, at
      // -O3, came one ulp apart); the force ends on the law's own distance.
      EXPECT_DOUBLE_EQ(p.rupture_distance(kV), (1.0 + 0.5 * theta) * std::cbrt(kV));
      const double sc = p.rupture_distance(kV);
      EXPECT_GT(force(p, sc), 0.0);
      EXPECT_EQ(force(p, std::nextafter(sc, 1.0)), 0.0);
      const BridgeResult r = liquid_bridge(p, 2.0 * kR + sc, kR, kR, kV);
      EXPECT_NEAR(r.gap, sc, 1e-15);
    }
}

TEST(LiquidBridge, UnequalBeadsAndPlaneThroughDerjaguinRadius) {
  // R = 2 R1 R2 / (R1 + R2): beads of 0.1 and 0.3 mm are a pair of 0.15 mm
  // ones; a bead on a plane is R = 2 R1. Same bits through liquid_bridge().
  EXPECT_DOUBLE_EQ(derjaguin_radius(1e-4, 3e-4), 1.5e-4);
  EXPECT_DOUBLE_EQ(derjaguin_radius(kR, kR), kR);
  EXPECT_DOUBLE_EQ(derjaguin_radius(kR, std::numeric_limits<double>::infinity()), 2.0 * kR);
  for (const BridgeLaw law : {BridgeLaw::Willett, BridgeLaw::WillettFit}) {
    const LiquidBridgeParams p = params(law);
    const double gap = 2e-6, volume = 1e-3 * std::pow(1.5e-4, 3);
    const BridgeResult r = liquid_bridge(p, 1e-4 + 3e-4 + gap, 1e-4, 3e-4, volume);
    EXPECT_EQ(r.force, force(p, r.gap, 1.5e-4, volume));
    EXPECT_NEAR(r.gap, gap, 1e-18);
    EXPECT_TRUE(r.attached);
    const BridgeResult w = liquid_bridge(p, kR + gap, kR, std::numeric_limits<double>::infinity(), kV);
    EXPECT_EQ(w.force, force(p, w.gap, 2.0 * kR, kV));
  }
}

TEST(LiquidBridge, FitAgainstItsPublishedCoefficients) {
  // Where ln S+ = 0 (S+ = 1) the fit is F* = exp(f1 - f2): the polynomials of
  // L = ln V* written out here from Willett et al.'s appendix, theta = 0 and
  // theta = 0.3 rad, V* = 1e-3. A few roundings of exp and log: 1e-13.
  const double L = std::log(1e-3);
  for (const double t : {0.0, 0.3}) {
    const double f1 = (-0.44507 + 0.050832 * t - 1.1466 * t * t) +
                      (-0.1119 - 0.000411 * t - 0.1490 * t * t) * L +
                      (-0.012101 - 0.0036456 * t - 0.01255 * t * t) * L * L +
                      (-0.0005 - 0.0003505 * t - 0.00029076 * t * t) * L * L * L;
    const double f2 = (1.9222 - 0.57473 * t - 1.2918 * t * t) + (-0.0668 - 0.1201 * t - 0.22574 * t * t) * L +
                      (-0.0013375 - 0.0068988 * t - 0.01137 * t * t) * L * L;
    const LiquidBridgeParams p = params(BridgeLaw::WillettFit, t);
    const double scale = 2.0 * std::numbers::pi * kR * kGamma;
    const double gap = 2.0 * std::sqrt(kV / kR);  // S+ = (s / 2) sqrt(R / V) = 1
    EXPECT_NEAR(force(p, gap), scale * std::exp(f1 - f2), 1e-13 * scale) << t;
    // At contact its limit S+ -> 0, exp(f1), reached continuously (f4 < 0).
    EXPECT_NEAR(force(p, 0.0), scale * std::exp(f1), 1e-13 * scale);
    EXPECT_NEAR(force(p, 1e-9 * gap), force(p, 0.0), 1e-3 * force(p, 0.0));
  }
  // At contact the fit is within about 10 % of the closed form (Willett et
  // al.; ../shared/MODEL.md section 11): over V* = 1e-4 .. 1e-2 at theta = 0
  // it is 5-13 % below it (0.951, 0.919, 0.871).
  for (const double v_star : {1e-4, 1e-3, 1e-2}) {
    const double v = v_star * kR * kR * kR;
    const double ratio =
        force(params(BridgeLaw::WillettFit), 0.0, kR, v) / force(params(BridgeLaw::Willett), 0.0, kR, v);
    EXPECT_GT(ratio, 0.85) << v_star;  // within 15 %
    EXPECT_LT(ratio, 1.0) << v_star;
  }
}

TEST(LiquidBridge, ForceFallsWithTheGap) {
  // Both laws decrease monotonically from contact to rupture.
  for (const BridgeLaw law : {BridgeLaw::Willett, BridgeLaw::WillettFit}) {
    const LiquidBridgeParams p = params(law, 0.2);
    const double sc = p.rupture_distance(kV);
    double last = force(p, 0.0);
    for (int k = 1; k <= 100; ++k) {
      const double f = force(p, sc * k / 100.0);
      EXPECT_LT(f, last) << k;
      last = f;
    }
  }
}

TEST(LiquidBridge, LanesGiveTheScalarBits) {
  // kLanes bridges side by side (contact/lanes.hpp): each lane the bits of
  // the one-bridge function, gaps in overlap, apart and past rupture.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const BridgeLaw law : {BridgeLaw::Willett, BridgeLaw::WillettFit}) {
    const LiquidBridgeParams p = params(law, 0.25);
    const WillettFit fit = willett_fit(p.contact_angle);
    for (int batch = 0; batch < 50; ++batch) {
      Lanes gap, radius, volume;
      for (int l = 0; l < kLanes; ++l) {
        radius[l] = kR * (0.5 + u(rng));
        volume[l] = std::pow(10.0, -4.0 + 2.0 * u(rng)) * std::pow(radius[l], 3);
        gap[l] = (-0.2 + 1.5 * u(rng)) * p.rupture_distance(volume[l]);
      }
      const Lanes f = bridge_force(p, fit, gap, radius, volume);
      for (int l = 0; l < kLanes; ++l) {
        const double one = bridge_force(p, fit, gap[l], radius[l], volume[l]);
        EXPECT_EQ(std::memcmp(&one, &f[l], sizeof(double)), 0) << batch << " " << l;
      }
    }
  }
}

TEST(LiquidBridge, FitRangeIsChecked) {
  EXPECT_FALSE(willett_fit_out_of_range(1e-3, 0.0).has_value());
  EXPECT_FALSE(willett_fit_out_of_range(1e-5, 50.0 * std::numbers::pi / 180.0).has_value());
  const auto volume = willett_fit_out_of_range(0.5, 0.0);
  ASSERT_TRUE(volume.has_value());
  EXPECT_NE(volume->find("V / R^3 = 0.5"), std::string::npos) << *volume;
  const auto angle = willett_fit_out_of_range(1e-3, 60.0 * std::numbers::pi / 180.0);
  ASSERT_TRUE(angle.has_value());
  EXPECT_NE(angle->find("60 degrees"), std::string::npos) << *angle;
}

TEST(LiquidBridge, StiffnessIsTheDerivativeOfTheForce) {
  // bridge_stiffness() against a central difference of bridge_force() with
  // step 1e-6 s_c: truncation (s_c 1e-6)^2 F''' ~ 1e-12 relative, rounding
  // 1e-16 F / 1e-6 ~ 1e-10 of F / s_c; tolerance 1e-6 relative. 0 in contact,
  // in overlap and past rupture.
  for (const BridgeLaw law : {BridgeLaw::Willett, BridgeLaw::WillettFit})
    for (const double theta : {0.0, 0.3}) {
      const LiquidBridgeParams p = params(law, theta);
      const BridgeShape<double> b = bridge_shape(p, willett_fit(theta), kR, kV);
      const double sc = p.rupture_distance(kV);
      for (const double f : {0.01, 0.1, 0.5, 0.9}) {
        const double s = f * sc, ds = 1e-6 * sc;
        const double numeric = (bridge_force(p, b, s + ds) - bridge_force(p, b, s - ds)) / (2.0 * ds);
        const double k = bridge_stiffness(p, b, s);
        EXPECT_LT(k, 0.0);
        EXPECT_NEAR(k, numeric, 1e-6 * std::abs(numeric)) << int(law) << " " << theta << " " << f;
      }
      EXPECT_EQ(bridge_stiffness(p, b, 0.0), 0.0);
      EXPECT_EQ(bridge_stiffness(p, b, -0.1 * sc), 0.0);
      EXPECT_EQ(bridge_stiffness(p, b, 1.01 * sc), 0.0);
    }
}

}  // namespace packwave_test_liquid_bridge
