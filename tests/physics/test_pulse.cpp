// Pulses through packings (wave/pulse.hpp, docs/physics.md section 11) against
// closed forms and independent computations.
//
// FCC lattice along [100]: the (100) planes, A/2 apart, each grain touching 4
// grains of each neighbouring plane at 45 degrees; a longitudinal displacement
// u of one plane against the next stretches each such contact by u/sqrt2
// normally and u/sqrt2 tangentially, an axial force (K_N + K_T')/2 u per
// contact, 2 (K_N + K_T') u per grain: a chain of masses m and springs
// 2 (K_N + K_T') at spacing A/2, whence
//     omega(k) = 2 sqrt(2 (K_N + K_T') / m) |sin(k A / 4)|,
// and, as k -> 0, V = sqrt((K_N + K_T') / m) A / sqrt2 = sqrt(C11 / rho) with
// the C11 of tests/physics/test_moduli.cpp (K_T' = K_T - F_N / d with the
// geometric term, which the dynamics has). By symmetry the wave drives no
// rotation. The lattice is the one of the elasticity tests (2 cubic cells a
// side), repeated 64 times along x (181 diameters).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/state_file.hpp"
#include "support/packings.hpp"
#include "wave/pulse.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_pulse {
using namespace packwave;

namespace {

struct Fcc {
  Material m = test::glass();
  double h = 1e-4 * m.diameter;
  double d = m.diameter - h;
  double a = std::sqrt(2.0) * d;  // cubic lattice constant A

  [[nodiscard]] Simulation lattice(double mu) const {
    return test::fcc_lattice(m, test::law_of(m, mu, 0.0), 2, h, 2e-8);
  }
  [[nodiscard]] double spring(const Simulation& s) const {  // K_N + K_T'
    const HertzMindlinParams& law = s.law();
    const double kn = law.normal_stiffness(0.25 * m.diameter, h);
    return kn + law.tangential_ratio() * kn - law.normal_force(0.25 * m.diameter, h) / d;
  }
  [[nodiscard]] double omega(const Simulation& s, double k) const {
    return 2.0 * std::sqrt(2.0 * spring(s) / s.grains().mass[0]) * std::abs(std::sin(k * a / 4.0));
  }
  [[nodiscard]] double speed(const Simulation& s) const {
    return std::sqrt(spring(s) / s.grains().mass[0]) * a / std::sqrt(2.0);
  }
};

PulseParams lattice_pulse(double wavelength) {
  PulseParams p;
  p.axis = 0;
  p.copies = 64;
  p.wavelength = wavelength;
  p.inverted_pair = false;  // a perfect lattice has no residual forces
  return p;
}

}  // namespace

TEST(Pulse, FccTimeOfFlightIsTheLongWaveSpeed) {
  const Fcc fcc;
  const Simulation sim = fcc.lattice(0.3);
  const PulseParams p = lattice_pulse(20.0);
  const PulseRecord r = run_pulse(sim, p);
  ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
  const double v = fcc.speed(sim);
  // The stiffness matrix's speed is the closed form's (test_moduli: rounding).
  EXPECT_NEAR(r.velocity_stiffness, v, 1e-6 * v);
  const PulseAnalysis a = analyse_pulse(r, p);
  std::printf("V %.2f: first arrival %.2f, envelope %.2f, xcorr %.2f m/s\n", v, a.first_arrival.velocity,
              a.envelope_peak.velocity, a.cross_correlation.velocity);
  // The 2 %: at a wavelength of 20 diameters the band reaches k A/4 =
  // 0.16, where the group velocity is 1.3 % below V (the envelope travels at
  // it); measured: +0.07 %, -1.0 %, -0.35 %.
  EXPECT_NEAR(a.first_arrival.velocity, v, 0.02 * v);
  EXPECT_NEAR(a.envelope_peak.velocity, v, 0.02 * v);
  EXPECT_NEAR(a.cross_correlation.velocity, v, 0.02 * v);
  EXPECT_TRUE(a.warnings.empty()) << a.warnings.front();
  // The receivers' stress against their velocity: sigma = rho V v for a plane
  // wave (the impedance), at the peak of the middle receiver, to 2 %.
  {
    const size_t mid = r.traces.value.size() / 2;
    double vmax = 0.0, smax = 0.0;
    for (size_t k = 0; k < r.traces.value[mid].size(); ++k) {
      vmax = std::max(vmax, std::abs(r.traces.value[mid][k]));
      smax = std::max(smax, std::abs(r.stress.value[mid][k]));
    }
    std::printf("impedance: sigma / v = %.4g against rho V = %.4g Pa s/m\n", smax / vmax, r.density * v);
    EXPECT_NEAR(smax / vmax, r.density * v, 0.02 * r.density * v);
  }
  // The absorbing layer: nothing reaches the last receiver before the direct
  // pulse (the backward wave crosses the layer first): under 1 % of its peak
  // before t = x / V - 1.2 / f (the Ricker's leading edge is 1e-3 of its peak there).
  const auto& last = r.traces.value.back();
  double peak = 0.0, early = 0.0;
  const double t_early = r.traces.distance.back() / v - 1.2 / r.wavelet.frequency;
  for (size_t k = 0; k < last.size(); ++k) {
    peak = std::max(peak, std::abs(last[k]));
    if (double(k) * r.traces.interval < t_early) early = std::max(early, std::abs(last[k]));
  }
  EXPECT_LT(early, 0.01 * peak);
  // Without the layer the backward wave, round the periodic length, arrives first.
  PulseParams open = p;
  open.sponge_strength = 0.0;
  const PulseRecord o = run_pulse(sim, open);
  double early_open = 0.0;
  for (size_t k = 0; k < o.traces.value.back().size(); ++k)
    if (double(k) * o.traces.interval < t_early)
      early_open = std::max(early_open, std::abs(o.traces.value.back()[k]));
  EXPECT_GT(early_open, 0.3 * peak);
}

