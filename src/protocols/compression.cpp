#include "protocols/compression.hpp"

namespace packwave {

CompressionOutcome compress_to_equilibrium(Simulation& sim, const CompressionParams& params,
                                           const CompressionProgress& progress) {
  sim.set_control(
      {params.drive ? *params.drive : CellDrive::isotropic_pressure(params.pressure), params.cell_law});

  CompressionOutcome out;
  if (params.settle_steps > 0) {
    const RunReport r = sim.run(std::min(params.settle_steps, params.max_steps));
    out.steps += r.steps;
    if (r.status == RunStatus::NumericalTrouble) {
      out.status = r.status;
      out.message = r.message;
      out.residuals = equilibrium_residuals(sim, params.pressure);
      return out;
    }
  }
  while (true) {
    out.residuals = equilibrium_residuals(sim, params.pressure);
    if (out.residuals.satisfied(params.tolerances)) {
      out.equilibrium = true;
      return out;
    }
    if (progress && !progress(sim, out.residuals)) return out;
    if (out.steps >= params.max_steps) return out;
    const long chunk = std::min(params.check_interval, params.max_steps - out.steps);
    const RunReport r = sim.run(chunk);
    out.steps += r.steps;
    if (r.status == RunStatus::NumericalTrouble) {
      out.status = r.status;
      out.message = r.message;
      out.residuals = equilibrium_residuals(sim, params.pressure);
      return out;
    }
  }
}

}  // namespace packwave
