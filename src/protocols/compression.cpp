#include "protocols/compression.hpp"

namespace packwave {

CompressionOutcome compress_to_equilibrium(Simulation& sim, const CompressionParams& params,
                                           const CompressionProgress& progress) {
  sim.set_control(
      {params.drive ? *params.drive : CellDrive::isotropic_pressure(params.pressure), params.cell_law});

  CompressionOutcome out;
  // Advance `steps`; false (and the outcome says why) on numerical trouble.
  auto advance = [&](long steps) {
    const RunReport r = sim.run(steps);
    out.steps += r.steps;
    if (r.status != RunStatus::NumericalTrouble) return true;
    out.status = r.status;
    out.message = r.message;
    out.residuals = equilibrium_residuals(sim, params.pressure);
    return false;
  };
  if (params.settle_steps > 0 && !advance(std::min(params.settle_steps, params.max_steps))) return out;
  while (true) {
    out.residuals = equilibrium_residuals(sim, params.pressure);
    if (out.residuals.satisfied(params.tolerances)) {
      out.equilibrium = true;
      return out;
    }
    if (progress && !progress(sim, out.residuals)) {
      out.status = RunStatus::Stopped;  // not a spent budget: the caller asked
      return out;
    }
    if (out.steps >= params.max_steps) return out;
    if (!advance(std::min(params.check_interval, params.max_steps - out.steps))) return out;
  }
}

}  // namespace packwave
