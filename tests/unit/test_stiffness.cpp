// The contact stiffness matrix (elasticity/stiffness.hpp) against an
// independent computation: central finite differences of the generalised
// forces given by the contact law itself (hertz_mindlin()), on a small
// disordered packing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Eigenvalues>

#include "contact/hertz_mindlin.hpp"
#include "elasticity/stiffness.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_stiffness {
using namespace packwave;

namespace {

/// A small random packing squeezed to overlaps of ~1e-3 a, with no tangential
/// history (so that the geometric term of the pre-existing forces is the
/// normal one only, as the matrix assumes). Not in equilibrium: the matrix is
/// a derivative of the forces, equilibrium is not needed.
Simulation squeezed(int n) {
  const Material m = test::glass();
  return test::dense_random(m, test::law_of(m, 0.3, 0.0), n, 0.66, 7, 0.0, 0.0);
}

/// Generalised forces (force and torque on each grain, then minus dW/de) of
/// the contacts of `sim` after the displacement q (6 per grain: u, theta; then
/// the 6 Voigt strains), from one evaluation of the contact law per contact.
Eigen::VectorXd generalised_forces(const Simulation& sim, const std::vector<StiffnessContact>& contacts,
                                   const Eigen::VectorXd& q) {
  const Index n = sim.grains().size();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(6 * n + 6);
  const Vec6 e = q.tail<6>();
  Mat3 strain;
  strain << e(0), 0.5 * e(5), 0.5 * e(4), 0.5 * e(5), e(1), 0.5 * e(3), 0.5 * e(4), 0.5 * e(3), e(2);
  for (const StiffnessContact& c : contacts) {
    const Vec3 ui = q.segment<3>(6 * c.i), uj = q.segment<3>(6 * c.j);
    const Vec3 ti = q.segment<3>(6 * c.i + 3), tj = q.segment<3>(6 * c.j + 3);
    const Vec3 du = uj - ui + strain * c.branch;
    PairKinematics k;
    k.branch = c.branch + du;
    // One step of unit length: the tangential increment is the displacement.
    k.relative_velocity = du;
    k.omega_i = ti;
    k.omega_j = tj;
    k.radius_i = sim.grains().radius[c.i];
    k.radius_j = sim.grains().radius[c.j];
    k.reduced_mass = 1.0;
    const ContactResult r = hertz_mindlin(sim.law(), k, ContactHistory{}, 1.0);
    out.segment<3>(6 * c.i) += r.force_on_i;
    out.segment<3>(6 * c.i + 3) += r.torque_i;
    out.segment<3>(6 * c.j) -= r.force_on_i;
    out.segment<3>(6 * c.j + 3) += r.torque_j;
    // -dW/de_k = f_j . d(E r)/de_k with the reference branch (linear in e).
    const Vec3 fj = -r.force_on_i;
    const Vec3& b = c.branch;
    out(6 * n + 0) += fj.x() * b.x();
    out(6 * n + 1) += fj.y() * b.y();
    out(6 * n + 2) += fj.z() * b.z();
    out(6 * n + 3) += 0.5 * (fj.y() * b.z() + fj.z() * b.y());
    out(6 * n + 4) += 0.5 * (fj.x() * b.z() + fj.z() * b.x());
    out(6 * n + 5) += 0.5 * (fj.x() * b.y() + fj.y() * b.x());
  }
  return out;
}

/// Periodic chains of touching grains along x (6 grains at a distance 0.999
/// a), 2 x 2 of them, too far apart along y and z to touch.
Simulation periodic_chains(const Material& m, const HertzMindlinParams& law) {
  const double a = m.diameter, d = 0.999 * a;
  std::vector<Vec3> s;
  const int along = 6, across = 2;
  for (int x = 0; x < along; ++x)
    for (int y = 0; y < across; ++y)
      for (int z = 0; z < across; ++z)
        s.push_back(Vec3((x + 0.5) / along, (y + 0.5) / across, (z + 0.5) / across));
  Mat3 h = Mat3::Zero();
  h(0, 0) = along * d;
  h(1, 1) = h(2, 2) = across * 1.5 * a;
  IntegrationParams ip;
  ip.time_step = 1e-9;
  ip.skin = 0.05 * a;
  return Simulation(m, law, PeriodicCell(h), Grains::make(m, std::vector<double>(s.size(), 0.5 * a), s), ip,
                    CellControl{});
}

}  // namespace

