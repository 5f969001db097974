// The wavelets and the readings of traces (wave/source_signal.hpp,
// wave/signal_analysis.hpp) on synthetic traces whose answers are known.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "wave/signal_analysis.hpp"
#include "wave/source_signal.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_wave_signals {
using namespace packwave;

namespace {
constexpr double kPi = std::numbers::pi;
}

TEST(Wavelet, IntegralIsTheDisplacementOfTheVelocity) {
  for (SourceSignal kind : {SourceSignal::Ricker, SourceSignal::SineBurst}) {
    const Wavelet w{kind, 1000.0, 3};
    // Simpson's rule on w against the closed-form W, to 1e-9 of max |W|.
    const int n = 20000;
    const double h = w.length() / n;
    double sum = 0.0, worst = 0.0, scale = 0.0, peak = 0.0;
    for (int k = 0; k < n; k += 2) {
      sum += h / 3.0 * (w.value(k * h) + 4.0 * w.value((k + 1) * h) + w.value((k + 2) * h));
      worst = std::max(worst, std::abs(sum - w.integral((k + 2) * h)));
      scale = std::max(scale, std::abs(sum));
      peak = std::max(peak, std::abs(w.value((k + 1) * h)));
    }
    EXPECT_LT(worst, 1e-9 * scale) << to_string(kind);
    // The Ricker's peak is 1; the 3-cycle burst's, under its window, 0.937.
    EXPECT_NEAR(peak, kind == SourceSignal::Ricker ? 1.0 : 0.937, 1e-3);
    // Back where it started: no net displacement of the source.
    EXPECT_LT(std::abs(w.integral(w.length())), 1e-7 * scale);
    EXPECT_NEAR(w.relative_spectrum(1000.0), 1.0, 0.02);
  }
}

TEST(Traces, PickersFindTheSpeedOfATranslatedPulse) {
  // s_i(t) = exp(-alpha x_i) w(t - x_i / V): a non-dispersive, attenuated pulse.
  const Wavelet w{SourceSignal::Ricker, 2000.0, 3};
  const double v = 300.0, alpha = 2.0;
  Traces t;
  t.interval = 1.0 / (2000.0 * 50);
  for (int r = 0; r < 8; ++r) t.distance.push_back(0.01 + 0.02 * r);
  const int n = 4000;
  for (double x : t.distance) {
    std::vector<double> s(n);
    for (int k = 0; k < n; ++k) s[k] = std::exp(-alpha * x) * w.value(k * t.interval - x / v);
    t.value.push_back(s);
  }
  // A shift keeps the shape: every picker gives V (to the interpolation, 1e-4).
  EXPECT_NEAR(first_arrival(t, 0.1).velocity, v, 1e-4 * v);
  EXPECT_NEAR(envelope_peak(t).velocity, v, 1e-4 * v);
  EXPECT_NEAR(cross_correlation(t).velocity, v, 1e-4 * v);
  const Attenuation a = attenuation(t, v);
  EXPECT_NEAR(a.alpha, alpha, 1e-3 * alpha);
  ASSERT_TRUE(a.q.has_value());
  EXPECT_NEAR(*a.q, kPi * a.frequency / (a.alpha * v), 1e-12 * *a.q);
  EXPECT_GT(a.frequency, 2000.0);  // the centroid of a Ricker's spectrum is above its peak
  EXPECT_LT(a.frequency, 2500.0);
  // Non-dispersive: the phase velocity is V across the band.
  for (const DispersionPoint& p : dispersion(t, 1000.0, 4000.0, v)) {
    EXPECT_NEAR(p.phase_velocity, v, 1e-3 * v) << p.frequency;
    EXPECT_NEAR(p.attenuation, alpha, 0.02 * alpha) << p.frequency;
  }
}

TEST(Traces, DispersionRecoversAPrescribedPhaseVelocity) {
  // Built in the frequency domain: X_i(nu) = W(nu) exp(-i k(nu) x_i) with
  // c(nu) = c0 (1 - 0.1 (nu / nu0)^2): receivers 1.8 wavelengths apart at the
  // top of the band, 16 from the first to the last, so the phases must be
  // unwrapped from the nearer receivers (the first spacing within pi of the
  // guess c0: wave/signal_analysis.hpp).
  const double c0 = 250.0, nu0 = 4000.0, dt = 1.0 / 80000.0;
  const int n = 4096;
  Traces t;
  t.interval = dt;
  for (int r = 0; r < 10; ++r) t.distance.push_back(0.005 + 0.1 * r);
  const Wavelet w{SourceSignal::Ricker, 2000.0, 3};
  std::vector<std::complex<double>> spec(n);
  for (int k = 0; k < n; ++k) {
    std::complex<double> sum = 0.0;
    for (int q = 0; q < 400; ++q) sum += w.value(q * dt) * std::polar(1.0, -2.0 * kPi * k * q / n);
    spec[k] = sum;
  }
  auto phase_velocity = [&](double nu) { return c0 * (1.0 - 0.1 * (nu / nu0) * (nu / nu0)); };
  for (double x : t.distance) {
    std::vector<double> s(n / 2);
    for (int q = 0; q < n / 2; ++q) {
      std::complex<double> sum = spec[0];
      for (int k = 1; k < n / 2; ++k) {
        const double nu = k / (n * dt);
        sum +=
            2.0 * spec[k] * std::polar(1.0, 2.0 * kPi * k * q / n - 2.0 * kPi * nu * x / phase_velocity(nu));
      }
      s[q] = sum.real() / n;
    }
    t.value.push_back(s);
  }
  const auto points = dispersion(t, 1000.0, 4000.0, c0);
  ASSERT_GT(points.size(), 10u);
  for (const DispersionPoint& p : points)
    EXPECT_NEAR(p.phase_velocity, phase_velocity(p.frequency), 2e-3 * c0) << p.frequency;
}

}  // namespace packwave_test_wave_signals
