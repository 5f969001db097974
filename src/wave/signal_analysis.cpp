#include "wave/signal_analysis.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace packwave {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Complex = std::complex<double>;

size_t padded_size(size_t n, size_t factor) {
  size_t m = 1;
  while (m < factor * n) m <<= 1;
  return m;
}

/// The signal tapered over its last tenth (cosine) and zero-padded to m.
std::vector<Complex> tapered(const std::vector<double>& s, size_t m) {
  std::vector<Complex> out(m, 0.0);
  const size_t n = s.size();
  const size_t taper = std::max<size_t>(1, n / 10);
  for (size_t k = 0; k < n; ++k) {
    double w = 1.0;
    if (k + taper >= n) w = 0.5 * (1.0 + std::cos(kPi * double(k + taper - n + 1) / double(taper)));
    out[k] = s[k] * w;
  }
  return out;
}

std::vector<Complex> spectrum(const std::vector<double>& s, size_t m) {
  Eigen::FFT<double> fft;
  std::vector<Complex> out;
  const std::vector<Complex> in = tapered(s, m);
  fft.fwd(out, in);
  return out;
}

/// Peak position of samples y[k-1], y[k], y[k+1] by a parabola, in samples from k.
double parabolic_offset(double ym, double y0, double yp) {
  const double d = ym - 2.0 * y0 + yp;
  if (d >= 0.0) return 0.0;
  return std::clamp(0.5 * (ym - yp) / d, -0.5, 0.5);
}

ArrivalFit fit_times(const Traces& t, std::vector<double> times) {
  ArrivalFit f;
  std::vector<double> x, y;
  for (size_t r = 0; r < times.size(); ++r)
    if (std::isfinite(times[r])) {
      x.push_back(t.distance[r]);
      y.push_back(times[r]);
    }
  f.times = std::move(times);
  f.used = static_cast<int>(x.size());
  if (x.size() < 2) return f;
  const LineFit l = fit_line(x, y);
  f.intercept = l.intercept;
  f.rms_residual = l.rms;
  f.velocity = l.slope > 0.0 ? 1.0 / l.slope : 0.0;
  return f;
}

double index_time(const Traces& t, double k) { return t.start + k * t.interval; }

}  // namespace

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit l;
  const size_t n = x.size();
  if (n == 0) return l;
  double mx = 0.0, my = 0.0;
  for (size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= double(n);
  my /= double(n);
  double sxx = 0.0, sxy = 0.0;
  for (size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  l.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  l.intercept = my - l.slope * mx;
  double ss = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const double e = y[k] - l.intercept - l.slope * x[k];
    ss += e * e;
  }
  l.rms = std::sqrt(ss / double(n));
  return l;
}

std::vector<double> envelope(const std::vector<double>& s) {
  const size_t n = s.size();
  if (n == 0) return {};
  const size_t m = padded_size(n, 2);
  Eigen::FFT<double> fft;
  std::vector<Complex> in(m, 0.0), spec, z;
  for (size_t k = 0; k < n; ++k) in[k] = s[k];
  fft.fwd(spec, in);
  // Analytic signal: positive frequencies doubled, negative ones removed.
  for (size_t k = 1; k < m / 2; ++k) spec[k] *= 2.0;
  for (size_t k = m / 2 + 1; k < m; ++k) spec[k] = 0.0;
  fft.inv(z, spec);
  std::vector<double> e(n);
  for (size_t k = 0; k < n; ++k) e[k] = std::abs(z[k]);
  return e;
}

ArrivalFit first_arrival(const Traces& t, double threshold) {
  std::vector<double> times(t.value.size(), kNaN);
  for (size_t r = 0; r < t.value.size(); ++r) {
    const auto& s = t.value[r];
    double peak = 0.0;
    for (double v : s) peak = std::max(peak, std::abs(v));
    if (peak <= 0.0) continue;
    const double level = threshold * peak;
    for (size_t k = 0; k < s.size(); ++k)
      if (std::abs(s[k]) >= level) {
        double frac = 0.0;
        if (k > 0) {
          const double a = std::abs(s[k - 1]), b = std::abs(s[k]);
          frac = b > a ? (level - a) / (b - a) : 0.0;
        }
        times[r] = index_time(t, double(k) - 1.0 + frac + (k == 0 ? 1.0 : 0.0));
        break;
      }
  }
  return fit_times(t, std::move(times));
}

ArrivalFit envelope_peak(const Traces& t) {
  std::vector<double> times(t.value.size(), kNaN);
  for (size_t r = 0; r < t.value.size(); ++r) {
    const std::vector<double> e = envelope(t.value[r]);
    if (e.size() < 3) continue;
    const size_t k = static_cast<size_t>(std::max_element(e.begin(), e.end()) - e.begin());
    if (e[k] <= 0.0) continue;
    double off = 0.0;
    if (k > 0 && k + 1 < e.size()) off = parabolic_offset(e[k - 1], e[k], e[k + 1]);
    times[r] = index_time(t, double(k) + off);
  }
  return fit_times(t, std::move(times));
}

