// The source wavelets of a pulse (docs/physics.md, section 11): the velocity
// v(t) = V0 w(t) imposed on the source slab, and its displacement
// u(t) = V0 W(t), W' = w, W(0) = 0, in closed form, so that the imposed
// displacement over one step is exact (Simulation's ImposedMotion).
//   Ricker, peak frequency f, centred at t0 = 1.5 / f (w(0) ~ 1e-8):
//     w = (1 - 2 a tau^2) exp(-a tau^2),   W = tau exp(-a tau^2) - W(-t0),
//     a = pi^2 f^2, tau = t - t0; its spectrum peaks at f.
//   Sine burst of n cycles at f, Hann window, 0 <= t <= T = n / f:
//     w = sin(omega t) sin^2(pi t / T),
//     W = -cos(omega t) / (2 omega) + [cos((omega + Omega) t) / (omega + Omega)
//         + cos((omega - Omega) t) / (omega - Omega)] / 4 - W(0),  Omega = 2 pi / T;
//     W(T) = W(0): the source comes back where it started, as the Ricker does.
// The Ricker's largest |w| is 1 (at tau = 0), so V0 is the peak particle
// velocity of the emitted plane wave and V0 / c its peak strain; the window
// lowers the burst's to 0.94 (3 cycles).
#pragma once

#include <string>

#include "core/names.hpp"

namespace packwave {

enum class SourceSignal { Ricker, SineBurst };
/// pulse.signal, `packwave pulse --signal`.
template <>
struct EnumNames<SourceSignal> {
  static constexpr std::string_view what = "source signal";
  static constexpr std::array table{std::pair{SourceSignal::Ricker, "ricker"},
                                    std::pair{SourceSignal::SineBurst, "sine-burst"}};
};

struct Wavelet {
  SourceSignal kind = SourceSignal::Ricker;
  double frequency = 1.0;  ///< peak (Ricker) or carrier (sine burst) frequency f [Hz]
  int cycles = 3;          ///< sine burst: cycles n (>= 2)

  /// w(t) [-], |w| <= 1.
  [[nodiscard]] double value(double t) const;
  /// W(t) = integral of w from 0 to t [s].
  [[nodiscard]] double integral(double t) const;
  /// The time after which w is zero (sine burst) or below 1e-8 (Ricker) [s].
  [[nodiscard]] double length() const;
  /// |FFT of w| at frequency nu, relative to its maximum over nu [-]: the band
  /// of the pulse is where this is above a fraction (pulse.band_fraction).
  [[nodiscard]] double relative_spectrum(double nu) const;
};

}  // namespace packwave
