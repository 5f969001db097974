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

double HertzMindlinParams::impact_overlap(double r_star, double m_star, double v) const {
  // (2/5) k h^(5/2) = m* v^2 / 2 with F_N^e = k h^(3/2).
  const double k = normal_force(r_star, 1.0);
  return std::pow(5.0 * m_star * v * v / (4.0 * k), 0.4);
}

}  // namespace packwave
