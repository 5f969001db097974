#include "report/reports.hpp"

#include "dynamics/grain_order.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace packwave {

Json stats_json(const PackingStats& s) {
  Json o;
  o["grains"] = s.grains;
  o["phi"] = s.phi;
  o["pressure"] = s.pressure;
  o["stress"] = json_matrix(s.stress);
  o["contacts"] = s.contacts;
  o["z"] = s.z;
  o["z_star"] = s.z_star;
  o["x0"] = s.x0;
  o["sliding_fraction"] = s.sliding_fraction;
  o["mean_normal_force"] = s.mean_normal_force;
  o["contact_numbers"] = s.contact_numbers;
  o["normal_force_histogram"] = s.normal_force_histogram;
  o["fabric"] = json_matrix(s.fabric);
  return o;
}

Json residual_json(const EquilibriumResiduals& r) {
  return Json{{"force", r.force}, {"torque", r.torque}, {"stress", r.stress}, {"kinetic", r.kinetic}};
}

Json stiffness_solve_json(const StiffnessSolve& m) {
  Json o;
  o["status"] = to_string(m.status);
  o["message"] = m.message;
  o["floppy_modes"] = m.floppy_modes;
  o["unstable_modes"] = m.unstable_modes;
  o["grains_in_network"] = m.grains;
  o["removed_grains"] = m.removed_grains;
  o["contacts_in_network"] = m.contacts;
  o["unknowns"] = m.unknowns;
  o["singular_grains"] = m.singular_grains;
  o["regularized"] = m.regularized;
  o["geometric_dropped"] = m.geometric_dropped;
  o["residual"] = m.residual;
  o["assembly_seconds"] = m.assembly_seconds;
  o["factor_seconds"] = m.factor_seconds;
  o["solve_seconds"] = m.solve_seconds;
  return o;
}

Json moduli_json(const Moduli& m) {
  Json o = stiffness_solve_json(m);
  o["B"] = m.bulk;
  o["G"] = m.shear;
  o["C"] = json_matrix(m.stiffness);
  o["V_P"] = m.v_p;
  o["V_S"] = m.v_s;
  o["rho"] = m.density;
  o["B_voigt"] = m.bulk_voigt;
  o["G_voigt"] = m.shear_voigt;
  o["C_voigt"] = json_matrix(m.affine_stiffness);
  o["B_emt"] = m.bulk_emt;
  o["G_emt"] = m.shear_emt;
  return o;
}

Json packing_info_json(const Simulation& sim, const PackingStats& s) {
  Json o = stats_json(s);
  o["step"] = sim.step();
  o["cell"] = json_matrix(sim.cell().matrix());
  o["friction"] = sim.law().friction;
  o["time_step"] = sim.integration().time_step;
  o["skin"] = sim.integration().skin;
  o["list_pairs"] = sim.neighbors().pairs().size();
  // How far apart in index the numbering puts neighbours (dynamics/grain_order.hpp).
  const GrainOrderSpread spread = grain_order_spread(sim);
  o["grain_order"] = {
      {"spread", spread.current}, {"morton_spread", spread.morton}, {"scattered", spread.scattered}};
  o["damping_ratio"] = sim.law().damping_ratio;
  o["poisson_ratio"] = sim.law().poisson_ratio;
  o["young_modulus"] = sim.material().young_modulus;
  const WallSet& set = sim.walls();
  if (set.active()) {
    o["gravity"] = {set.gravity.x(), set.gravity.y(), set.gravity.z()};
    Json walls = Json::array();
    for (size_t w = 0; w < set.walls.size(); ++w) {
      const Wall& wall = set.walls[w];
      long touching = 0;
      for (auto t : set.contacts[w].touching) touching += t;
      Json j{{"name", wall.name},
             {"shape", to_string(wall.shape)},
             {"drive", to_string(wall.drive)},
             {"position", wall.position},
             {"force", {wall.force.x(), wall.force.y(), wall.force.z()}},
             {"contacts", touching}};
      if (wall.shape == WallShape::Cylinder) j["radius"] = wall.radius;
      if (wall.drive == WallDrive::Stress) j["target_stress"] = wall.target_stress;
      walls.push_back(j);
    }
    o["walls"] = walls;
  }
  if (const CapillaryParams& c = sim.capillary(); c.active()) {
    const BridgeSummary b = sim.bridges();
    o["capillary"] = Json{{"liquid_content", c.liquid_content},
                          {"surface_tension", c.bridge.surface_tension},
                          {"contact_angle", c.bridge.contact_angle * 180.0 / std::numbers::pi},
                          {"law", to_string(c.bridge.law)},
                          {"bridges", b.bridges},
                          {"separated_bridges", b.separated},
                          {"wall_bridges", b.wall_bridges},
                          {"mean_bridge_force", b.mean_force},
                          {"capillary_stress", json_matrix(b.stress)},
                          {"capillary_pressure", b.stress.trace() / 3.0},
                          {"liquid", b.liquid},
                          {"liquid_in_bridges", b.liquid_in_bridges},
                          {"liquid_on_grains", b.liquid_on_grains},
                          {"volume_star_range", {b.smallest_volume_star, b.largest_volume_star}},
                          {"lost_at_rebuild", b.lost}};
  }
  return o;
}

