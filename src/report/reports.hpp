// The JSON documents of packwave's measurements: one owner for what
// `packwave info|moduli|prepare --json` print, summary.json holds and the
// Python package returns as dicts (python/packwave), so that the two cannot
// disagree. Keys and units are those of the README's command table.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analysis/packing_stats.hpp"
#include "dynamics/equilibrium.hpp"
#include "elasticity/christoffel.hpp"
#include "elasticity/stiffness.hpp"
#include "elasticity/strain_probe.hpp"
#include "io/json.hpp"
#include "io/path_table.hpp"
#include "protocols/preparation.hpp"
#include "protocols/pressure_path.hpp"
#include "wave/piston_pulse.hpp"
#include "wave/pulse.hpp"

namespace packwave {

/// The measurements of docs/physics.md, section 6 (grains, phi, stress [Pa], z, z*, ...).
[[nodiscard]] Json stats_json(const PackingStats& s);
/// Each residual over its scale (dynamics/equilibrium.hpp).
[[nodiscard]] Json residual_json(const EquilibriumResiduals& r);
/// The stiffness-matrix moduli (elasticity/stiffness.hpp): C, B, G [Pa], V_P, V_S [m/s], ...
[[nodiscard]] Json moduli_json(const Moduli& m);
/// What every condensation says: status, message, the network, the solve.
[[nodiscard]] Json stiffness_solve_json(const StiffnessSolve& m);
/// `packwave moduli --json` of a laboratory sample less the file's name
/// (elasticity/piston_stiffness.hpp): "sample": "pistons", the solve's
/// report, K_piston and K_piston_affine [N/m], M, G_piston and their affine
/// values [Pa], V_P = sqrt(M / rho), V_S = sqrt(G_piston / rho) [m/s], rho,
/// the height, the area, the wall contacts and the options.
[[nodiscard]] Json piston_stiffness_json(const PistonStiffness& m, const StiffnessOptions& options);

/// `packwave info --json` less the file's name and format: the measurements,
/// the cell [m], the step, the contact law and the integration.
[[nodiscard]] Json packing_info_json(const Simulation& sim, const PackingStats& s);

/// The velocities along x, y, z and each of `directions` (Christoffel, full C);
/// empty unless the moduli are Ok.
[[nodiscard]] std::vector<WaveVelocities> direction_velocities(const Moduli& m,
                                                               const std::vector<Vec3>& directions);

/// `packwave moduli --json` less the file's name: moduli_json, the state's
/// pressure, phi, z, z*, the options, the velocities, the anisotropy index and
/// the strain probes when run (a probe that is not linear gives null moduli).
[[nodiscard]] Json moduli_report_json(const Moduli& m, const PackingStats& s, const StiffnessOptions& options,
                                      const std::vector<WaveVelocities>& velocities,
                                      const std::optional<LinearProbeResult>& probe);

/// `packwave run --json` less the output's name: the steps of `report` in
/// `wall_seconds`, the speed (particle-steps per second, per thread), the
/// engine's memory per grain, the stress [Pa], phi, the time step, the status.
[[nodiscard]] Json run_report_json(const Simulation& sim, const RunReport& report, double wall_seconds);

/// What a preparation was asked for and what it cost (summary.json).
struct PreparationRecord {
  std::string protocol;
  long long seed = 0;
  double target_pressure = 0.0;  ///< [Pa]
  long steps = 0;                ///< steps of the whole procedure (over resumptions)
  /// Force evaluations of the whole procedure (over resumptions): its steps and
  /// the minimiser's evaluations.
  long force_evaluations = 0;
  bool resumed = false;
  double wall_seconds = 0.0;
  double time_step = 0.0;  ///< [s]
};
/// summary.json of `packwave prepare` less the state's path.
[[nodiscard]] Json preparation_summary_json(const Simulation& sim, const PackingStats& s,
                                            const PreparationOutcome& out, const PreparationRecord& record);

/// The row of path.csv of a finished step of a loading path: the measurements,
/// the residuals, the moduli (`moduli` empty: skipped), and along `axis` the
/// stresses, the cumulative strains from the lengths `l0` [m], K0, p, q,
/// eps_v, q/p, the friction angle, the anisotropy of the fabric and forces,
/// the orthotropic entries of C and the Christoffel velocities along x and z.
[[nodiscard]] PathRow path_row(const PathResult& r, const Simulation& s, const std::optional<Moduli>& moduli,
                               const Vec3& l0, int axis, const std::string& state);

/// DIR/pulse.json of `packwave pulse`: the sample, the source, the three
/// time-of-flight speeds beside the stiffness-matrix one, the dispersion, the
/// attenuation, the band gap of the copies, the energy balance and the warnings
/// (docs/physics.md, section 11).
[[nodiscard]] Json pulse_json(const PulseRecord& r, const PulseAnalysis& a, const PulseParams& p);
/// One picker's fit of pulse.json's "arrivals" (velocity null where none).
[[nodiscard]] Json arrival_fit_json(const ArrivalFit& f);
/// pulse.json's "dispersion": frequency, wavenumber, phase velocity, attenuation per point.
[[nodiscard]] Json dispersion_json(const std::vector<DispersionPoint>& points);
/// The three pickers' fits over a pulse's receivers and the first arrival's threshold.
[[nodiscard]] Json arrivals_json(const ArrivalFit& first_arrival, const ArrivalFit& envelope_peak,
                                 const ArrivalFit& cross_correlation, double threshold);
/// A pulse's source work and the sample's energies before and after it.
[[nodiscard]] Json pulse_energy_json(const PulseEnergy& energy);
/// pulse.json of a pulse between pistons (wave/piston_pulse.hpp): the
/// sample, the source, the times of flight piston to piston by each picker
/// and their speeds H / t ("velocity_first_break", "velocity_peak",
/// "velocity_xcorr"), the receivers' fits, the dispersion, the energy, the
/// warnings; "sample": "pistons".
[[nodiscard]] Json piston_pulse_json(const PistonPulseRecord& r, const PistonPulseAnalysis& a,
                                     const PulseParams& p);

/// DIR/signals.csv (and stresses.csv): `time` [s], then one column per
/// receiver, named by its distance from the source [m], holding its velocity
/// along the polarisation [m/s] (its stress sigma_ne [Pa]).
[[nodiscard]] std::string pulse_signals_csv(const Traces& t);

}  // namespace packwave
