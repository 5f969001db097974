// The laboratory's measurement in the dynamics: a pulse sent through a packing
// and recorded at receivers, as a transducer pair does in an oedometer
// (docs/physics.md, section 11; Agnolin et al., the paper of
// ../shared/seed, sections on the experiments).
//
// The sample: the state repeated `copies` times along one axis
// (dynamics/replicate.hpp, contacts and histories kept), the cell held fixed,
// periodic across the axis. Along the axis x in [0, L) (L = copies L0, x the
// reduced coordinate times the distance between the cell's lattice planes):
//   [0, slab)                     the source: its grains' displacement is
//                                 imposed, u(t) = e V0 W(t) (wave/source_signal.hpp),
//                                 e the axis (P) or the next axis (S: x->y,
//                                 y->z, z->x), spin held at 0;
//   [slab, path_end]              the receivers: N slabs of one `slab` thickness,
//                                 centred at equal distances, each recording the
//                                 mass-weighted mean velocity of its grains along e
//                                 and its stress sigma_ne (the contacts' share);
//   (path_end, L - sponge)        a margin of half a wavelength;
//   [L - sponge, L)               the far end, an absorbing layer ("sponge") of
//                                 `sponge_wavelengths` wavelengths: a viscous
//                                 damping of every grain's velocity and spin at
//                                 the rate gamma(xi) = gamma_max sin^2(pi xi),
//                                 xi in [0, 1] across the layer, gamma_max =
//                                 sponge_strength 2 pi f. It takes the wave the
//                                 source sends backwards (into the layer behind
//                                 it, across the periodic boundary) and the one
//                                 that has passed the receivers, each entering
//                                 through a ramp smooth on the scale of a
//                                 wavelength, so neither comes back round the
//                                 periodic length (measured: tests/physics/test_pulse.cpp).
// The frequency follows from the wavelength and the stiffness-matrix speed of
// the same wave along the same axis (Christoffel, elasticity/christoffel.hpp):
// f = V_C / (wavelength <2R>). During the pulse the contacts keep their
// damping (pulse.damping, else the state's zeta); the numerical accelerators
// of the approach to rest (global and free-grain damping) are off.
// With `inverted_pair` the pulse is sent twice, with V0 and -V0, from the same
// state, and the traces are the half difference: the motion the residual
// forces of an equilibrium within tolerance would cause, and every even order
// of the response, cancel; the half sum is reported as `even_over_odd`.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/names.hpp"
#include "core/parameter.hpp"
#include "dynamics/simulation.hpp"
#include "wave/pulse_params.hpp"
#include "wave/signal_analysis.hpp"
#include "wave/source_signal.hpp"