TEST(Pulse, FccDispersionFollowsTheLatticeClosedForm) {
  const Fcc fcc;
  const Simulation sim = fcc.lattice(0.3);
  const PulseParams p = lattice_pulse(8.0);  // band up to k A / 4 = 0.66
  const PulseRecord r = run_pulse(sim, p);
  ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
  const PulseAnalysis a = analyse_pulse(r, p);
  const double v = fcc.speed(sim);
  int quarter = 0;
  double worst = 0.0, slowest = v;
  for (const DispersionPoint& q : a.dispersion) {
    const double ka4 = q.wavenumber * fcc.a / 4.0;
    if (ka4 > std::numbers::pi / 8.0) continue;  // the first quarter of the zone, k < pi / (2 A)
    ++quarter;
    const double expected = fcc.omega(sim, q.wavenumber) / q.wavenumber;
    worst = std::max(worst, std::abs(q.phase_velocity / expected - 1.0));
    slowest = std::min(slowest, q.phase_velocity);
  }
  std::printf(
      "%d points in the first quarter of the zone: largest relative deviation %.2e, slowest %.2f "
      "of V %.2f m/s\n",
      quarter, worst, slowest, v);
  ASSERT_GE(quarter, 10);
  // The issue asks for 3 %; the deviations measured are under 1.2e-3 but at one
  // frequency near the low end of the band (-5.4e-3, where the Ricker's
  // spectrum is a tenth of its peak): 1 % still tells the lattice's curve from
  // a constant speed, which is 2.6 % above it at the end of the quarter.
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(slowest, 0.985 * v);
}

TEST(Pulse, SourceWorkIsTheEnergyTheSampleGained) {
  // No damping, no absorbing layer. Velocity Verlet conserves
  // U(x_n) + sum m v_{n-1/2} . v_{n+1/2} / 2 exactly for linear forces, and the
  // trapezoidal work of the imposed displacement is then the change of that
  // energy exactly (docs/physics.md, section 11); the Hertz law's curvature
  // and rounding are what remains.
  const Fcc fcc;
  PulseParams p = lattice_pulse(20.0);
  p.sponge_strength = 0.0;
  p.amplitude = 1e-6;
  {
    // Frictionless (F_T = 0): a conservative law. Measured 1.5e-7.
    const PulseRecord r = run_pulse(fcc.lattice(0.0), p);
    ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
    const double mismatch = (r.energy.final - r.energy.initial - r.energy.work) / r.energy.work;
    const double plain =
        (r.energy.elastic_final + r.energy.kinetic_final - r.energy.initial - r.energy.work) / r.energy.work;
    std::printf("frictionless: work %.4e J, mismatch %.2e (with the plain kinetic energy %.2e)\n",
                r.energy.work, mismatch, plain);
    EXPECT_GT(r.energy.work, 0.0);
    EXPECT_LT(std::abs(mismatch), 1e-5);
  }
  {
    // With friction the incremental tangential law dF_T = K_T(h) dxi is not
    // the gradient of |F_T|^2 / (2 K_T): the balance is off by
    // -sum int |F_T|^2 dK_T / (2 K_T^2), of relative order dh / h, i.e. in
    // proportion to the amplitude (the lattice starts at F_T = 0). Measured:
    // 1.7e-3 at 1e-7 (dh/h = 1e-3), 8.6e-4 at 5e-8.
    double m[2];
    int k = 0;
    for (double amplitude : {1e-7, 5e-8}) {
      p.amplitude = amplitude;
      const PulseRecord r = run_pulse(fcc.lattice(0.3), p);
      ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
      m[k++] = (r.energy.final - r.energy.initial - r.energy.work) / r.energy.work;
    }
    std::printf("frictional: mismatch %.2e at 1e-7, %.2e at 5e-8\n", m[0], m[1]);
    EXPECT_LT(std::abs(m[0]), 5e-3);
    EXPECT_NEAR(m[0] / m[1], 2.0, 0.4);
  }
}

