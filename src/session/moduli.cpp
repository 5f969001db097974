#include "session/moduli.hpp"

#include "report/reports.hpp"
#include "session/resources.hpp"
#include "session/setup.hpp"

namespace packwave::session {

int ModuliResult::exit_code() const {
  if (moduli.status != ModuliStatus::Ok) return 1;
  return probe && !probe->converged ? 1 : 0;
}

ModuliResult moduli(const Simulation& sim, const Config& cfg, const ModuliRequest& req) {
  keep_freed_memory();
  ModuliResult r;
  r.stats = packing_stats(sim);
  const StiffnessOptions options = stiffness_options(cfg);
  r.moduli = compute_moduli(sim, options);
  if (req.probe && r.moduli.status == ModuliStatus::Ok) r.probe = linear_probe_moduli(sim, probe_params(cfg));
  r.velocities = direction_velocities(r.moduli, req.directions);
  r.json = moduli_report_json(r.moduli, r.stats, options, r.velocities, r.probe);
  return r;
}

}  // namespace packwave::session
