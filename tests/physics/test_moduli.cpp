// Elastic moduli of packings against closed forms (docs/physics.md, section 7).
//
// FCC: a Bravais lattice responds affinely. With nearest neighbours at
// distance d, contact stiffnesses K_N, K_T and pre-existing normal force F,
// summing the contact energies 1/2 [K_N (n.E d n)^2 + K_T' |(I - nn) E d n|^2]
// over the 6 contacts per grain (volume d^3 / sqrt 2 per grain) gives
//   C11 = sqrt2 (K_N + K_T') / d,  C12 = (K_N - K_T') / (sqrt2 d),
//   C44 = (K_N + K_T') / (sqrt2 d),  K_T' = K_T - F / d (geometric term on),
// so that B = (C11 + 2 C12) / 3 = (2 sqrt2 / 3) K_N / d (docs/physics.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dynamics/contact_view.hpp"
#include "elasticity/stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "protocols/preparation.hpp"
#include "session/setup.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_moduli {
using namespace packwave;

TEST(Moduli, FccLatticeMatchesTheAffineClosedForm) {
  const Material m = test::glass();
  const HertzMindlinParams law = test::law_of(m, 0.3, 0.98);
  for (double rel : {1e-4, 1e-2}) {
    const double h = rel * m.diameter, d = m.diameter - h;
    const Simulation sim = test::fcc_lattice(m, law, 2, h, 1e-9);
    const double kn = law.normal_stiffness(0.25 * m.diameter, h);
    const double f = law.normal_force(0.25 * m.diameter, h);
    for (bool tangential : {true, false})
      for (bool geometric : {false, true}) {
        StiffnessOptions opt;
        opt.tangential = tangential;
        opt.geometric = geometric;
        const Moduli mod = compute_moduli(sim, opt);
        ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
        const double kt = (tangential ? law.tangential_ratio() * kn : 0.0) - (geometric ? f / d : 0.0);
        const double c11 = std::sqrt(2.0) * (kn + kt) / d, c12 = (kn - kt) / (std::sqrt(2.0) * d),
                     c44 = (kn + kt) / (std::sqrt(2.0) * d);
        // Rounding only (the overlap h = a - |r| carries eps a / h).
        const double tol = 1e-12 / rel * c11;
        Mat6 expected = Mat6::Zero();
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) expected(a, b) = a == b ? c11 : c12;
        for (int a = 3; a < 6; ++a) expected(a, a) = c44;
        EXPECT_LT((mod.stiffness - expected).cwiseAbs().maxCoeff(), tol) << tangential << geometric;
        // Affine: relaxation changes nothing.
        EXPECT_LT((mod.affine_stiffness - expected).cwiseAbs().maxCoeff(), tol);
        if (!geometric) {
          EXPECT_NEAR(mod.bulk, 2.0 * std::sqrt(2.0) / 3.0 * kn / d, tol);
        }
        // The effective-medium estimate is the lattice's B (z = 12) as h/a -> 0;
        // it uses a where the lattice has d = a - h, an error of order h/a.
        EXPECT_NEAR(mod.bulk_emt, 2.0 * std::sqrt(2.0) / 3.0 * kn / d, 5.0 * rel * mod.bulk_emt);
        const double rho = mod.density;
        EXPECT_NEAR(mod.v_p, std::sqrt((mod.bulk + 4.0 * mod.shear / 3.0) / rho), 1e-12 * mod.v_p);
      }
  }
}

