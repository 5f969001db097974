#include "dynamics/equilibrium.hpp"

#include <algorithm>
#include <cmath>

namespace packwave {

double EquilibriumResiduals::worst_ratio(const EquilibriumTolerances& t) const {
  return std::max({force / t.force, torque / t.torque, stress / t.stress, kinetic / t.kinetic});
}

double equilibrium_scale(const Simulation& sim) {
  const double target = sim.control().drive.largest_target();
  return target > 0.0 ? target : sim.pressure();
}

EquilibriumResiduals grain_residuals(const Simulation& sim, double pressure) {
  const Grains& g = sim.grains();
  const double a = sim.material().diameter;
  double f2 = 0.0;
  double t2 = 0.0;
  for (Index k = 0; k < g.size(); ++k) {
    f2 = std::max(f2, g.force[k].squaredNorm());
    t2 = std::max(t2, g.torque[k].squaredNorm());
  }
  EquilibriumResiduals r;
  r.force = std::sqrt(f2) / (a * a * pressure);
  r.torque = std::sqrt(t2) / (a * a * a * pressure);
  return r;
}

EquilibriumResiduals equilibrium_residuals(const Simulation& sim, double pressure) {
  const Grains& g = sim.grains();
  const double a = sim.material().diameter;
  EquilibriumResiduals r = grain_residuals(sim, pressure);
  const CellDrive& c = sim.control().drive;
  for (int ax = 0; ax < 3; ++ax)
    if (c.mode[ax] == AxisControl::Stress)
      r.stress = std::max(r.stress, std::abs(sim.stress()(ax, ax) - c.target_stress[ax]) / pressure);
  const double n = std::max<Index>(g.size(), 1);
  r.kinetic = sim.kinetic_energy() / n / (pressure * a * a * a);
  return r;
}

}  // namespace packwave