std::vector<WaveVelocities> direction_velocities(const Moduli& m, const std::vector<Vec3>& directions) {
  std::vector<WaveVelocities> out;
  if (!has_moduli(m.status)) return out;
  std::vector<Vec3> dirs{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  dirs.insert(dirs.end(), directions.begin(), directions.end());
  for (const Vec3& n : dirs) out.push_back(wave_velocities(m.stiffness, m.density, n));
  return out;
}

Json moduli_report_json(const Moduli& m, const PackingStats& s, const StiffnessOptions& options,
                        const std::vector<WaveVelocities>& velocities,
                        const std::optional<LinearProbeResult>& probe) {
  Json j = moduli_json(m);
  j["pressure"] = s.pressure;
  j["phi"] = s.phi;
  j["z"] = s.z;
  j["z_star"] = s.z_star;
  j["geometric"] = options.geometric;
  j["tangential"] = options.tangential;
  Json v = Json::array();
  for (const WaveVelocities& w : velocities)
    v.push_back(Json{{"direction", {w.direction.x(), w.direction.y(), w.direction.z()}},
                     {"P", w.p},
                     {"S1", w.s1},
                     {"S2", w.s2}});
  j["velocities"] = v;
  j["anisotropy_index"] = has_moduli(m.status) ? anisotropy_index(m.stiffness) : 0.0;
  if (probe) {
    const LinearProbeResult& pr = *probe;
    // A response that is not linear gives no modulus (null), only its amplitude and nonlinearity.
    const bool ok = pr.converged && pr.linear;
    j["probe"] = Json{{"strain", pr.strain},
                      {"first_strain", pr.first_strain},
                      {"linear", pr.linear},
                      {"elastic_range", pr.elastic_range},
                      {"B", ok ? Json(bulk_modulus_of(pr.stiffness)) : Json()},
                      {"G", ok ? Json(shear_modulus_of(pr.stiffness)) : Json()},
                      {"C", ok ? json_matrix(pr.stiffness) : Json()},
                      // What the smallest amplitude measured, whatever the verdict
                      // (a modulus of the state only when linear).
                      {"B_measured", bulk_modulus_of(pr.stiffness_last)},
                      {"G_measured", shear_modulus_of(pr.stiffness_last)},
                      {"C_measured", json_matrix(pr.stiffness_last)},
                      // The same amplitude's one-sided bulk moduli: every axis
                      // stretched, every axis compressed (docs/physics.md).
                      {"B_extension", bulk_modulus_of(pr.stiffness_sides[0])},
                      {"B_compression", bulk_modulus_of(pr.stiffness_sides[1])},
                      {"nonlinearity", pr.nonlinearity},
                      {"elastic", pr.elastic},
                      {"irreversibility", pr.irreversibility},
                      {"asymmetry", pr.asymmetry},
                      {"mean_deflection", pr.mean_deflection},
                      {"converged", pr.converged},
                      {"message", pr.message},
                      {"steps", pr.steps}};
  }
  return j;
}

Json run_report_json(const Simulation& sim, const RunReport& rep, double wall) {
  const double pss = double(rep.steps) * double(sim.grains().size()) / std::max(wall, 1e-12);
  return Json{{"steps", rep.steps},
              {"wall_seconds", wall},
              {"particle_steps_per_second", pss},
              {"particle_steps_per_second_per_thread", pss / sim.threads()},
              {"threads", sim.threads()},
              {"grains", sim.grains().size()},
              {"engine_bytes_per_grain",
               double(sim.memory_bytes()) / double(std::max<Index>(1, sim.grains().size()))},
              {"pressure", sim.pressure()},
              {"stress", json_matrix(sim.stress())},
              {"phi", sim.solid_fraction()},
              {"time_step", sim.integration().time_step},
              // A run its observer stopped (packwave.run's progress returning
              // False) is reported "completed", as before the names were a table.
              {"status", to_string(rep.status == RunStatus::Stopped ? RunStatus::Completed : rep.status)},
              {"message", rep.message}};
}

Json preparation_summary_json(const Simulation& sim, const PackingStats& s, const PreparationOutcome& out,
                              const PreparationRecord& record) {
  Json j = stats_json(s);
  j["protocol"] = record.protocol;
  j["seed"] = record.seed;
  j["target_pressure"] = record.target_pressure;
  j["equilibrium"] = out.equilibrium;
  j["residuals"] = residual_json(out.residuals);
  j["steps"] = record.steps;
  j["steps_this_run"] = out.steps;
  j["force_evaluations"] = record.force_evaluations;
  j["force_evaluations_this_run"] = out.force_evaluations;
  Json stages = Json::array();
  for (const StageCost& c : out.stages)
    stages.push_back(Json{{"stage", c.stage},
                          {"steps", c.steps},
                          {"force_evaluations", c.evaluations},
                          {"wall_seconds", c.seconds}});
  j["stages"] = stages;
  if (out.steps_to_pressure >= 0) j["steps_to_pressure"] = out.steps_to_pressure;
  auto minimiser_json = [](const MinimiserOutcome& m) {
    return Json{{"status", to_string(m.status)},
                {"method", to_string(m.method)},
                {"force_evaluations", m.evaluations},
                {"iterations", m.iterations},
                {"capped_steps", m.capped},
                {"restarts", m.restarts},
                {"residuals", residual_json(m.residuals)},
                {"enthalpy_start", m.enthalpy_start},
                {"enthalpy_end", m.enthalpy_end},
                {"message", m.message}};
  };
  if (out.minimiser) j["minimiser"] = minimiser_json(*out.minimiser);  // at P0
  if (out.preload) {
    j["preload"] = minimiser_json(*out.preload);
    j["preload"]["pressure"] = out.preload_pressure;
  }
  j["resumed"] = record.resumed;
  j["wall_seconds"] = record.wall_seconds;
  j["threads"] = sim.threads();
  j["time_step"] = record.time_step;
  if (out.mixing)
    j["mixing"] = Json{{"contacts_after_dilation", out.mixing->contacts_after_dilation},
                       {"msd", out.mixing->msd},
                       {"reached", out.mixing->reached},
                       {"plateau", out.mixing->plateau},
                       {"steps", out.mixing->steps},
                       {"time_step", out.mixing->time_step},
                       {"energy_start", out.mixing->energy_start},
                       {"energy_end", out.mixing->energy_end}};
  if (!out.equilibrium) j["failed_stage"] = out.failed_stage;
  return j;
}

namespace {

/// The measurements along the loading axis `axis` (see the header).
void add_axial_columns(PathRow& row, const Simulation& s, const PackingStats& st,
                       const std::optional<Moduli>& moduli, const Vec3& l0, int axis) {
  const Mat3& sigma = s.stress();
  row.sigma_xx = sigma(0, 0);
  row.sigma_yy = sigma(1, 1);
  row.sigma_zz = sigma(2, 2);
  const Vec3 l = cell_lengths(s.cell());
  row.eps_xx = (l0[0] - l[0]) / l0[0];
  row.eps_yy = (l0[1] - l[1]) / l0[1];
  row.eps_zz = (l0[2] - l[2]) / l0[2];
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  const double lateral = 0.5 * (sigma(b, b) + sigma(c, c));
  row.K0 = sigma(axis, axis) != 0.0 ? lateral / sigma(axis, axis) : 0.0;
  row.p = sigma.trace() / 3.0;
  row.q = sigma(axis, axis) - lateral;
  row.eps_v = row.eps_xx + row.eps_yy + row.eps_zz;
  row.q_over_p = row.p != 0.0 ? row.q / row.p : 0.0;
  // Mohr's circle of the axial and the mean lateral stress (docs/physics.md, section 10).
  const double sum = sigma(axis, axis) + lateral;
  row.friction_angle = sum > 0.0 ? std::asin(std::clamp(row.q / sum, -1.0, 1.0)) * 180.0 / M_PI : 0.0;
  row.fabric_anisotropy = st.fabric(axis, axis) - st.fabric.trace() / 3.0;
  row.force_anisotropy = st.force_fabric(axis, axis) - st.force_fabric.trace() / 3.0;
  if (!moduli || !has_moduli(moduli->status)) return;
  const Mat6& m = moduli->stiffness;
  row.C11 = m(0, 0), row.C22 = m(1, 1), row.C33 = m(2, 2), row.C12 = m(0, 1), row.C13 = m(0, 2),
  row.C23 = m(1, 2);
  row.C44 = m(3, 3), row.C55 = m(4, 4), row.C66 = m(5, 5);
  const WaveVelocities vx = wave_velocities(m, moduli->density, Vec3::UnitX());
  const WaveVelocities vz = wave_velocities(m, moduli->density, Vec3::UnitZ());
  row.V_P_x = vx.p, row.V_S_x = vx.s2, row.V_P_z = vz.p, row.V_S_z = vz.s2;
}

}  // namespace

PathRow path_row(const PathResult& r, const Simulation& sim, const std::optional<Moduli>& moduli,
                 const Vec3& l0, int axis, const std::string& state) {
  const PackingStats& s = r.stats;
  const EquilibriumResiduals& q = r.outcome.residuals;
  PathRow row;
  row.index = r.point.index;
  row.unloading = r.point.unloading;
  row.target_pressure = r.point.pressure;
  row.target_axial_strain = r.point.axial_strain;
  row.pressure = s.pressure;
  row.phi = s.phi;
  row.z = s.z;
  row.z_star = s.z_star;
  row.x0 = s.x0;
  row.sliding_fraction = s.sliding_fraction;
  row.mean_normal_force = s.mean_normal_force;
  row.fabric_xx = s.fabric(0, 0);
  row.fabric_yy = s.fabric(1, 1);
  row.fabric_zz = s.fabric(2, 2);
  row.equilibrium = r.outcome.equilibrium;
  row.steps = r.outcome.steps;
  row.wall_seconds = r.wall_seconds;
  row.residual_force = q.force;
  row.residual_torque = q.torque;
  row.residual_stress = q.stress;
  row.residual_kinetic = q.kinetic;
  const BridgeSummary b = sim.bridges();
  row.bridges = b.bridges;
  row.separated_bridges = b.separated;
  row.mean_bridge_force = b.mean_force;
  row.capillary_pressure = b.stress.trace() / 3.0;
  if (moduli) {
    const Moduli& m = *moduli;
    row.has_moduli = true;
    row.B = m.bulk;
    row.G = m.shear;
    row.V_P = m.v_p;
    row.V_S = m.v_s;
    row.rho = m.density;
    row.B_voigt = m.bulk_voigt;
    row.G_voigt = m.shear_voigt;
    row.B_emt = m.bulk_emt;
    row.G_emt = m.shear_emt;
    row.floppy_modes = m.floppy_modes;
    row.unstable_modes = m.unstable_modes;
    row.moduli_status = to_string(m.status);
    row.moduli_seconds = m.solve_seconds;
  }
  row.contact_numbers.assign(s.contact_numbers.begin(), s.contact_numbers.end());
  row.state = state;
  add_axial_columns(row, sim, s, moduli, l0, axis);
  return row;
}

Json arrival_fit_json(const ArrivalFit& f) {
  Json times = Json::array();
  for (double t : f.times) times.push_back(std::isfinite(t) ? Json(t) : Json(nullptr));
  return Json{{"velocity", f.velocity > 0.0 ? Json(f.velocity) : Json(nullptr)},
              {"intercept", f.intercept},
              {"rms_residual", f.rms_residual},
              {"receivers_used", f.used},
              {"times", times}};
}

Json arrivals_json(const ArrivalFit& first_arrival, const ArrivalFit& envelope_peak,
                   const ArrivalFit& cross_correlation, double threshold) {
  return Json{{"first_arrival", arrival_fit_json(first_arrival)},
              {"envelope_peak", arrival_fit_json(envelope_peak)},
              {"cross_correlation", arrival_fit_json(cross_correlation)},
              {"threshold", threshold}};
}

Json pulse_energy_json(const PulseEnergy& e) {
  return Json{{"source_work", e.work},
              {"initial", e.initial},
              {"final", e.final},
              {"gained", e.final - e.initial},
              {"kinetic_final", e.kinetic_final}};
}

Json dispersion_json(const std::vector<DispersionPoint>& points) {
  Json disp = Json::array();
  for (const DispersionPoint& d : points)
    disp.push_back(Json{{"frequency", d.frequency},
                        {"wavenumber", d.wavenumber},
                        {"phase_velocity", d.phase_velocity},
                        {"attenuation", d.attenuation}});
  return disp;
}

Json pulse_json(const PulseRecord& r, const PulseAnalysis& a, const PulseParams& p) {
  auto or_null = [](double v) { return v > 0.0 ? Json(v) : Json(nullptr); };
  const Json disp = dispersion_json(a.dispersion);
  Json j;
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["axis"] = std::string(1, static_cast<char>('x' + p.axis));
  j["wave"] = to_string(p.wave);
  j["signal"] = to_string(r.wavelet.kind);
  j["grains"] = r.grains;
  j["copies"] = r.copies;
  j["length"] = r.length;
  j["copy_length"] = r.period_length;
  j["diameter"] = r.diameter;
  j["direction"] = {r.direction.x(), r.direction.y(), r.direction.z()};
  j["polarization"] = {r.polarization.x(), r.polarization.y(), r.polarization.z()};
  j["frequency"] = r.wavelet.frequency;
  j["wavelength_over_diameter"] = p.wavelength;
  j["amplitude_strain"] = p.amplitude;
  j["source_velocity"] = r.source_velocity;
  j["damping_ratio"] = r.damping_ratio;
  j["density"] = r.density;
  j["source_grains"] = r.source_grains;
  j["sponge_grains"] = r.sponge_grains;
  j["sponge_start"] = r.sponge_start;
  j["receivers"] = r.traces.distance;
  j["receiver_grains"] = r.receiver_grains;
  j["time_step"] = r.time_step;
  j["sample_interval"] = r.traces.interval;
  j["duration"] = r.duration;
  j["steps"] = r.steps * (p.inverted_pair ? 2 : 1);
  j["inverted_pair"] = p.inverted_pair;
  j["even_over_odd"] = r.even_over_odd;
  j["velocity_stiffness"] = r.velocity_stiffness;
  j["sliding_fraction"] = r.sliding_fraction;
  j["velocity_stiffness_sliding"] = r.velocity_stiffness_sliding;
  j["velocity_first_arrival"] = or_null(a.first_arrival.velocity);
  j["velocity_peak"] = or_null(a.envelope_peak.velocity);
  j["velocity_xcorr"] = or_null(a.cross_correlation.velocity);
  j["arrivals"] = arrivals_json(a.first_arrival, a.envelope_peak, a.cross_correlation, p.arrival_threshold);
  j["band"] = Json{{"low", a.band_low}, {"high", a.band_high}, {"fraction", p.band_fraction}};
  j["dispersion"] = disp;
  j["attenuation"] = Json{{"alpha", a.attenuation.alpha},
                          {"quality_factor", a.attenuation.q ? Json(*a.attenuation.q) : Json(nullptr)},
                          {"frequency", a.attenuation.frequency},
                          {"peak_amplitudes", a.attenuation.amplitude}};
  if (a.band_gap) {
    const BandGap& b = *a.band_gap;
    j["band_gap"] =
        Json{{"frequency", b.frequency},
             {"wavelength", b.wavelength},
             {"wavelength_over_diameter", b.wavelength / r.diameter},
             {"in_band", b.in_band},
             {"transmission_dip", b.transmission_dip ? Json(*b.transmission_dip) : Json(nullptr)}};
  } else {
    j["band_gap"] = nullptr;
  }
  j["energy"] = pulse_energy_json(r.energy);
  j["warnings"] = a.warnings;
  return j;
}

std::string pulse_signals_csv(const Traces& t) {
  std::string out = "time";
  for (double d : t.distance) out += fmt::format(",{:.9g}", d);
  out += '\n';
  const size_t n = t.value.empty() ? 0 : t.value[0].size();
  for (size_t k = 0; k < n; ++k) {
    out += fmt::format("{:.9g}", t.start + double(k) * t.interval);
    for (const auto& s : t.value) out += fmt::format(",{:.9g}", s[k]);
    out += '\n';
  }
  return out;
}

}  // namespace packwave