TEST(Moduli, DoNotDependOnTheGrainDiameter) {
  // The same packing built at two diameters (all lengths scaled by 3): Hertz
  // stiffnesses scale as the length, moduli as stiffness / length.
  auto build = [](double diameter) {
    const Material m = test::glass(diameter);
    return test::dense_random(m, test::law_of(m, 0.3, 0.98), 150, 0.66, 11, 0.0, 0.0);
  };
  // Not an equilibrium state, so without the geometric term (which makes the
  // matrix of an unbalanced packing indefinite).
  StiffnessOptions opt;
  opt.geometric = false;
  const Moduli small = compute_moduli(build(0.35e-3), opt), large = compute_moduli(build(1.05e-3), opt);
  ASSERT_EQ(small.status, ModuliStatus::Ok) << small.message;
  ASSERT_EQ(large.status, ModuliStatus::Ok) << large.message;
  // Rounding of the overlaps and of the solve: 1e-9 relative.
  EXPECT_NEAR(small.bulk, large.bulk, 1e-9 * small.bulk);
  EXPECT_NEAR(small.shear, large.shear, 1e-9 * small.shear);
  EXPECT_NEAR(small.v_p, large.v_p, 1e-9 * small.v_p);
  EXPECT_LE(small.shear, small.shear_voigt);
  EXPECT_LE(small.bulk, small.bulk_voigt);
}

namespace {

/// A 200-grain frictionless (A) packing in equilibrium at 10 kPa, given
/// mu = 0.3 with F_T = 0 as the paper does before measuring moduli: no contact
/// is at the Coulomb bound, so small probes are elastic.
const Simulation& equilibrated_a() {
  static const Simulation sim = [] {
    Config cfg;
    cfg.preparation.grains = 200;
    cfg.preparation.seed = 3;
    const PreparationPlan plan = preparation_plan(cfg, Protocol::A);
    Simulation s = make_gas_simulation(cfg, assembly_friction(plan));
    const PreparationOutcome out = prepare_packing(s, plan);
    EXPECT_TRUE(out.equilibrium);
    s.set_friction(cfg.contact.friction, true);
    return s;
  }();
  return sim;
}

/// The linear probes at the amplitude scaled to the state, with mu = 0.3.
LinearProbeParams scaled_probes() {
  LinearProbeParams params;
  params.probe.strain = 0.0;
  params.probe.friction = 0.3;
  return params;
}

}  // namespace

TEST(Moduli, StiffnessMatrixAgreesWithStrainProbes) {
  const Simulation& sim = equilibrated_a();
  const Moduli mod = compute_moduli(sim);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  StrainProbeParams probe;
  probe.strain = 1e-6;
  const StrainProbeResult st = strain_probe_moduli(sim, probe);
  ASSERT_TRUE(st.converged) << st.message;
  std::printf("matrix: B %.6g G %.6g  probes: B %.6g G %.6g  (%ld steps)\n", mod.bulk, mod.shear,
              bulk_modulus_of(st.stiffness), shear_modulus_of(st.stiffness), st.steps);
  std::printf("C11 %.6g / %.6g, C44 %.6g / %.6g\n", mod.stiffness(0, 0), st.stiffness(0, 0),
              mod.stiffness(3, 3), st.stiffness(3, 3));
  // Budget: pre-stress terms of the Cauchy stress ~ P / C ~ 1e-4; Hertz
  // non-linearity after the central difference ~ (e a / h)^2 ~ 2e-3; residual
  // forces 1e-7 a^2 P against stress increments ~ 1e-2 P. Bound: 1 %.
  const double scale = mod.stiffness.diagonal().maxCoeff();
  EXPECT_LT((mod.stiffness - st.stiffness).cwiseAbs().maxCoeff(), 1e-2 * scale);
  EXPECT_NEAR(bulk_modulus_of(st.stiffness), mod.bulk, 1e-2 * mod.bulk);
  EXPECT_NEAR(shear_modulus_of(st.stiffness), mod.shear, 1e-2 * mod.shear);
  // Relaxation lowers the energy: C below its affine bound.
  EXPECT_LT(mod.bulk, mod.bulk_voigt);
  EXPECT_LT(mod.shear, mod.shear_voigt);
}

