#include "dynamics/grains.hpp"

#include <cassert>

namespace packwave {

Grains Grains::make(const Material& material, const std::vector<double>& radii,
                    const std::vector<Vec3>& reduced_positions) {
  assert(radii.size() == reduced_positions.size());
  Grains g;
  const size_t n = radii.size();
  g.radius = radii;
  g.mass.resize(n);
  g.inertia.resize(n);
  for (size_t k = 0; k < n; ++k) {
    g.mass[k] = material.sphere_mass(radii[k]);
    g.inertia[k] = material.sphere_inertia(radii[k]);
  }
  g.reduced = reduced_positions;
  g.velocity.assign(n, Vec3::Zero());
  g.omega.assign(n, Vec3::Zero());
  g.force.assign(n, Vec3::Zero());
  g.torque.assign(n, Vec3::Zero());
  return g;
}

double Grains::solid_volume() const {
  double v = 0.0;
  for (double r : radius) v += sphere_volume(r);
  return v;
}

double Grains::total_mass() const {
  double m = 0.0;
  for (double x : mass) m += x;
  return m;
}

}  // namespace packwave
