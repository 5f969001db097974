// The static stiffness of the laboratory's sample between its pistons
// (docs/physics.md, section 13): the reference of the pulse piston to piston
// (wave/piston_pulse.hpp) at long wavelength.
//
// Unknowns: the displacement u_g and rotation theta_g of every grain and the
// top piston's translation u_p; the floor and the side wall stay fixed, and
// the cell too (the walled sample is not strained as a periodic one is: its
// periodic directions, if any, keep their period). A pair contact is the
// periodic matrix's (stiffness.hpp) without its strain columns; a grain's
// contact with a wall, n the normal from its centre toward the wall and l its
// lever (dynamics/contact_view.hpp, WallContactView), moves its contact point
// by
//   delta_c = u_w - u_g + l n x theta_g,   u_w = u_p for the piston, 0 else,
// the linearisation of the wall contact's relative velocity
// (dynamics/walls.cpp: v_w - v_g, the grain's spin at its lever), with
// W = 1/2 delta_c^T (K_N n n^T + K_T (I - n n^T)) delta_c. The geometric term
// of the pre-existing normal force F_N: none for a plane (its normal does not
// turn as the grain moves), (F_N / rho) a a^T on u_g inside the cylinder, a
// the horizontal direction across the radius and rho the centre's distance
// from the axis (the overlap h = rho + R - R_c grows as the grain moves
// across, d^2 rho / ds^2 = 1 / rho); the pairs' as in stiffness.hpp.
//
// The piston's relaxed stiffness K_p = K_pp - K_pu K_uu^-1 K_up [N/m] (3 x 3),
// the grains condensed out as in stiffness.hpp (rattlers by the recursive
// rule counting wall contacts, clusters that touch neither the floor nor the
// side wall left out, grain-local floppy modes projected out, the diagonal
// shift for a mechanism), and from it, with H the height from the floor to
// the piston, A the piston's area and rho the grains' mass over A H:
//   M   = (H / A) K_p,zz,  the constrained (oedometric) modulus, V_P = sqrt(M / rho);
//   G_p = (H / A) (K_p,xx + K_p,yy) / 2, the piston's shear modulus, V_S = sqrt(G_p / rho).
// For a sample periodic across (no side wall) M is C_zzzz and G_p C_xzxz of
// the column, the walls' contacts in series with it; inside the cylinder the
// side wall's contacts hold the sample too, as they do in the laboratory.
// The affine stiffness: each grain moved as the piston times (z_g - z_floor)
// / H, no spin, the walls' contacts as theirs (an upper bound).
#pragma once

#include "dynamics/simulation.hpp"
#include "elasticity/stiffness.hpp"

namespace packwave {

/// The sample between the pistons: InputError unless the state has a plane
/// "piston" facing down above a plane "floor" facing up, with an area.
struct PistonSample {
  int piston = -1, floor = -1;  ///< their walls
  double height = 0.0;          ///< H [m]
  double area = 0.0;            ///< A [m^2]
  double density = 0.0;         ///< the grains' mass over A H [kg/m^3]
};
[[nodiscard]] PistonSample piston_sample(const Simulation& state);

struct PistonStiffness : StiffnessSolve {
  PistonSample sample;
  Mat3 stiffness = Mat3::Zero();                            ///< relaxed K_p [N/m]
  Mat3 affine_stiffness = Mat3::Zero();                     ///< affine (header) [N/m]
  double modulus = 0.0;                                     ///< M [Pa]
  double shear_modulus = 0.0;                               ///< G_p [Pa]
  double modulus_affine = 0.0, shear_modulus_affine = 0.0;  ///< [Pa]
  double v_p = 0.0, v_s = 0.0;                              ///< sqrt(M / rho), sqrt(G_p / rho) [m/s]
  Index wall_contacts =
      0;  ///< grain-wall contacts in the system (liquid bridges to a wall apart from it included)
  Index piston_contacts = 0;  ///< of them, the piston's
};

/// The piston's stiffness of the walled sample held by `sim` (header).
/// InputError when the state has no pistons (piston_sample).
[[nodiscard]] PistonStiffness compute_piston_stiffness(const Simulation& sim,
                                                       const StiffnessOptions& options = {});

}  // namespace packwave