TEST(Moduli, LinearProbesSayWhetherTheyMeasuredAModulus) {
  // The amplitude scaled to the state (1e-3 of its mean deflection h/a, about
  // 5e-8 here) with the relaxation bound scaled with it: the frictionless
  // assembly given mu = 0.3 responds linearly (the two amplitudes agree within
  // 1 %), and its probe C agrees with the stiffness matrix within 1 % on all
  // six diagonal entries (budget of the test above). A strain of 1e-4, far
  // beyond the elastic range (contacts slide and open), is reported as not
  // linear, with no modulus.
  const Simulation& sim = equilibrated_a();
  const Moduli mod = compute_moduli(sim);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  LinearProbeParams params = scaled_probes();
  const LinearProbeResult lin = linear_probe_moduli(sim, params);
  ASSERT_TRUE(lin.converged) << lin.message;
  EXPECT_TRUE(lin.linear) << lin.message;
  EXPECT_NEAR(lin.strain, 1e-3 * lin.mean_deflection, 1e-12);
  EXPECT_EQ(lin.elastic_range, lin.strain);
  const double scale = mod.stiffness.diagonal().maxCoeff();
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(lin.stiffness(k, k), mod.stiffness(k, k), 1e-2 * scale) << "C" << k + 1 << k + 1;
  params.probe.strain = 1e-4;
  const LinearProbeResult far = linear_probe_moduli(sim, params);
  ASSERT_TRUE(far.converged) << far.message;
  EXPECT_FALSE(far.linear);
  EXPECT_GT(far.nonlinearity, 1e-2);
  EXPECT_EQ(far.elastic_range, 0.0);
  EXPECT_EQ(far.stiffness, Mat6::Zero());
  // Beyond the elastic range the contacts slide: undone, the strain leaves part of its stress change.
  EXPECT_FALSE(far.elastic);
  EXPECT_GT(far.irreversibility, params.reversibility);
  EXPECT_NE(far.message.find("not elastic"), std::string::npos) << far.message;
  // Within it, the stress comes back (measured: 1e-5 on the 1000-grain A state).
  EXPECT_TRUE(lin.elastic);
  EXPECT_LT(lin.irreversibility, 1e-3);
  // Each side alone (every axis stretched, every axis compressed) is the
  // matrix's B too: F_T = 0 at the start, so the law's rescaling of F_T on
  // unloading has nothing to scale. Budget: the Hertz non-linearity of one
  // side, (1/4) of the overlaps' relative change (1e-3 here), and P / B.
  // Measured 1.0000 and 1.0001.
  const double extension = bulk_modulus_of(lin.stiffness_sides[0]) / mod.bulk;
  const double compression = bulk_modulus_of(lin.stiffness_sides[1]) / mod.bulk;
  std::printf("one-sided B / matrix B: extension %.5f compression %.5f\n", extension, compression);
  EXPECT_NEAR(extension, 1.0, 1e-3);
  EXPECT_NEAR(compression, 1.0, 1e-3);
}

TEST(Moduli, ProbesThatAgreeAtTwoAmplitudesButDoNotComeBackAreNotElastic) {
  // A 200-grain D state (seed 6) at 10 kPa: the probes at 6e-8 and 1.5e-8
  // agree within 0.7 % on every diagonal entry (the linearity bound is 1 %),
  // yet G is 3 % below the stiffness matrix's: undone, each strain leaves 5 %
  // of its stress change (contacts that slid, rearrangements along soft
  // modes), the same at both amplitudes. The check of two amplitudes alone
  // calls this linear; the reversal says it is not elastic, and no modulus is
  // reported (docs/physics.md, "Strain probes against the matrix").
  const Simulation sim = test::prepared_sample(Protocol::D, 200, 6);
  const Moduli mod = compute_moduli(sim);
  ASSERT_TRUE(has_moduli(mod.status)) << mod.message;
  LinearProbeParams params = scaled_probes();
  params.refinements = 0;
  const LinearProbeResult lin = linear_probe_moduli(sim, params);
  ASSERT_TRUE(lin.converged) << lin.message;
  EXPECT_LT(lin.nonlinearity, params.linearity);
  EXPECT_GT(1.0 - shear_modulus_of(lin.stiffness_last) / mod.shear, 0.02);
  EXPECT_GT(lin.irreversibility, 2.0 * params.reversibility);
  EXPECT_FALSE(lin.elastic);
  EXPECT_FALSE(lin.linear);
  EXPECT_EQ(lin.stiffness, Mat6::Zero());
  EXPECT_NE(lin.message.find("not elastic"), std::string::npos) << lin.message;
  params.probe.reversal = false;
  const LinearProbeResult blind = linear_probe_moduli(sim, params);
  EXPECT_TRUE(blind.linear) << blind.message;
}

