// Plane-wave velocities of an anisotropic elastic medium from its 6 x 6
// stiffness C (Voigt order xx, yy, zz, yz, xz, xy, engineering shears, so that
// C_IJ = C_ijkl with I = (ij), J = (kl)) and its density rho: for a unit
// propagation direction n, the Christoffel matrix
//     Gamma_ik = C_ijkl n_j n_l / rho
// is symmetric positive for a stable medium, and its eigenvalues are the
// squares of the three velocities; its eigenvectors are the polarisations
// (Auld, Acoustic Fields and Waves in Solids, 1973, ch. 7). The quasi-
// longitudinal wave (P) is the one polarised closest to n; the two others are
// the shear waves, S1 the faster and S2 the slower. For an isotropic C,
// P = sqrt((B + 4G/3) / rho) and S1 = S2 = sqrt(G / rho) in every direction
// (docs/physics.md, section 8).
//
// How far C is from isotropy: the universal anisotropy index (Ranganathan &
// Ostoja-Starzewski, Phys. Rev. Lett. 101, 055504, 2008)
//     A_U = 5 G_V / G_R + K_V / K_R - 6  >= 0,   0 exactly for an isotropic C,
// with the Voigt averages K_V = B, G_V = G of docs/physics.md, section 7 and the
// Reuss averages from the compliance S = C^-1:
//     1 / K_R = S11 + S22 + S33 + 2 (S12 + S13 + S23),
//     15 / G_R = 4 (S11 + S22 + S33) - 4 (S12 + S13 + S23) + 3 (S44 + S55 + S66).
#pragma once

#include "core/types.hpp"
#include "elasticity/stiffness.hpp"

namespace packwave {

struct WaveVelocities {
  Vec3 direction = Vec3::UnitX();  ///< unit propagation direction
  double p = 0.0;                  ///< quasi-longitudinal [m/s]
  double s1 = 0.0;                 ///< faster shear wave [m/s]
  double s2 = 0.0;                 ///< slower shear wave [m/s]
  Vec3 p_polarization = Vec3::UnitX();
};

/// The Christoffel matrix C_ijkl n_j n_l / rho [m^2/s^2] of a unit direction n.
[[nodiscard]] Mat3 christoffel_matrix(const Mat6& c, double density, const Vec3& n);

/// Velocities along `direction` (normalised here; it must not be zero).
/// Negative eigenvalues (an unstable C) give velocity 0.
[[nodiscard]] WaveVelocities wave_velocities(const Mat6& c, double density, const Vec3& direction);

/// The universal anisotropy index A_U of the header (0 for an isotropic C).
[[nodiscard]] double anisotropy_index(const Mat6& c);

}  // namespace packwave