TEST(Pulse, RandomPackingTimeOfFlightIsTheStiffnessMatrixSpeed) {
  // The D packing of `packwave prepare --protocol D --grains 500 --seed 1` at
  // 10 kPa made 16 times longer (122 diameters, a path of 60 to the last
  // receiver, pulse.min_path's default), a wavelength of 25 diameters, the
  // state's damping (zeta 0.98). Measured against the stiffness-matrix speeds
  // (P 273.2, S 154.0 m/s): cross-correlation +0.8 %, -0.3 %; envelope peak
  // -2.0 %, -4.2 %; first arrival +26 %, +13 % (and on the 1000-grain state,
  // 155 diameters, a path of 90, 2.5 times the cost: +1.4 %, -1.5 %; +0.2 %,
  // -3.3 %; +25 %, +14 %). The strong damping (Q about 7-9) broadens the
  // pulse as it goes, which moves the envelope's peak back and a threshold at
  // a fixed fraction of each receiver's own peak forward: the
  // cross-correlation, which compares whole waveforms, is the picker to use;
  // the tolerances are 3 % and 6 % (the measured scatter over the states of
  // docs/physics.md, section 11, is up to 2.6 % and 4.2 % at 10 kPa, the 4.2 %
  // this state's S envelope); the first arrival only bounds the speed from
  // above.
  const Simulation sim = test::prepared_sample(Protocol::D, 500, 1);
  for (WaveType w : {WaveType::P, WaveType::S}) {
    PulseParams p;
    p.axis = 2;
    p.wave = w;
    p.copies = 16;
    p.wavelength = 25.0;
    const PulseRecord r = run_pulse(sim, p);
    ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
    const PulseAnalysis a = analyse_pulse(r, p);
    const double v = r.velocity_stiffness;
    std::printf("%s: stiffness %.2f, xcorr %.2f, envelope %.2f, first arrival %.2f m/s; even/odd %.3f\n",
                to_string(w), v, a.cross_correlation.velocity, a.envelope_peak.velocity,
                a.first_arrival.velocity, r.even_over_odd);
    EXPECT_NEAR(a.cross_correlation.velocity, v, 0.03 * v);
    EXPECT_NEAR(a.envelope_peak.velocity, v, 0.06 * v);
    EXPECT_GT(a.first_arrival.velocity, 0.97 * v);
  }
}

TEST(Pulse, HalfTheAmplitudeGivesHalfTheSignal) {
  // Linearity on the 500-grain D state at 10 kPa, 16 copies, a wavelength of
  // 25 diameters, P: max |s(A) - 2 s(A/2)| / max |s(A)| measured 2.7e-3 at
  // the default peak strain A = 1e-7 (the inverted pair has taken out the
  // residual forces' motion and the even orders; what is left is the cubic
  // order, 3/4 of it in the difference). Test: 1 %. On the 1000-grain state
  // the same measure is 9.6e-3 (docs/physics.md, section 11): that state is
  // nearer the edge of its linear range at 1e-7.
  const Simulation sim = test::prepared_sample(Protocol::D, 500, 1);
  PulseParams p;
  p.axis = 2;
  p.copies = 16;
  p.wavelength = 25.0;
  const PulseRecord r = run_pulse(sim, p);
  PulseParams half = p;
  half.amplitude = 0.5 * p.amplitude;
  const PulseRecord h = run_pulse(sim, half);
  ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
  ASSERT_EQ(h.status, PulseStatus::Ok) << h.message;
  double peak = 0.0, diff = 0.0;
  for (size_t q = 0; q < r.traces.value.size(); ++q)
    for (size_t k = 0; k < r.traces.value[q].size(); ++k) {
      peak = std::max(peak, std::abs(r.traces.value[q][k]));
      diff = std::max(diff, std::abs(r.traces.value[q][k] - 2.0 * h.traces.value[q][k]));
    }
  std::printf("linearity: max |s(A) - 2 s(A/2)| / max |s(A)| = %.2e\n", diff / peak);
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(diff, 0.01 * peak);
}

