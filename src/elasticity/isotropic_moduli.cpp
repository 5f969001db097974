// The isotropic projections of a stiffness, the velocities they give and the
// effective-medium moduli (elasticity/stiffness.hpp; docs/physics.md, section
// 7): closed forms, apart from the assembly and solve of the matrix.
#include <algorithm>
#include <cmath>

#include "elasticity/stiffness.hpp"

namespace packwave {

double bulk_modulus_of(const Mat6& c) {
  return (c(0, 0) + c(1, 1) + c(2, 2) + 2.0 * (c(0, 1) + c(0, 2) + c(1, 2))) / 9.0;
}

double shear_modulus_of(const Mat6& c) {
  return (c(0, 0) + c(1, 1) + c(2, 2) - c(0, 1) - c(0, 2) - c(1, 2) + 3.0 * (c(3, 3) + c(4, 4) + c(5, 5))) /
         15.0;
}

double p_wave_velocity(double bulk, double shear, double density) {
  return std::sqrt(std::max(0.0, bulk + 4.0 * shear / 3.0) / density);
}

double s_wave_velocity(double shear, double density) { return std::sqrt(std::max(0.0, shear) / density); }

EffectiveMedium effective_medium(const HertzMindlinParams& law, double diameter, double z, double phi,
                                 double pressure, bool tangential) {
  EffectiveMedium out;
  if (!(z > 0.0 && phi > 0.0 && pressure > 0.0)) return out;
  const double pi = 3.14159265358979323846;
  const double mean_force = pi * diameter * diameter * pressure / (z * phi);
  const double r_star = diameter / 4.0;
  const double kn = law.normal_stiffness(r_star, law.overlap_for_force(r_star, mean_force));
  const double kt = tangential ? law.tangential_ratio() * kn : 0.0;
  out.normal_stiffness = kn;
  out.bulk = z * phi * kn / (3.0 * pi * diameter);
  out.shear = z * phi * (2.0 * kn + 3.0 * kt) / (10.0 * pi * diameter);
  return out;
}

}  // namespace packwave
