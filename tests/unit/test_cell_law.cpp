// The cell law (dynamics/cell_control.hpp) as the pure function it is, on
// numbers worked out by hand.
#include <gtest/gtest.h>

#include "dynamics/cell_control.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_cell_law {
using namespace packwave;

namespace {

/// A cube of edge 1 m holding 1 kg: density 1 kg/m^3, so with mass_factor 1
/// every cell mass is M_a = 1 * 1 * 1^2 = 1 kg/m. B_est = 4 Pa gives
/// sqrt(B_est / M_a) = 2 /s, and gamma_a = 2 ratio 2 (sigma_aa / target).
const PeriodicCell kCube = PeriodicCell::cubic(1.0);
constexpr double kMass = 1.0;
const CellLawScales kScales{100.0, 4.0};  // rate cap 100 /s, B_est 4 Pa

}  // namespace

TEST(CellLaw, OneStressAxisByHand) {
  // z under stress control at 10 Pa, x and y prescribed. sigma_zz = 12 Pa:
  // loaded = clamp(12/10, 0, 1) = 1, gamma = 2 * 1 * 2 * 1 = 4 /s.
  // Push: rate = L_zz + dt (sigma - target) / M = 0.5 + 0.25 * 2 / 1 = 1.
  // Implicit damping: 1 / (1 + dt gamma) = 1 / (1 + 0.25 * 4) = 0.5 /s.
  CellControl c;
  c.drive.mode = {AxisControl::Strain, AxisControl::Strain, AxisControl::Stress};
  c.drive.target_stress = Vec3(0.0, 0.0, 10.0);
  c.drive.prescribed_rate(0, 0) = -0.3;
  c.drive.prescribed_rate(0, 1) = 0.1;
  Mat3 stress = Mat3::Zero();
  stress(2, 2) = 12.0;
  Mat3 previous = Mat3::Zero();
  previous(2, 2) = 0.5;
  const Mat3 L = cell_velocity_gradient(c, kScales, stress, kCube, kMass, previous, 0.25);
  EXPECT_DOUBLE_EQ(L(2, 2), 0.5);
  EXPECT_DOUBLE_EQ(L(0, 0), -0.3);  // prescribed components pass through
  EXPECT_DOUBLE_EQ(L(0, 1), 0.1);
  EXPECT_DOUBLE_EQ(L(1, 1), 0.0);
}

TEST(CellLaw, LooseSampleIsNotDampedAndTheCapHolds) {
  // sigma_zz = 2.5 Pa of a 10 Pa target: loaded = 0.25, gamma = 2 * 1 * 2 *
  // 0.25 = 1 /s. rate = 0 + 0.5 * (2.5 - 10) / 1 = -3.75; damped:
  // -3.75 / (1 + 0.5 * 1) = -2.5 /s. With a cap of 2 /s: -2 /s.
  CellControl c;
  c.drive.mode = {AxisControl::Strain, AxisControl::Strain, AxisControl::Stress};
  c.drive.target_stress = Vec3(0.0, 0.0, 10.0);
  Mat3 stress = Mat3::Zero();
  stress(2, 2) = 2.5;
  EXPECT_DOUBLE_EQ(cell_velocity_gradient(c, kScales, stress, kCube, kMass, Mat3::Zero(), 0.5)(2, 2), -2.5);
  EXPECT_DOUBLE_EQ(cell_velocity_gradient(c, {2.0, 4.0}, stress, kCube, kMass, Mat3::Zero(), 0.5)(2, 2),
                   -2.0);
}

TEST(CellLaw, ShapeChangesHaveTheirOwnDampingByHand) {
  // Three stress axes at 10 Pa, loaded (sigma >= target): gamma = 4 ratio /s.
  // Pushes with dt = 0.25, M = 1: sigma - target = (4, 0, -1) Pa gives rates
  // (1, 0, -0.25), mean 0.25, departures (0.75, -0.25, -0.5).
  // Volume ratio 1: mean / (1 + 0.25 * 4) = 0.125.
  // Shape ratio 0.5: departure / (1 + 0.25 * 2) = departure / 1.5.
  CellControl c;
  c.drive = CellDrive::isotropic_pressure(10.0);
  c.law.deviatoric_damping_ratio = 0.5;
  Mat3 stress = Mat3::Zero();
  stress.diagonal() = Vec3(14.0, 10.0, 9.0);
  // sigma_zz = 9 < target: loaded = 0.9, so axis z has gamma = 4 * 0.9 ratio.
  // Mean gamma (volume, ratio 1) = (4 + 4 + 3.6) / 3; the z departure is
  // damped by 1 + 0.25 * 2 * 0.9 = 1.45.
  const Mat3 L = cell_velocity_gradient(c, kScales, stress, kCube, kMass, Mat3::Zero(), 0.25);
  const double mean_gamma = (4.0 + 4.0 + 3.6) / 3.0;
  const double mean = 0.25 / (1.0 + 0.25 * mean_gamma);
  EXPECT_NEAR(L(0, 0), mean + 0.75 / 1.5, 1e-15);
  EXPECT_NEAR(L(1, 1), mean - 0.25 / 1.5, 1e-15);
  EXPECT_NEAR(L(2, 2), mean - 0.5 / 1.45, 1e-15);
  // Equal ratios: the per-axis law, each axis damped alone (axis x: 1 / (1 + 1)).
  c.law.deviatoric_damping_ratio = 1.0;
  const Mat3 plain = cell_velocity_gradient(c, kScales, stress, kCube, kMass, Mat3::Zero(), 0.25);
  EXPECT_DOUBLE_EQ(plain(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(plain(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(plain(2, 2), -0.25 / (1.0 + 0.25 * 3.6));
}

TEST(CellLaw, ScalesFollowTheReferencePressure) {
  // I = eps_dot sqrt(m / (a P)): the cap is I_max sqrt(a P / m) of a grain of
  // the reference diameter; P_ref is the largest target unless given.
  Material glass;
  CellControl c;
  c.drive = CellDrive::isotropic_pressure(1e4);
  const CellLawScales s = cell_law_scales(c, glass);
  const double m = glass.sphere_mass(0.5 * glass.diameter);
  EXPECT_NEAR(s.rate_cap, 1e-3 * std::sqrt(glass.diameter * 1e4 / m), 1e-12 * s.rate_cap);
  EXPECT_DOUBLE_EQ(s.bulk_estimate, expected_bulk_modulus(glass, 1e4));
  c.law.reference_pressure = 1e6;
  EXPECT_DOUBLE_EQ(cell_law_scales(c, glass).bulk_estimate, expected_bulk_modulus(glass, 1e6));
  EXPECT_EQ(cell_law_scales({}, glass).rate_cap, 0.0);  // no stress axis, no reference
}

}  // namespace packwave_test_cell_law
