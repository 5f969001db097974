// What a laboratory reads from the traces of a pulse (docs/physics.md,
// section 11): pure functions of the receivers' signals, sampled at a uniform
// interval, and their distances from the source.
//   * Time of flight by three pickers, each fitted over the receivers by least
//     squares, t_i = t_0 + x_i / V:
//       first arrival: the first time |s_i| reaches `threshold` times the
//         receiver's own largest |s_i| (linear interpolation between samples);
//       envelope peak: the largest |s_i + i H[s_i]| (analytic signal by FFT,
//         parabolic interpolation of the peak);
//       cross-correlation: the lag of the largest correlation of s_i with the
//         first receiver's s_1 (parabolic interpolation), with t_1 = 0.
//   * Dispersion: per frequency nu of the band, the phase of the cross
//     spectrum X_i X_1^* = |..| exp(-i k (x_i - x_1)) gives the wavenumber k
//     by a least-squares fit over the receivers, each phase unwrapped against
//     the k fitted on the nearer receivers (starting from 2 pi nu / V_xcorr),
//     so that no receiver spacing needs to be below half a wavelength; the
//     phase velocity is 2 pi nu / k. The amplitude ratio |X_i| / |X_1| gives
//     the attenuation alpha(nu) (ln |X_i| = c - alpha x_i).
//   * Attenuation of the pulse: alpha from the envelope peaks
//     (ln A_i = c - alpha x_i), and the quality factor Q = pi nu / (alpha V)
//     (Aki & Richards, Quantitative Seismology, 2002, s.5.5) at the
//     spectral centroid nu of the first receiver.
// Spectra are of the signals tapered over their last tenth (a cosine taper) and
// zero-padded to a power of two at least 4 times their length.
#pragma once

#include <complex>
#include <optional>
#include <vector>

namespace packwave {

struct Traces {
  double interval = 0.0;                   ///< sampling interval [s]
  double start = 0.0;                      ///< time of the first sample [s]
  std::vector<double> distance;            ///< x_i of each receiver [m], increasing
  std::vector<std::vector<double>> value;  ///< s_i(t_k) [receiver][sample]
};

struct ArrivalFit {
  std::vector<double> times;  ///< per receiver [s] (NaN where none was found)
  double velocity = 0.0;      ///< 1 / slope of the fit [m/s]; 0 when there is none
  double intercept = 0.0;     ///< t_0 [s]
  double rms_residual = 0.0;  ///< of the fitted times [s]
  int used = 0;               ///< receivers in the fit
};

[[nodiscard]] ArrivalFit first_arrival(const Traces& t, double threshold);
[[nodiscard]] ArrivalFit envelope_peak(const Traces& t);
[[nodiscard]] ArrivalFit cross_correlation(const Traces& t);

/// |s + i H[s]| (analytic signal), same length as s.
[[nodiscard]] std::vector<double> envelope(const std::vector<double>& s);

struct DispersionPoint {
  double frequency = 0.0;       ///< nu [Hz]
  double wavenumber = 0.0;      ///< k [rad/m]
  double phase_velocity = 0.0;  ///< 2 pi nu / k [m/s]
  double attenuation = 0.0;     ///< alpha(nu) [1/m] (negative: the amplitude grew)
};

/// Points at up to `points` frequencies evenly spaced in [nu_lo, nu_hi];
/// v_guess starts the unwrapping (the cross-correlation velocity).
[[nodiscard]] std::vector<DispersionPoint> dispersion(const Traces& t, double nu_lo, double nu_hi,
                                                      double v_guess, int points = 40);

/// The spectral centroid of receiver r's signal [Hz].
[[nodiscard]] double spectral_centroid(const Traces& t, int r);

/// The amplitude spectrum |X_r(nu)| of receiver r at frequency nu (tapered,
/// zero-padded as above; by direct summation, for a few frequencies).
[[nodiscard]] double amplitude_at(const Traces& t, int r, double nu);

struct Attenuation {
  double alpha = 0.0;             ///< amplitude decay [1/m]
  std::optional<double> q;        ///< quality factor; none when alpha <= 0
  double frequency = 0.0;         ///< nu of Q [Hz]
  std::vector<double> amplitude;  ///< envelope peak per receiver
};
[[nodiscard]] Attenuation attenuation(const Traces& t, double velocity);

/// Least squares y = a + b x; returns {a, b, rms residual}.
struct LineFit {
  double intercept = 0.0, slope = 0.0, rms = 0.0;
};
[[nodiscard]] LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace packwave