TEST(Pulse, PhaseVelocityOfADisorderedPackingDropsAtShorterWavelengths) {
  // tests/data/D4000_long_z.pwstate: `packwave prepare --protocol D --grains
  // 4000 --aspect 1,1,4 --seed 1` (December 2026; 9.2 x 9.1 x 42.4 diameters,
  // Phi 0.591, 1.49 million steps, 12 minutes: stored, not remade). Three
  // copies along z (127 diameters, 12 000 grains, receivers over a path of 64)
  // put the copies' first band gap at a wavelength of 2 L0 = 85 diameters, far
  // from the band studied here, wavelengths of 15 to 35 diameters (a
  // 1000-grain cube's copies have theirs at 19.5: docs/physics.md, section
  // 11). An S pulse at a wavelength of 25. The phase velocity of a disordered
  // packing falls as the wavelength nears the grains' scale (the FCC lattice's
  // closed form, by contrast, is flat to 0.3 % at these wavelengths).
  // Measured: a least-squares line of the phase velocity against 1 /
  // wavelength falls by 7.2 % from 35 to 15 diameters, the points scattered
  // about it by 0.9 % rms (2.6 % at most), 22 points; four copies (a path of
  // 107 diameters, 1.5 times the cost) give 9.1 % and 0.8 % (1.4 %): the shorter
  // path measures the phases less well, the fall is there at both. Asserted:
  // a fall of at least 4 % and at least 4 times the scatter (7.8 times here),
  // the scatter under 2 %: a speed flat to the scatter, as the lattice's,
  // fails both.
  // (20 % of this state's contacts are at the Coulomb bound: they set the
  // level 6.5 % below V_C, not the trend; with a friction no contact reaches,
  // the fall is the same, 154.2 to 141.7 m/s: docs/physics.md, section 11.)
  const Simulation sim = load_state(std::string(PACKWAVE_TEST_DATA) + "/D4000_long_z.pwstate");
  PulseParams p;
  p.axis = 2;
  p.wave = WaveType::S;
  p.copies = 3;
  p.wavelength = 25.0;
  const PulseRecord r = run_pulse(sim, p);
  ASSERT_EQ(r.status, PulseStatus::Ok) << r.message;
  const PulseAnalysis a = analyse_pulse(r, p);
  const double v = a.cross_correlation.velocity;
  ASSERT_GT(v, 0.0);
  // The points of the band at wavelengths (v / f) of 15 to 35 diameters.
  std::vector<double> x, y;  // 1 / wavelength [1/diameter], phase velocity [m/s]
  for (const DispersionPoint& d : a.dispersion) {
    const double lambda = v / d.frequency / r.diameter;
    if (lambda >= 15.0 && lambda <= 35.0) {
      x.push_back(1.0 / lambda);
      y.push_back(d.phase_velocity);
    }
  }
  ASSERT_GE(x.size(), 10u);
  const auto n = static_cast<double>(x.size());
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (size_t k = 0; k < x.size(); ++k) sx += x[k], sy += y[k], sxx += x[k] * x[k], sxy += x[k] * y[k];
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), intercept = (sy - slope * sx) / n;
  double ss = 0.0;
  for (size_t k = 0; k < x.size(); ++k) ss += std::pow(y[k] - (intercept + slope * x[k]), 2);
  const double scatter = std::sqrt(ss / n) / (sy / n);
  const double long_end = intercept + slope / 35.0, short_end = intercept + slope / 15.0;
  const double fall = (long_end - short_end) / long_end;
  std::printf(
      "S phase velocity %.2f m/s at 35 diameters, %.2f at 15: fall %.3f, scatter %.4f (%zu points; "
      "xcorr %.2f, V_C %.2f m/s, sliding contacts %.3f)\n",
      long_end, short_end, fall, scatter, x.size(), v, r.velocity_stiffness, r.sliding_fraction);
  EXPECT_GT(fall, 0.04);
  EXPECT_GT(fall, 4.0 * scatter);
  EXPECT_LT(scatter, 0.02);
}

}  // namespace packwave_test_pulse
