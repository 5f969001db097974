// Simplified Hertz-Mindlin contact with Coulomb friction and normal viscous
// damping (MODEL.md section 2; Agnolin & Roux, Phys. Rev. E 76, 061302 (2007),
// section II and appendix A).
//
// For grains i, j with radii R_i, R_j, branch vector r_ij (from i to j),
// n = r_ij / |r_ij|, overlap h = R_i + R_j - |r_ij|, R* = R_i R_j / (R_i + R_j):
//
//   F_N^e = (2/3) E~ sqrt(R*) h^(3/2)                       Hertz normal force
//   K_N   = dF_N^e/dh = E~ sqrt(R* h)                       normal stiffness
//   K_T   = 2 (1 - nu) / (2 - nu) K_N                       Mindlin, no micro-slip
//   F_N^v = alpha_N dh/dt,  alpha_N = 2 zeta sqrt(m* K_N)   normal damping
//   F_N   = max(0, F_N^e + F_N^v)                           never attractive
//
// Tangential force F_T (the force that j exerts on i), updated incrementally:
//   1. carried into the new tangent plane, magnitude kept (objectivity);
//   2. scaled by K_T(new)/K_T(old) when K_T decreased (no energy created on
//      unloading; LAMMPS's mindlin_rescale/force);
//   3. F_T += K_T du_T, du_T = dt (v_c - (v_c.n) n), with the relative velocity
//      of the contact point v_c = v_j - v_i - (l_i omega_i + l_j omega_j) x n;
//   4. Coulomb: |F_T| <= mu F_N^e (sliding when the bound is reached).
//
// Lever arms l_i, l_j (a *choice*, LeverArm): MODEL.md writes the contact-point
// velocity with l = R. We default to the contact point in the middle of the
// overlap, l_i = R_i - h/2, l_j = R_j - h/2 (so l_i + l_j = |r_ij|): then a
// rigid rotation of the pair gives v_c = 0 exactly, which the objectivity
// requirement of MODEL.md asks for. With l = R, a rigid rotation by an angle
// theta adds K_T h theta ~ 1.2 F_N theta to F_T, an artefact of order one
// (see tests/unit/test_hertz_mindlin.cpp). The two agree as h/a -> 0.
//
// Forces on the grains: f_i = -F_N n + F_T, f_j = -f_i;
// torques: tau_i = l_i n x F_T, tau_j = l_j n x F_T.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/types.hpp"

namespace packwave {

enum class LeverArm { ContactPoint, Radius };

struct HertzMindlinParams {
  double plane_strain_modulus = 70e9 / (1 - 0.09);  ///< E~ = E / (1 - nu^2) [Pa]
  double poisson_ratio = 0.3;                       ///< nu [-]
  double friction = 0.3;                            ///< Coulomb coefficient mu [-]
  double damping_ratio = 0.98;                      ///< zeta, fraction of critical damping [-]
  LeverArm lever_arm = LeverArm::ContactPoint;

  /// K_T / K_N = 2 (1 - nu) / (2 - nu) [-].
  [[nodiscard]] double tangential_ratio() const {
    return 2.0 * (1.0 - poisson_ratio) / (2.0 - poisson_ratio);
  }
  /// F_N^e(h) [N] for reduced radius r_star [m] and overlap h [m].
  [[nodiscard]] double normal_force(double r_star, double h) const;
  /// K_N(h) = E~ sqrt(R* h) [N/m].
  [[nodiscard]] double normal_stiffness(double r_star, double h) const;
  /// Overlap at which F_N^e = f [m] (inverse of normal_force).
  [[nodiscard]] double overlap_for_force(double r_star, double f) const;
  /// Elastic energy stored in the normal spring, (2/5) F_N^e h [J].
  [[nodiscard]] double normal_energy(double r_star, double h) const;
  /// Largest overlap of an undamped head-on impact at relative speed v [m/s]
  /// between grains of reduced mass m_star [kg]: (2/5) F_N^e h = m* v^2 / 2 [m].
  [[nodiscard]] double impact_overlap(double r_star, double m_star, double v) const;
};

/// The history a contact carries from step to step.
struct ContactHistory {
  Vec3 tangential_force = Vec3::Zero();  ///< F_T, force of j on i [N]
  double tangential_stiffness = 0.0;     ///< K_T at the last step [N/m]; 0 = new contact
};

/// What the law needs to know about a pair at one instant.
struct PairKinematics {
  Vec3 branch;             ///< r_ij, from the centre of i to (the image of) j [m]
  Vec3 relative_velocity;  ///< v_j - v_i, translational, affine part included [m/s]
  Vec3 omega_i;            ///< angular velocity of i [rad/s]
  Vec3 omega_j;            ///< angular velocity of j [rad/s]
  double radius_i;         ///< [m]
  double radius_j;         ///< [m]
  double reduced_mass;     ///< m* = m_i m_j / (m_i + m_j) [kg]
};

struct ContactResult {
  bool touching = false;       ///< h > 0
  Vec3 force_on_i = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double overlap = 0.0;        ///< h [m]
  double normal_elastic = 0.0; ///< F_N^e [N]
  double normal_total = 0.0;   ///< F_N = max(0, F_N^e + F_N^v) [N]
  bool sliding = false;        ///< Coulomb bound reached at this step
  ContactHistory history;      ///< history after this step (reset when not touching)
};

/// One step of the contact law: a pure function of the geometry, the time step
/// dt [s] and the previous history. Defined inline: it is the body of the hot
/// loop of the force pass.
[[nodiscard]] inline ContactResult hertz_mindlin(const HertzMindlinParams& law, const PairKinematics& k,
                                                 const ContactHistory& previous, double dt);

// ---------------------------------------------------------------- implementation

inline ContactResult hertz_mindlin(const HertzMindlinParams& law, const PairKinematics& k,
                            const ContactHistory& previous, double dt) {
  ContactResult out;
  const double dist2 = k.branch.squaredNorm();
  const double rsum = k.radius_i + k.radius_j;
  if (dist2 >= rsum * rsum) return out;  // not touching: history forgotten

  const double dist = std::sqrt(dist2);
  const Vec3 n = k.branch * (1.0 / dist);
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
    const double mag2 = ft.squaredNorm();
    if (mag2 > 0.0) {
      ft -= ft.dot(n) * n;  // 1. into the new tangent plane ...
      const double m2 = ft.squaredNorm();
      ft *= (m2 > 0.0 ? std::sqrt(mag2 / m2) : 0.0);  // ... keeping the magnitude
    }
    if (kt < previous.tangential_stiffness) ft *= kt / previous.tangential_stiffness;  // 2.
  } else {
    ft.setZero();  // a new contact starts with no tangential force
  }
  ft += (kt * dt) * (vc - vn * n);  // 3.
  const double bound = law.friction * fne;
  const double ft2 = ft.squaredNorm();
  bool sliding = false;
  if (ft2 > bound * bound) {  // 4. Coulomb (the square root only when sliding)
    ft *= bound / std::sqrt(ft2);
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
