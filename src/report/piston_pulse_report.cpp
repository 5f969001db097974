// pulse.json of a pulse between pistons and the static stiffness of the same
// sample (report/reports.hpp: piston_pulse_json, piston_stiffness_json).
#include <cmath>

#include "report/reports.hpp"

namespace packwave {

Json piston_pulse_json(const PistonPulseRecord& r, const PistonPulseAnalysis& a, const PulseParams& p) {
  auto or_null = [](double v) { return v > 0.0 && std::isfinite(v) ? Json(v) : Json(nullptr); };
  auto time = [](double t) { return std::isfinite(t) ? Json(t) : Json(nullptr); };
  auto pick = [&](const PistonPick& k) {
    return Json{{"source", time(k.source)},
                {"detector", time(k.detector)},
                {"time_of_flight", or_null(k.time_of_flight)},
                {"velocity", or_null(k.velocity)}};
  };
  Json j;
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["sample"] = "pistons";
  j["wave"] = to_string(r.wave);
  j["signal"] = to_string(r.wavelet.kind);
  j["grains"] = r.grains;
  j["height"] = r.height;
  j["area"] = r.area;
  j["diameter"] = r.diameter;
  j["height_over_diameter"] = r.diameter > 0.0 ? r.height / r.diameter : 0.0;
  j["polarization"] = {r.polarization.x(), r.polarization.y(), r.polarization.z()};
  j["frequency"] = r.wavelet.frequency;
  j["wavelength_over_diameter"] = a.wavelength;
  j["amplitude_strain"] = p.amplitude;
  j["source_velocity"] = r.source_velocity;
  j["damping_ratio"] = r.damping_ratio;
  j["density"] = r.density;
  j["velocity_affine"] = r.velocity_affine;
  j["receivers"] = r.traces.distance;
  j["receiver_grains"] = r.receiver_grains;
  j["slab"] = r.slab;
  j["time_step"] = r.time_step;
  j["sample_interval"] = r.traces.interval;
  j["duration"] = r.duration;
  j["steps"] = r.steps * (p.inverted_pair ? 2 : 1);
  j["inverted_pair"] = p.inverted_pair;
  j["even_over_odd"] = r.even_over_odd;
  j["velocity_first_break"] = or_null(a.first_break.velocity);
  j["velocity_peak"] = or_null(a.envelope_peak.velocity);
  j["velocity_xcorr"] = or_null(a.cross_correlation.velocity);
  j["piston_to_piston"] = Json{{"first_break", pick(a.first_break)},
                               {"envelope_peak", pick(a.envelope_peak)},
                               {"cross_correlation", pick(a.cross_correlation)},
                               {"threshold", p.arrival_threshold}};
  j["arrivals"] = arrivals_json(a.first_arrival, a.envelope_fit, a.correlation_fit, p.arrival_threshold);
  j["band"] = Json{{"low", a.band_low}, {"high", a.band_high}, {"fraction", p.band_fraction}};
  j["dispersion"] = dispersion_json(a.dispersion);
  j["energy"] = pulse_energy_json(r.energy);
  j["warnings"] = a.warnings;
  return j;
}

Json piston_stiffness_json(const PistonStiffness& m, const StiffnessOptions& options) {
  Json o = stiffness_solve_json(m);
  o["sample"] = "pistons";
  o["K_piston"] = json_matrix(m.stiffness);
  o["K_piston_affine"] = json_matrix(m.affine_stiffness);
  o["M"] = m.modulus;
  o["G_piston"] = m.shear_modulus;
  o["M_affine"] = m.modulus_affine;
  o["G_piston_affine"] = m.shear_modulus_affine;
  o["V_P"] = m.v_p;
  o["V_S"] = m.v_s;
  o["rho"] = m.sample.density;
  o["height"] = m.sample.height;
  o["area"] = m.sample.area;
  o["wall_contacts_in_network"] = m.wall_contacts;
  o["piston_contacts_in_network"] = m.piston_contacts;
  o["geometric"] = options.geometric;
  o["tangential"] = options.tangential;
  return o;
}

}  // namespace packwave
