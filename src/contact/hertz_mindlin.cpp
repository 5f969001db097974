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

ContactResult hertz_mindlin(const HertzMindlinParams& law, const PairKinematics& k,
                            const ContactHistory& previous, double dt) {
  ContactResult out;
  const double dist2 = k.branch.squaredNorm();
  const double rsum = k.radius_i + k.radius_j;
  if (dist2 >= rsum * rsum) return out;  // not touching: history forgotten

  const double dist = std::sqrt(dist2);
  const Vec3 n = k.branch / dist;
  const double h = rsum - dist;
  const double r_star = k.radius_i * k.radius_j / rsum;
  const double sqrt_rh = std::sqrt(r_star * h);
  const double kn = law.plane_strain_modulus * sqrt_rh;
  const double fne = (2.0 / 3.0) * kn * h;  // (2/3) E~ sqrt(R*) h^(3/2)
  const double kt = law.tangential_ratio() * kn;

  double li = k.radius_i;
  double lj = k.radius_j;
  if (law.lever_arm == LeverArm::ContactPoint) {
    li -= 0.5 * h;
    lj -= 0.5 * h;
  }
  const Vec3 vc = k.relative_velocity - (li * k.omega_i + lj * k.omega_j).cross(n);
  const double vn = vc.dot(n);

  // Tangential force: steps 1-4 of the header.
  Vec3 ft = previous.tangential_force;
  if (previous.tangential_stiffness > 0.0) {
    const double mag = ft.norm();
    if (mag > 0.0) {
      ft -= ft.dot(n) * n;  // 1. into the new tangent plane ...
      const double m2 = ft.norm();
      ft *= (m2 > 0.0 ? mag / m2 : 0.0);  // ... keeping the magnitude
    }
    if (kt < previous.tangential_stiffness) ft *= kt / previous.tangential_stiffness;  // 2.
  } else {
    ft.setZero();  // a new contact starts with no tangential force
  }
  ft += (kt * dt) * (vc - vn * n);  // 3.
  const double bound = law.friction * fne;
  const double ft_mag = ft.norm();
  bool sliding = false;
  if (ft_mag > bound) {  // 4. Coulomb
    ft *= (ft_mag > 0.0 ? bound / ft_mag : 0.0);
    sliding = law.friction > 0.0;
  }

  // Normal force with viscous damping; dh/dt = -v_c.n.
  const double alpha = 2.0 * law.damping_ratio * std::sqrt(k.reduced_mass * kn);
  const double fn = std::max(0.0, fne - alpha * vn);

  out.touching = true;
  out.overlap = h;
  out.normal_elastic = fne;
  out.normal_total = fn;
  out.sliding = sliding;
  out.force_on_i = ft - fn * n;
  out.torque_i = li * n.cross(ft);
  out.torque_j = lj * n.cross(ft);
  out.history.tangential_force = ft;
  out.history.tangential_stiffness = kt;
  return out;
}

}  // namespace packwave