TEST(Moduli, LinearProbesFindTheSmallElasticRangeOfAPoorlyCoordinatedState) {
  // A 200-grain D state (seed 5) at 10 kPa, assembled with mu = 0.3: some
  // contacts sit at the Coulomb bound and others open under a strain of
  // order 1e-3 <h>/a (5.8e-8 here), where the two amplitudes differ by 1.2 %.
  // The probes go down by 4 (one refinement) and are linear at 1.4e-8, where
  // their C agrees with the stiffness matrix on all six diagonal entries within
  // 1 % of each entry (measured: 0.5 % at most; the budget of the test above).
  // The pair's larger amplitude leaves more of its stress change than the
  // bound (0.5 %) when undone: the elastic range is the smaller one's.
  const Simulation sim = test::prepared_sample(Protocol::D, 200, 5);
  const Moduli mod = compute_moduli(sim);
  ASSERT_EQ(mod.status, ModuliStatus::Ok) << mod.message;
  LinearProbeParams params = scaled_probes();
  const LinearProbeResult lin = linear_probe_moduli(sim, params);
  ASSERT_TRUE(lin.converged) << lin.message;
  ASSERT_TRUE(lin.linear) << lin.message;
  EXPECT_LT(lin.strain, lin.first_strain);
  EXPECT_EQ(lin.elastic_range, lin.strain / params.ratio);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(lin.stiffness(k, k), mod.stiffness(k, k), 1e-2 * mod.stiffness(k, k))
        << "C" << k + 1 << k + 1;
  // The B excess of frictional states (docs/physics.md, "The tangential
  // rescaling and the B excess"): stretched, every contact unloads and its F_T
  // is scaled by K_T(new) / K_T(old) (contact/hertz_mindlin.hpp, step 2), a
  // term the matrix, linear in the loading branch, does not have; compressed,
  // none is. Measured here: extension 1.0138, compression 0.9966, their mean
  // (the central difference) 1.005. Bounds: the extension at least 0.5 %
  // above the matrix and 1 % above the compression (the scaling's part), the
  // compression within 0.5 % (that side's non-linearity and relaxation).
  const double extension = bulk_modulus_of(lin.stiffness_sides[0]) / mod.bulk;
  const double compression = bulk_modulus_of(lin.stiffness_sides[1]) / mod.bulk;
  std::printf("one-sided B / matrix B: extension %.5f compression %.5f\n", extension, compression);
  EXPECT_GT(extension - 1.0, 5e-3);
  EXPECT_GT(extension - compression, 1e-2);
  EXPECT_NEAR(compression, 1.0, 5e-3);
  // The same probes, same amplitude, with the law's step 2 switched off
  // (contact.tangential_unloading = "kept"; the matrix does not depend on it):
  // both sides are the matrix's B, and so is the central difference, within
  // the budget of the frictionless state above (1e-3; P / B is 1.5e-4 here).
  // Measured here: 1.0001 and 1.0001.
  // Only the one-sided C is read here: the reversal, which runs after each
  // side's stress is read (elasticity/strain_probe.cpp), is left out; the
  // sides are the same bits with or without it, at half the steps.
  Simulation kept = sim;
  kept.set_tangential_unloading(TangentialUnloading::Kept);
  StrainProbeParams kept_probe = params.at(lin.strain / params.ratio);
  kept_probe.reversal = false;
  const StrainProbeResult without = strain_probe_moduli(kept, kept_probe);
  ASSERT_TRUE(without.converged) << without.message;
  const double kept_extension = bulk_modulus_of(without.stiffness_sides[0]) / mod.bulk;
  const double kept_compression = bulk_modulus_of(without.stiffness_sides[1]) / mod.bulk;
  std::printf("without the rescaling: extension %.5f compression %.5f central %.5f\n", kept_extension,
              kept_compression, bulk_modulus_of(without.stiffness) / mod.bulk);
  EXPECT_NEAR(kept_extension, 1.0, 1e-3);
  EXPECT_NEAR(kept_compression, 1.0, 1e-3);
  EXPECT_NEAR(bulk_modulus_of(without.stiffness) / mod.bulk, 1.0, 1e-3);
  // Without refinement the same state says it is not linear, with no modulus.
  params.refinements = 0;
  const LinearProbeResult once = linear_probe_moduli(sim, params);
  ASSERT_TRUE(once.converged) << once.message;
  EXPECT_FALSE(once.linear);
  EXPECT_EQ(once.stiffness, Mat6::Zero());
}

