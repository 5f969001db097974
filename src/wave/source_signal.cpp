#include "wave/source_signal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace packwave {

namespace {
constexpr double kPi = std::numbers::pi;

double ricker_w(double f, double tau) {
  const double a = kPi * kPi * f * f;
  return (1.0 - 2.0 * a * tau * tau) * std::exp(-a * tau * tau);
}
double ricker_W(double f, double tau) {
  const double a = kPi * kPi * f * f;
  return tau * std::exp(-a * tau * tau);
}
double burst_W(double omega, double big_omega, double t) {
  return -std::cos(omega * t) / (2.0 * omega) +
         0.25 * (std::cos((omega + big_omega) * t) / (omega + big_omega) +
                 std::cos((omega - big_omega) * t) / (omega - big_omega));
}
}  // namespace

double Wavelet::value(double t) const {
  if (kind == SourceSignal::Ricker) return ricker_w(frequency, t - 1.5 / frequency);
  const double period = cycles / frequency;
  if (t <= 0.0 || t >= period) return 0.0;
  const double s = std::sin(kPi * t / period);
  return std::sin(2.0 * kPi * frequency * t) * s * s;
}

double Wavelet::integral(double t) const {
  if (kind == SourceSignal::Ricker) {
    const double t0 = 1.5 / frequency;
    return ricker_W(frequency, t - t0) - ricker_W(frequency, -t0);
  }
  const double period = cycles / frequency;
  const double omega = 2.0 * kPi * frequency;
  const double big = 2.0 * kPi / period;
  const double tc = std::clamp(t, 0.0, period);
  return burst_W(omega, big, tc) - burst_W(omega, big, 0.0);
}

double Wavelet::length() const { return kind == SourceSignal::Ricker ? 3.0 / frequency : cycles / frequency; }

double Wavelet::relative_spectrum(double nu) const {
  nu = std::abs(nu);
  if (kind == SourceSignal::Ricker) {
    // |FT| of the Ricker wavelet is proportional to (nu/f)^2 exp(-(nu/f)^2),
    // largest (1/e) at nu = f.
    const double r = (nu / frequency) * (nu / frequency);
    return r * std::exp(1.0 - r);
  }
  // Hann-windowed burst: three shifted sinc-like lobes; evaluated numerically
  // (a sum over 512 points of the window), relative to its value at f.
  auto amplitude = [&](double v) {
    const double period = cycles / frequency;
    const int n = 512;
    double re = 0.0, im = 0.0;
    for (int k = 0; k < n; ++k) {
      const double t = (k + 0.5) * period / n;
      const double w = value(t);
      re += w * std::cos(2.0 * kPi * v * t);
      im -= w * std::sin(2.0 * kPi * v * t);
    }
    return std::hypot(re, im);
  };
  return std::min(1.0, amplitude(nu) / amplitude(frequency));
}

}  // namespace packwave
