#include "report/laboratory_report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace packwave {

namespace {

/// NaN (no core, no contact) as an empty JSON value.
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(); }

}  // namespace

Json laboratory_measures_json(const LaboratoryMeasures& m) {
  Json j;
  j["height"] = m.top - m.floor;
  j["sigma_top"] = m.sigma_top;
  j["sigma_bottom"] = m.sigma_bottom;
  j["sigma_lateral"] = m.sigma_lateral;
  j["K0"] = number(m.k0);
  j["janssen_ratio"] = number(m.janssen_ratio);
  j["phi"] = m.phi;
  j["phi_core"] = number(m.phi_core);
  j["z_star_core"] = number(m.z_star_core);
  j["fabric_zz"] = number(m.fabric_zz);
  j["core_grains"] = m.core_grains;
  j["contacts"] = m.contacts;
  return j;
}

Json laboratory_row_json(const LaboratoryRow& row) {
  Json j;
  j["step"] = row.step;
  j["phase"] = row.phase;
  j["target"] = row.result.target;
  j["equilibrium"] = row.result.equilibrium;
  j["steps"] = row.result.steps;
  j["residuals"] = {{"force", row.result.force_residual},
                    {"torque", row.result.torque_residual},
                    {"stress", row.result.stress_residual},
                    {"kinetic", row.result.kinetic_residual}};
  if (!row.result.message.empty()) j["message"] = row.result.message;
  j["measures"] = laboratory_measures_json(row.result.measures);
  j["wall_seconds"] = row.wall_seconds;
  j["particle_steps"] = row.particle_steps;
  return j;
}

const std::string& laboratory_csv_header() {
  static const std::string h =
      "step,phase,target,equilibrium,steps,sigma_top,sigma_bottom,sigma_lateral,K0,janssen_ratio,phi,phi_"
      "core,"
      "z_star_core,fabric_zz,height,force_residual,stress_residual,kinetic_residual,wall_seconds";
  return h;
}

std::string laboratory_csv(const Json& rows) {
  std::string out = laboratory_csv_header() + "\n";
  // Every number from the row's JSON (laboratory_row_json), null as nan.
  auto v = [](const Json& x) {
    return x.is_null() ? std::string("nan") : fmt::format("{}", x.get<double>());
  };
  for (const Json& j : rows) {
    const Json& m = j["measures"];
    const Json& r = j["residuals"];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", j["step"].get<int>(),
                       j["phase"].get<std::string>(), v(j["target"]), j["equilibrium"].get<bool>() ? 1 : 0,
                       j["steps"].get<long>(), v(m["sigma_top"]), v(m["sigma_bottom"]), v(m["sigma_lateral"]),
                       v(m["K0"]), v(m["janssen_ratio"]), v(m["phi"]), v(m["phi_core"]), v(m["z_star_core"]),
                       v(m["fabric_zz"]), v(m["height"]), v(r["force"]), v(r["stress"]), v(r["kinetic"]),
                       v(j["wall_seconds"]));
  }
  return out;
}

std::string profile_csv(int step, double target, const std::vector<ProfileSlice>& profile, bool with_header) {
  std::string out = with_header ? "step,target,z,phi,coordination,sigma_zz,grains\n" : "";
  for (const ProfileSlice& s : profile)
    out +=
        fmt::format("{},{},{},{},{},{},{}\n", step, target, s.z, s.phi, s.coordination, s.sigma_zz, s.grains);
  return out;
}

}  // namespace packwave
