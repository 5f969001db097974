// analyse_pulse() (wave/pulse.hpp): the readings of a pulse's traces, by the
// pure functions of wave/signal_analysis.hpp, apart from the run that made them.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wave/pulse.hpp"

namespace packwave {

Band pulse_band(const Wavelet& w, double fraction) {
  const double f = w.frequency;
  Band b{f, f};
  for (double nu = f; nu > 0.0; nu -= f / 200.0)
    if (w.relative_spectrum(nu) >= fraction) b.low = nu;
  for (double nu = f; nu < 10.0 * f; nu += f / 200.0)
    if (w.relative_spectrum(nu) >= fraction) b.high = nu;
  return b;
}

PulseAnalysis analyse_pulse(const PulseRecord& rec, const PulseParams& p) {
  PulseAnalysis a;
  if (rec.status != PulseStatus::Ok || rec.traces.value.empty()) return a;
  const Traces& t = rec.traces;
  a.first_arrival = first_arrival(t, p.arrival_threshold);
  a.envelope_peak = envelope_peak(t);
  a.cross_correlation = cross_correlation(t);
  const Band band = pulse_band(rec.wavelet, p.band_fraction);
  a.band_low = band.low;
  a.band_high = band.high;
  const double v = a.cross_correlation.velocity > 0.0 ? a.cross_correlation.velocity : rec.velocity_stiffness;
  a.dispersion = dispersion(t, a.band_low, a.band_high, v);
  a.attenuation = attenuation(t, v);
  if (rec.copies > 1) {
    BandGap b;
    b.wavelength = 2.0 * rec.period_length;
    b.frequency = v / b.wavelength;
    b.in_band = b.frequency <= a.band_high;
    if (b.frequency < 0.5 / t.interval) {
      const int last = static_cast<int>(t.value.size()) - 1;
      auto ratio = [&](double nu) { return amplitude_at(t, last, nu) / amplitude_at(t, 0, nu); };
      const double around = 0.5 * (ratio(0.8 * b.frequency) + ratio(1.2 * b.frequency));
      if (around > 0.0) b.transmission_dip = ratio(b.frequency) / around;
    }
    if (b.in_band)
      a.warnings.push_back(fmt::format(
          "the pulse's band (up to {:.4g} Hz, wavelengths down to {:.1f} diameters) reaches the first band "
          "gap of "
          "the replicated sample, at {:.4g} Hz (wavelength 2 L0 = {:.1f} diameters): the copies make the "
          "medium "
          "periodic and scatter waves there{}; use a longer wavelength or a sample made long "
          "(packwave prepare --aspect)",
          a.band_high, v / a.band_high / rec.diameter, b.frequency, b.wavelength / rec.diameter,
          b.transmission_dip
              ? fmt::format(" (transmission there {:.3f} of its neighbours')", *b.transmission_dip)
              : ""));
    a.band_gap = b;
  }
  if (p.inverted_pair && rec.even_over_odd > 0.05)
    a.warnings.push_back(fmt::format(
        "the even part of the response is {:.3g} of the odd one: the residual forces of the state or a "
        "nonlinear response (contacts opening or sliding) are not small against the pulse; a larger "
        "amplitude or a state closer to equilibrium would tell which",
        rec.even_over_odd));
  if (rec.velocity_stiffness_sliding < (1.0 - p.sliding_tolerance) * rec.velocity_stiffness)
    a.warnings.push_back(fmt::format(
        "{:.1f} % of the contacts are at the Coulomb bound: the stiffness matrix holds them stuck, the pulse "
        "can make them slide; the matrix's {:.4g} m/s is then an upper bound of the time of flight, {} "
        "(docs/physics.md, section 11)",
        100.0 * rec.sliding_fraction, rec.velocity_stiffness,
        rec.velocity_stiffness_sliding > 0.01 * rec.velocity_stiffness
            ? fmt::format("and {:.4g} m/s (their K_T at zero) a lower one", rec.velocity_stiffness_sliding)
            : std::string("and with their K_T at zero the network would have no stiffness for this wave")));
  auto spread = [&](const ArrivalFit& fit, const char* name) {
    if (fit.used < 2 || fit.velocity <= 0.0)
      a.warnings.push_back(fmt::format("the {} picker found no arrival on enough receivers", name));
  };
  spread(a.first_arrival, "first-arrival");
  spread(a.envelope_peak, "envelope-peak");
  spread(a.cross_correlation, "cross-correlation");
  return a;
}

}  // namespace packwave
