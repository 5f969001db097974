// What a pulse (wave/pulse.hpp, docs/physics.md section 11) is asked to do,
// as a value the configuration holds without the engine: the wave, the
// source, the receivers, the absorbing layer, with the declared parameters of
// [pulse] (core/parameter.hpp).
#pragma once

#include <optional>

#include "core/names.hpp"
#include "core/parameter.hpp"
#include "wave/source_signal.hpp"

namespace packwave {

enum class WaveType { P, S };
template <>
struct EnumNames<WaveType> {
  static constexpr std::string_view what = "wave";
  static constexpr std::array table{std::pair{WaveType::P, "P"}, std::pair{WaveType::S, "S"}};
};

/// Where the pulse runs: in the periodic sample replicated along an axis
/// (wave/pulse.hpp), or piston to piston in a walled laboratory sample
/// (wave/piston_pulse.hpp); auto: between the pistons when the state has a
/// top piston and a floor.
enum class PulseSample { Auto, Periodic, Pistons };
template <>
struct EnumNames<PulseSample> {
  static constexpr std::string_view what = "pulse sample";
  static constexpr std::array table{std::pair{PulseSample::Auto, "auto"},
                                    std::pair{PulseSample::Periodic, "periodic"},
                                    std::pair{PulseSample::Pistons, "pistons"}};
};

struct PulseParams {
  // --- of the command (axis, wave, copies, signal, damping, duration, threads)
  int axis = 0;                 ///< 0, 1, 2: x, y, z
  WaveType wave = WaveType::P;  ///< P (along the axis) or S (polarised across it)
  int copies = 0;               ///< replicas along the axis; 0: enough for min_path
  SourceSignal signal = SourceSignal::Ricker;
  PulseSample sample = PulseSample::Auto;
  std::optional<double> damping_ratio;  ///< zeta during the pulse; none: the state's
  double duration = 0.0;                ///< [s]; 0: until the pulse has passed the last receiver
  int threads = 1;                      ///< 0: auto_threads
  // --- declared parameters ([pulse] of the configuration)
  double wavelength = 20.0;         ///< dominant wavelength [mean diameters]
  double amplitude = 1e-7;          ///< peak strain V0 / V_C of the emitted wave [-]
  long receivers = 16;              ///< receiver slabs
  double min_path = 60.0;           ///< path the default copies make at least [mean diameters]
  double slab = 1.0;                ///< thickness of the source and receiver slabs [mean diameters]
  double sponge_wavelengths = 2.0;  ///< length of the absorbing layer [wavelengths]
  double sponge_strength = 2.0;     ///< gamma_max / (2 pi f) [-]
  double margin_wavelengths = 0.5;  ///< gap between the last receiver and the layer [wavelengths]
  double arrival_threshold = 0.1;   ///< first arrival: |v| reaches this fraction of the receiver's peak [-]
  double band_fraction = 0.1;       ///< the band: source spectrum above this fraction of its peak [-]
  long sine_cycles = 3;             ///< cycles of the sine burst
  long samples_per_period = 40;     ///< samples of the traces per period 1/f
  double duration_factor = 1.5;     ///< default duration: pulse length + this x path / V_C [-]
  bool inverted_pair = true;        ///< send +V0 and -V0 and keep the half difference
  double sliding_tolerance = 0.01;  ///< warn when the sliding bound is this far below V_C [-]
  /// Between pistons: the source's frequency [Hz]; 0: from the wavelength.
  double piston_frequency = 5e5;

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.signal,
          ParameterSpec{"signal", "-",
                        "source wavelet: ricker (peak frequency f) or sine-burst (pulse.sine_cycles "
                        "cycles at f, Hann window)"});
    visit(p.sample, ParameterSpec{"sample", "-",
                                  "where the pulse runs: periodic (the sample replicated along the axis), "
                                  "pistons (top piston to floor of a laboratory sample) or auto (pistons "
                                  "when the state has them)"});
    visit(p.piston_frequency,
          ParameterSpec{"piston_frequency", "Hz",
                        "between pistons: the source's peak frequency (the paper's transducers: 500 kHz); "
                        "0: from pulse.wavelength",
                        0.0, 1e9});
    visit(p.wavelength, ParameterSpec{"wavelength", "-",
                                      "dominant wavelength of the source, in mean grain diameters (frequency "
                                      "from the stiffness-matrix speed along the axis)",
                                      2.0, 1e6});
    visit(p.amplitude, ParameterSpec{"amplitude", "-",
                                     "peak strain V0 / V of the emitted wave (linear response: "
                                     "docs/physics.md, section 11)",
                                     0.0, 1e-3, true});
    visit(p.receivers, ParameterSpec{"receivers", "-", "receiver slabs, at equal distances", 2.0, 1000.0});
    visit(p.min_path, ParameterSpec{"min_path", "-",
                                    "path from the source to the last receiver that the default number of "
                                    "copies reaches, in mean diameters",
                                    1.0, kNoBound});
    visit(p.slab, ParameterSpec{"slab", "-", "thickness of the source and receiver slabs, in mean diameters",
                                0.2, 10.0});
    visit(p.sponge_wavelengths,
          ParameterSpec{"sponge_wavelengths", "-",
                        "length of the absorbing layer at the far end, in wavelengths", 0.5, 10.0});
    visit(p.sponge_strength,
          ParameterSpec{"sponge_strength", "-",
                        "largest damping rate of the absorbing layer, in units of 2 pi f (choice)", 0.0,
                        100.0});
    visit(p.margin_wavelengths,
          ParameterSpec{"margin_wavelengths", "-",
                        "gap between the last receiver and the absorbing layer, in wavelengths", 0.0, 10.0});
    visit(p.arrival_threshold,
          ParameterSpec{"arrival_threshold", "-",
                        "first-arrival picker: |v| reaches this fraction of the receiver's largest |v|", 0.0,
                        1.0, true, true});
    visit(p.band_fraction,
          ParameterSpec{"band_fraction", "-",
                        "the pulse's band: where the source spectrum is above this fraction of its peak", 0.0,
                        1.0, true, true});
    visit(p.sine_cycles,
          ParameterSpec{"sine_cycles", "-", "cycles of the sine burst (Hann window)", 2.0, 100.0});
    visit(p.samples_per_period,
          ParameterSpec{"samples_per_period", "-", "samples of the traces per period 1/f", 8.0, 10000.0});
    visit(p.duration_factor,
          ParameterSpec{"duration_factor", "-",
                        "default duration: source length + this x (path / stiffness speed)", 1.0, 100.0});
    visit(p.inverted_pair, ParameterSpec{"inverted_pair", "-",
                                         "send the pulse with +V0 and -V0 and keep the half difference "
                                         "(cancels the residual forces' motion and the even orders)"});
    visit(p.sliding_tolerance,
          ParameterSpec{"sliding_tolerance", "-",
                        "warn when the stiffness-matrix speed with the sliding contacts' K_T at zero is more "
                        "than this fraction below the plain one (docs/physics.md, section 11)",
                        0.0, 1.0});
  }
};

}  // namespace packwave