TEST(Stiffness, MatchesFiniteDifferencesOfTheContactLaw) {
  const Simulation sim = squeezed(40);
  StiffnessOptions opt;
  const std::vector<StiffnessContact> contacts = stiffness_contacts(sim, opt);
  ASSERT_GT(contacts.size(), 40u);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_stiffness(sim, opt));
  const Index n = sim.grains().size(), dofs = 6 * n + 6;
  // Steps: 1e-8 a for displacements, 1e-8 rad for rotations, 1e-8 for
  // strains; overlaps are ~1e-3 a, so the central-difference truncation error
  // is ~ (1e-5)^2 of the stiffness and rounding ~ 1e-16 F / step ~ 1e-11 K.
  const double a = sim.material().diameter;
  double worst = 0.0, scale = k.cwiseAbs().maxCoeff();
  for (Index col = 0; col < dofs; ++col) {
    const double step = col < 6 * n && col % 6 < 3 ? 1e-8 * a : 1e-8;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(dofs);
    q(col) = step;
    const Eigen::VectorXd fd =
        -(generalised_forces(sim, contacts, q) - generalised_forces(sim, contacts, -q)) / (2 * step);
    // Compare in consistent units: entries of a column scale with its unknown.
    for (Index row = 0; row < dofs; ++row) {
      const double unit = (row < 6 * n && row % 6 >= 3 ? a : 1.0) * (col < 6 * n && col % 6 >= 3 ? a : 1.0) *
                          (row >= 6 * n ? 1.0 / a : 1.0) * (col >= 6 * n ? 1.0 / a : 1.0);
      worst = std::max(worst, std::abs(fd(row) - k(row, col)) / unit);
    }
  }
  // Scale of the entries in force units: the largest translational entry.
  scale = k.topLeftCorner(6 * n, 6 * n).cwiseAbs().maxCoeff();
  EXPECT_LT(worst / scale, 1e-6);
  RecordProperty("relative_error", std::to_string(worst / scale));
  std::printf("finite differences vs matrix: worst relative error %.3g\n", worst / scale);
}

TEST(Stiffness, IsSymmetricWithRigidTranslationsAsNullModes) {
  const Simulation sim = squeezed(60);
  for (bool geometric : {false, true}) {
    StiffnessOptions opt;
    opt.geometric = geometric;
    const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_stiffness(sim, opt));
    const double scale = k.cwiseAbs().maxCoeff();
    EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-13 * scale);
    const Index n = sim.grains().size();
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::VectorXd t = Eigen::VectorXd::Zero(6 * n + 6);
      for (Index g = 0; g < n; ++g) t(6 * g + axis) = 1.0;
      EXPECT_LT((k * t).cwiseAbs().maxCoeff(), 1e-12 * scale * std::sqrt(double(n)));
    }
    // Without the geometric term the matrix is a sum of G^T K_c G: positive
    // semi-definite (a check of the signs).
    if (!geometric) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
      EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-10 * scale);
    }
  }
}

TEST(Stiffness, FrictionlessRotationsAreCountedAsFloppyModes) {
  const Material m = test::glass();
  const Simulation sim = test::fcc_lattice(m, test::law_of(m, 0.3, 0.98), 2, 1e-3 * m.diameter, 1e-9);
  StiffnessOptions opt;
  opt.tangential = false;
  const Moduli mod = compute_moduli(sim, opt);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  EXPECT_EQ(mod.floppy_modes, 3 * sim.grains().size());
  EXPECT_EQ(mod.unknowns, 3 * sim.grains().size() - 3);  // one grain held: global translations
}

TEST(Stiffness, AMechanismIsReportedAndRegularisedNotANaN) {
  // Periodic chains of touching grains along x, too far apart along y and z to
  // touch: every grain has two contacts (a spin about x, grain-local), and a
  // chain has a collective zero-energy "gear" mode (alternating rotations
  // about y) that the plain factorisation meets. No strain excites it, so the
  // shifted solve gives the exact moduli: C11 = K_N d^2 N / V (one contact of
  // stiffness K_N per grain along x) and nothing else (rotations relax the
  // shears; without the geometric term, as the closed form assumes).
  const Material m = test::glass();
  const double a = m.diameter, d = 0.999 * a;
  const HertzMindlinParams law = test::law_of(m, 0.3, 0.98);
  const Simulation sim = periodic_chains(m, law);
  const std::vector<Vec3>& s = sim.grains().reduced;
  StiffnessOptions opt;
  opt.geometric = false;
  const Moduli mod = compute_moduli(sim, opt);
  ASSERT_EQ(mod.status, ModuliStatus::Shifted) << mod.message;  // moduli, solved with the shift
  EXPECT_TRUE(has_moduli(mod.status));
  EXPECT_TRUE(mod.regularized);
  EXPECT_FALSE(mod.singular_grains.empty());
  EXPECT_NE(mod.message.find("singular"), std::string::npos) << mod.message;
  EXPECT_EQ(mod.removed_grains, 0);             // every chain spans the cell
  EXPECT_EQ(mod.floppy_modes, long(s.size()));  // one spin per grain
  const double kn = law.normal_stiffness(0.25 * a, a - d);
  const double c11 = kn * d * d * double(s.size()) / sim.cell().volume();
  // The shift (1e-10 of the diagonal) changes the moduli at that order.
  EXPECT_NEAR(mod.stiffness(0, 0), c11, 1e-8 * c11);
  Mat6 rest = mod.stiffness;
  rest(0, 0) = 0.0;
  EXPECT_LT(rest.cwiseAbs().maxCoeff(), 1e-8 * c11);
  EXPECT_TRUE(mod.stiffness.allFinite());
}