namespace packwave {

/// Work and energy of the first (+V0) run [J]: the source's work on the
/// sample, W = -sum_steps (F_b(n) + F_b(n+1))/2 . (u_b(n+1) - u_b(n)) over the
/// source grains b, and the sample's energy E = U + D (U the elastic energy
/// of the contacts, D the kinetic energy of the grains that are not imposed,
/// in velocity Verlet's form D = sum m v_{n-1/2} . v_{n+1/2} / 2, which makes
/// E_end - E_start = W exact for linear forces: docs/physics.md, section 11).
struct PulseEnergy {
  double work = 0.0;
  double initial = 0.0;
  double final = 0.0;
  double kinetic_final = 0.0;  ///< plain sum m v^2 / 2 at the end
  double elastic_initial = 0.0, elastic_final = 0.0;
};

/// D of PulseEnergy: the kinetic energy at the half steps around the current
/// one, sum m v_n^2/2 - dt^2/8 F_n^2/m (and the same for the spins), for the
/// grains not marked in `imposed` (one entry per grain; empty: none imposed).
[[nodiscard]] double verlet_kinetic(const Simulation& sim, const std::vector<char>& imposed);

enum class PulseStatus { Ok, NoStiffness, NumericalTrouble, Stopped };
template <>
struct EnumNames<PulseStatus> {
  static constexpr std::string_view what = "pulse status";
  static constexpr std::array table{std::pair{PulseStatus::Ok, "ok"},
                                    std::pair{PulseStatus::NoStiffness, "no_stiffness"},
                                    std::pair{PulseStatus::NumericalTrouble, "numerical_trouble"},
                                    std::pair{PulseStatus::Stopped, "stopped"}};
};

struct PulseRecord {
  PulseStatus status = PulseStatus::Ok;
  std::string message;
  // The sample and the source
  int copies = 1;
  Index grains = 0;
  double length = 0.0;         ///< L [m]
  double period_length = 0.0;  ///< L0, the length of one copy [m]
  double diameter = 0.0;       ///< mean grain diameter <2R> [m]
  Vec3 direction = Vec3::UnitX();
  Vec3 polarization = Vec3::UnitX();
  double velocity_stiffness = 0.0;  ///< Christoffel speed of the wave along the axis [m/s]
  /// Force-carrying contacts of the state at the Coulomb bound, as a fraction [-].
  double sliding_fraction = 0.0;
  /// The same speed with the sliding contacts' K_T set to zero
  /// (StiffnessOptions::sliding_tangential = 0): the lower bound the sliding
  /// allows; 0 when that matrix has no moduli [m/s].
  double velocity_stiffness_sliding = 0.0;
  double density = 0.0;  ///< [kg/m^3]
  Wavelet wavelet;
  double source_velocity = 0.0;  ///< V0 [m/s]
  double damping_ratio = 0.0;    ///< zeta during the pulse
  Index source_grains = 0, sponge_grains = 0;
  std::vector<Index> receiver_grains;
  double path_end = 0.0;      ///< [m] from the source's centroid
  double sponge_start = 0.0;  ///< [m] from the source's centroid
  // The run
  double time_step = 0.0;
  long sample_every = 1;
  long steps = 0;   ///< per run
  int threads = 1;  ///< of the replicated sample's runs (auto measured on it)
  double duration = 0.0;
  Traces traces;  ///< receivers' velocity along the polarisation [m/s]
  /// The receivers' stress sigma_ne (n the direction, e the polarisation),
  /// positive in compression, its change from the state's [Pa]: for a plane
  /// wave travelling along +n, sigma = rho V v (P and S alike).
  Traces stress;
  double slab = 0.0;           ///< slab thickness [m]
  double even_over_odd = 0.0;  ///< max |half sum| / max |half difference| (inverted pair)
  PulseEnergy energy;
};

/// The length besides the path that a pulse needs, in mean diameters: the
/// source slab, the first receiver's offset (1.5 slabs), the margin and the
/// absorbing layer (the header).
[[nodiscard]] double pulse_overhead(const PulseParams& params);
/// The copies of a sample `period` mean diameters long along the axis:
/// params.copies, or by default enough for params.min_path plus the overhead.
[[nodiscard]] int pulse_copies(const PulseParams& params, double period);

/// The status of a pulse whose run ended with `report`: Ok when it went to its
/// end, else NumericalTrouble (with the run's message) or Stopped; `message`
/// is set when not Ok.
[[nodiscard]] PulseStatus pulse_run_status(const RunReport& report, std::string& message);

/// The pulse's band [Hz]: where the wavelet's spectrum is above `fraction`
/// of its peak, scanned on a grid of f / 200 up to 10 f.
struct Band {
  double low = 0.0, high = 0.0;
};
[[nodiscard]] Band pulse_band(const Wavelet& wavelet, double fraction);

/// Called now and then with the fraction done; return false to stop.
using PulseProgress = std::function<bool(double fraction)>;

/// Send the pulse (the header). Bad parameters (copies too few for the path,
/// a wavelength under 2 diameters): InputError; the rest is a status.
[[nodiscard]] PulseRecord run_pulse(const Simulation& state, const PulseParams& params,
                                    const PulseProgress& progress = {});

/// What the traces say (wave/signal_analysis.hpp), with the warnings of a
/// measurement outside its range.
struct BandGap {
  double frequency = 0.0;   ///< first Bragg frequency of the replicated medium, V / (2 L0) [Hz]
  double wavelength = 0.0;  ///< 2 L0 [m]
  bool in_band = false;     ///< the pulse's band reaches it
  std::optional<double> transmission_dip;  ///< |X_N/X_1| there over its mean at 0.8 and 1.2 times it
};
struct PulseAnalysis {
  ArrivalFit first_arrival, envelope_peak, cross_correlation;
  std::vector<DispersionPoint> dispersion;
  Attenuation attenuation;
  double band_low = 0.0, band_high = 0.0;  ///< [Hz]
  std::optional<BandGap> band_gap;         ///< none with one copy
  std::vector<std::string> warnings;
};
[[nodiscard]] PulseAnalysis analyse_pulse(const PulseRecord& record, const PulseParams& params);

}  // namespace packwave
