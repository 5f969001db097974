#include "dynamics/reference_forces.hpp"

#include <algorithm>
#include <array>

namespace packwave {

ReferenceForces reference_forces(const Simulation& sim, bool advance_history) {
  const Grains& g = sim.grains();
  const Index n = g.size();
  std::vector<Vec3> wrapped(g.reduced.begin(), g.reduced.end());
  std::vector<std::array<int, 3>> w(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) w[k][a] = wrap_unit(wrapped[k][a]);
  const auto oracle = all_pairs_within(sim.cell(), wrapped, g.radius, 0.0);
  const auto listed = sim.neighbors().pairs();
  const Mat3 h = sim.cell().matrix();
  const Mat3& L = sim.velocity_gradient();

  ReferenceForces out;
  out.force.assign(static_cast<size_t>(n), Vec3::Zero());
  out.torque.assign(static_cast<size_t>(n), Vec3::Zero());
  out.stress = Mat3::Zero();
  for (const NeighborPair& p : oracle) {
    const ImageShift in_sim{static_cast<std::int8_t>(p.shift.x - w[p.j][0] + w[p.i][0]),
                            static_cast<std::int8_t>(p.shift.y - w[p.j][1] + w[p.i][1]),
                            static_cast<std::int8_t>(p.shift.z - w[p.j][2] + w[p.i][2])};
    const NeighborPair key{p.i, p.j, in_sim};
    ContactHistory hist;
    const auto it = std::lower_bound(listed.begin(), listed.end(), key);
    if (it != listed.end() && *it == key)
      hist = sim.contacts().history[static_cast<size_t>(it - listed.begin())];
    const Vec3 r = h * (wrapped[p.j] + p.shift.as_vec() - wrapped[p.i]);
    PairKinematics k;
    k.branch = r;
    k.relative_velocity = g.velocity[p.j] - g.velocity[p.i] + L * r;
    k.omega_i = g.omega[p.i];
    k.omega_j = g.omega[p.j];
    k.radius_i = g.radius[p.i];
    k.radius_j = g.radius[p.j];
    k.reduced_mass = reduced_mass(g.mass[p.i], g.mass[p.j]);
    const ContactResult c =
        hertz_mindlin(sim.law(), k, hist, advance_history ? sim.integration().time_step : 0.0);
    out.force[p.i] += c.force_on_i;
    out.force[p.j] -= c.force_on_i;
    out.torque[p.i] += c.torque_i;
    out.torque[p.j] += c.torque_j;
    out.stress -= c.force_on_i * r.transpose();
  }
  for (Index k = 0; k < n; ++k) out.stress += g.mass[k] * g.velocity[k] * g.velocity[k].transpose();
  out.stress /= sim.cell().volume();
  return out;
}

}  // namespace packwave