TEST(Stiffness, UnstableModesAreTheNegativeEigenvaluesOfTheMatrix) {
  // The same compressed chains with the geometric term: each contact's
  // -F_N / d across it makes the chains' rolling modes unstable, the matrix is
  // indefinite even with the shift, and the moduli are computed again without
  // the term (no-geometric). The count of unstable modes (the inertia of an
  // LDL^T of the reduced matrix scaled by its diagonal) is the number of
  // negative eigenvalues of the grains' block of the full matrix, computed
  // here densely on the same scaling: the reduction removes only null modes
  // (the grains' spins about x, the global translations), which change no
  // negative eigenvalue. Measured: 32, all at -3.0e-4 of the unknowns' own
  // stiffness, the next at -8e-16 (a null mode): no count near the bound.
  const Material m = test::glass();
  const Simulation sim = periodic_chains(m, test::law_of(m, 0.3, 0.98));
  const std::size_t grains = sim.grains().size();
  const Moduli mod = compute_moduli(sim);
  ASSERT_EQ(mod.status, ModuliStatus::NoGeometric) << mod.message;
  EXPECT_TRUE(mod.geometric_dropped);
  const auto n = static_cast<Eigen::Index>(6 * grains);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_stiffness(sim, StiffnessOptions{})).topLeftCorner(n, n);
  // In units of each unknown's own stiffness (D^-1/2 K D^-1/2, the same
  // inertia), the unknowns that move no contact (zero rows) left out.
  std::vector<Eigen::Index> live;
  for (Eigen::Index i = 0; i < n; ++i)
    if (k(i, i) > 0.0) live.push_back(i);
  const auto nl = static_cast<Eigen::Index>(live.size());
  Eigen::MatrixXd scaled(nl, nl);
  for (Eigen::Index i = 0; i < nl; ++i)
    for (Eigen::Index j = 0; j < nl; ++j)
      scaled(i, j) = 0.5 * (k(live[i], live[j]) + k(live[j], live[i])) /
                     std::sqrt(k(live[i], live[i]) * k(live[j], live[j]));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const auto negative = (eig.eigenvalues().array() < -1e-8).count();
  const Eigen::VectorXd& ev = eig.eigenvalues();
  std::printf(
      "unstable modes %ld; scaled eigenvalues below -1e-8: %ld; the lowest %.3g, around the count %.3g "
      "%.3g\n",
      static_cast<long>(mod.unstable_modes), static_cast<long>(negative), ev(0),
      ev(std::max<Eigen::Index>(negative - 1, 0)), ev(std::min<Eigen::Index>(negative, nl - 1)));
  EXPECT_GT(negative, 0);
  EXPECT_EQ(mod.unstable_modes, negative);
  EXPECT_NE(mod.message.find(std::to_string(negative) + " unstable modes"), std::string::npos) << mod.message;
}

TEST(Stiffness, AFiniteClusterIsLeftOutAndAnEmptyNetworkSaysSo) {
  // Two grains touching each other only: a finite cluster, no spanning network.
  const Material m = test::glass();
  const double a = m.diameter;
  IntegrationParams ip;
  ip.time_step = 1e-9;
  ip.skin = 0.05 * a;
  const std::vector<Vec3> s = {{0.5, 0.5, 0.5}, {0.5 + 0.99 * a / (5 * a), 0.5, 0.5}, {0.1, 0.1, 0.1}};
  const Simulation sim(m, test::law_of(m, 0.3, 0.98), PeriodicCell::cubic(5 * a),
                       Grains::make(m, std::vector<double>(3, 0.5 * a), s), ip, CellControl{});
  const Moduli mod = compute_moduli(sim);
  EXPECT_EQ(mod.status, ModuliStatus::NoNetwork);
  EXPECT_FALSE(mod.message.empty());
  EXPECT_EQ(mod.bulk, 0.0);
}

}  // namespace packwave_test_stiffness