TEST(Moduli, SlidingContactsCanBeGivenNoTangentialStiffness) {
  // StiffnessOptions::sliding_tangential scales K_T of the contacts at the
  // Coulomb bound (the lower bound of the pulse's speed, wave/pulse.hpp). A D
  // state (500 grains) with its friction lowered, F_T kept, to the median of
  // |F_T| / F_N^e over its force-carrying contacts: about half of them are then
  // at or past the bound (ContactView::sliding), and nothing the matrix reads
  // (positions, F_N^e, K_N, K_T) has changed. Independent reference: the
  // affine (Voigt) C44 summed over the contacts, with delta = E r for the
  // engineering shear e4 (E_yz = E_zy = e4 / 2, r = d n), no geometric term:
  //   C44 = (1/V) sum d^2 [K_N n_y^2 n_z^2 + K_T ((n_y^2 + n_z^2) / 4 - n_y^2 n_z^2)],
  // K_T taken as 0 on the sliding contacts. Rounding only: 1e-10 relative.
  Simulation sim = test::prepared_sample(Protocol::D, 500, 1);
  std::vector<double> ratio;
  for (const ContactView& c : touching_contacts(sim))
    if (c.carries_force()) ratio.push_back(c.tangential_force.norm() / c.normal_elastic);
  ASSERT_GT(ratio.size(), 1000u);
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  sim.set_friction(ratio[ratio.size() / 2], false);
  // The matrix leaves out rattlers (fewer than 2 force-carrying contacts,
  // recursively: elasticity/stiffness.hpp), so the sum does too.
  std::vector<ContactView> network;
  for (const ContactView& c : touching_contacts(sim))
    if (c.carries_force()) network.push_back(c);
  for (bool removed = true; removed;) {
    std::vector<int> count(static_cast<size_t>(sim.grains().size()), 0);
    for (const ContactView& c : network) ++count[c.i], ++count[c.j];
    const auto before = network.size();
    std::erase_if(network, [&](const ContactView& c) { return count[c.i] < 2 || count[c.j] < 2; });
    removed = network.size() != before;
  }
  Index sliding = 0, carrying = 0;
  double c44_stuck = 0.0, c44_free = 0.0;
  for (const ContactView& c : network) {
    ++carrying;
    sliding += c.sliding ? 1 : 0;
    const Vec3 n = c.normal;
    const double d2 = c.distance * c.distance, yz = n.y() * n.y() * n.z() * n.z();
    const double normal = c.normal_stiffness * d2 * yz;
    const double tangential = c.tangential_stiffness * d2 * ((n.y() * n.y() + n.z() * n.z()) / 4.0 - yz);
    c44_stuck += normal + tangential;
    c44_free += normal + (c.sliding ? 0.0 : tangential);
  }
  const double volume = sim.cell().volume();
  c44_stuck /= volume;
  c44_free /= volume;
  EXPECT_GT(sliding, carrying * 4 / 10);
  EXPECT_LT(sliding, carrying * 6 / 10);
  StiffnessOptions o;
  o.geometric = false;
  const Moduli stuck = compute_moduli(sim, o);
  o.sliding_tangential = 0.0;
  const Moduli free = compute_moduli(sim, o);
  ASSERT_EQ(stuck.status, ModuliStatus::Ok) << stuck.message;
  // Without the sliding contacts' K_T a mechanism of several grains is left,
  // which the strain does not excite: solved with the shift, and said so.
  ASSERT_EQ(free.status, ModuliStatus::Shifted) << free.message;
  std::printf("sliding %ld of %ld contacts; C44 affine %.6g -> %.6g, relaxed %.6g -> %.6g Pa\n",
              static_cast<long>(sliding), static_cast<long>(carrying), stuck.affine_stiffness(3, 3),
              free.affine_stiffness(3, 3), stuck.stiffness(3, 3), free.stiffness(3, 3));
  EXPECT_NEAR(stuck.affine_stiffness(3, 3), c44_stuck, 1e-10 * c44_stuck);
  EXPECT_NEAR(free.affine_stiffness(3, 3), c44_free, 1e-10 * c44_free);
  // Less stiffness in the network cannot stiffen the relaxed response.
  EXPECT_LT(free.stiffness(3, 3), stuck.stiffness(3, 3));
  EXPECT_LT(free.shear, stuck.shear);
  EXPECT_LE(free.bulk, stuck.bulk * (1.0 + 1e-12));
}