ArrivalFit cross_correlation(const Traces& t) {
  std::vector<double> times(t.value.size(), kNaN);
  if (t.value.empty()) return fit_times(t, times);
  const size_t n = t.value[0].size();
  const size_t m = padded_size(n, 2);
  Eigen::FFT<double> fft;
  auto plain = [&](const std::vector<double>& s) {
    std::vector<Complex> in(m, 0.0), out;
    for (size_t k = 0; k < s.size(); ++k) in[k] = s[k];
    fft.fwd(out, in);
    return out;
  };
  const std::vector<Complex> x1 = plain(t.value[0]);
  for (size_t r = 0; r < t.value.size(); ++r) {
    std::vector<Complex> xr = plain(t.value[r]);
    for (size_t k = 0; k < m; ++k) xr[k] *= std::conj(x1[k]);
    std::vector<Complex> c;
    fft.inv(c, xr);
    // c[l] = sum_k s_1[k] s_r[k + l]: lags l = 0 .. m/2 - 1, then negative ones.
    size_t best = 0;
    for (size_t k = 1; k < m; ++k)
      if (c[k].real() > c[best].real()) best = k;
    if (c[best].real() <= 0.0) continue;
    const double off =
        parabolic_offset(c[(best + m - 1) % m].real(), c[best].real(), c[(best + 1) % m].real());
    const double lag = (best < m / 2 ? double(best) : double(best) - double(m)) + off;
    times[r] = lag * t.interval;
  }
  return fit_times(t, std::move(times));
}

std::vector<DispersionPoint> dispersion(const Traces& t, double nu_lo, double nu_hi, double v_guess,
                                        int points) {
  std::vector<DispersionPoint> out;
  if (t.value.size() < 2 || v_guess <= 0.0 || nu_hi <= nu_lo || points < 1) return out;
  const size_t n = t.value[0].size();
  const size_t m = padded_size(n, 4);
  std::vector<std::vector<Complex>> spec;
  for (const auto& s : t.value) spec.push_back(spectrum(s, m));
  const double dnu = 1.0 / (double(m) * t.interval);
  const size_t k_lo = static_cast<size_t>(std::ceil(nu_lo / dnu));
  const size_t k_hi = std::min(static_cast<size_t>(std::floor(nu_hi / dnu)), m / 2 - 1);
  if (k_hi < k_lo || k_lo == 0) return out;
  const size_t stride = std::max<size_t>(1, (k_hi - k_lo + 1) / static_cast<size_t>(points));
  for (size_t k = k_lo; k <= k_hi; k += stride) {
    const double nu = double(k) * dnu;
    double wave = 2.0 * kPi * nu / v_guess;
    double sxx = 0.0, sxp = 0.0;
    std::vector<double> dx, lna;
    bool ok = true;
    for (size_t r = 1; r < t.value.size(); ++r) {
      const double d = t.distance[r] - t.distance[0];
      const Complex cross = spec[r][k] * std::conj(spec[0][k]);
      if (std::abs(cross) == 0.0) {
        ok = false;
        break;
      }
      // arg(X_r X_1^*) = -k d, unwrapped against the k of the nearer receivers.
      const double predicted = -wave * d;
      double res = std::arg(cross) - predicted;
      res -= 2.0 * kPi * std::round(res / (2.0 * kPi));
      const double phase = predicted + res;
      sxx += d * d;
      sxp += d * phase;
      wave = -sxp / sxx;
      dx.push_back(d);
      lna.push_back(std::log(std::abs(spec[r][k]) / std::abs(spec[0][k])));
    }
    if (!ok || wave <= 0.0) continue;
    DispersionPoint p;
    p.frequency = nu;
    p.wavenumber = wave;
    p.phase_velocity = 2.0 * kPi * nu / wave;
    // ln(|X_r| / |X_1|) = -alpha d, fitted through the origin.
    double sdl = 0.0;
    for (size_t q = 0; q < dx.size(); ++q) sdl += dx[q] * lna[q];
    p.attenuation = -sdl / sxx;
    out.push_back(p);
  }
  return out;
}

double spectral_centroid(const Traces& t, int r) {
  const auto& s = t.value.at(static_cast<size_t>(r));
  const size_t m = padded_size(s.size(), 4);
  const std::vector<Complex> x = spectrum(s, m);
  const double dnu = 1.0 / (double(m) * t.interval);
  double num = 0.0, den = 0.0;
  for (size_t k = 1; k < m / 2; ++k) {
    const double a = std::abs(x[k]);
    num += a * double(k) * dnu;
    den += a;
  }
  return den > 0.0 ? num / den : 0.0;
}

double amplitude_at(const Traces& t, int r, double nu) {
  const auto& s = t.value.at(static_cast<size_t>(r));
  const std::vector<Complex> x = tapered(s, s.size());
  Complex sum = 0.0;
  for (size_t k = 0; k < x.size(); ++k)
    sum += x[k] * std::polar(1.0, -2.0 * kPi * nu * double(k) * t.interval);
  return std::abs(sum) * t.interval;
}

Attenuation attenuation(const Traces& t, double velocity) {
  Attenuation a;
  std::vector<double> x, y;
  for (size_t r = 0; r < t.value.size(); ++r) {
    const std::vector<double> e = envelope(t.value[r]);
    const double peak = e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
    a.amplitude.push_back(peak);
    if (peak > 0.0) {
      x.push_back(t.distance[r]);
      y.push_back(std::log(peak));
    }
  }
  if (x.size() >= 2) a.alpha = -fit_line(x, y).slope;
  if (!t.value.empty()) a.frequency = spectral_centroid(t, 0);
  if (a.alpha > 0.0 && velocity > 0.0) a.q = kPi * a.frequency / (a.alpha * velocity);
  return a;
}

}  // namespace packwave
