#include "dynamics/time_step.hpp"

#include <cmath>

#include "dynamics/cell_control.hpp"

namespace packwave {

double stable_time_step(const Material& material, const HertzMindlinParams& law, double min_radius,
                        double max_pressure, double dt_factor, double force_factor) {
  const double f_max = force_factor * expected_mean_contact_force(material, max_pressure);
  const double r_star = 0.5 * min_radius;
  const double kn = law.normal_stiffness(r_star, law.overlap_for_force(r_star, f_max));
  return dt_factor * std::sqrt(material.sphere_mass(min_radius) / kn);
}

}  // namespace packwave