TEST(Moduli, WetPackingStiffnessMatrixAgreesWithStrainProbes) {
  // A 200-grain D packing prepared wet with 0.5 % of liquid (docs/physics.md,
  // section 15), in equilibrium at 10 kPa: its stiffness
  // matrix, bridges included (their pull in the geometric term, dF/ds of the
  // bridges between separated grains), against the linear probes of the same
  // state, which see the bridges through the dynamics. Budget of the dry
  // tests above: 1 % of the largest diagonal entry.
  Config cfg;
  cfg.capillary.liquid_content = 0.005;
  cfg.preparation.end_game = EndGame::Dynamics;
  cfg.preparation.grains = 200;
  cfg.preparation.seed = 3;
  const PreparationPlan plan = preparation_plan(cfg, Protocol::D);
  Simulation sim = make_gas_simulation(cfg, assembly_friction(plan));
  ASSERT_TRUE(prepare_packing(sim, plan).equilibrium);
  const BridgeSummary b = sim.bridges();
  ASSERT_GT(b.bridges, 0);
  ASSERT_GT(b.separated, 0);  // bridges that only the bridge terms hold
  const Moduli mod = compute_moduli(sim);
  ASSERT_TRUE(has_moduli(mod.status)) << mod.message;
  const LinearProbeResult lin = linear_probe_moduli(sim, scaled_probes());
  ASSERT_TRUE(lin.converged) << lin.message;
  EXPECT_TRUE(lin.linear) << lin.message;
  const double scale = mod.stiffness.diagonal().maxCoeff();
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(lin.stiffness(k, k), mod.stiffness(k, k), 1e-2 * scale) << "C" << k + 1 << k + 1;
  std::printf("wet: %ld bridges (%ld apart), capillary pressure %.4g Pa; B %.6g / %.6g, G %.6g / %.6g\n",
              static_cast<long>(b.bridges), static_cast<long>(b.separated), b.stress.trace() / 3.0, mod.bulk,
              bulk_modulus_of(lin.stiffness), mod.shear, shear_modulus_of(lin.stiffness));
}

}  // namespace packwave_test_moduli
