#include "contact/hertz_mindlin.hpp"

#include <cmath>

namespace packwave {

double HertzMindlinParams::normal_force(double r_star, double h) const {
  return (2.0 / 3.0) * plane_strain_modulus * std::sqrt(r_star) * h * std::sqrt(h);
}

double HertzMindlinParams::normal_stiffness(double r_star, double h) const {
  return plane_strain_modulus * std::sqrt(r_star * h);
}

double HertzMindlinParams::overlap_for_force(double r_star, double f) const {
  return std::pow(1.5 * f / (plane_strain_modulus * std::sqrt(r_star)), 2.0 / 3.0);
}

double HertzMindlinParams::normal_energy(double r_star, double h) const {
  return 0.4 * normal_force(r_star, h) * h;
}

}  // namespace packwave
