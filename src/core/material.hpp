// Grain material (docs/physics.md, section 1).
//
//   E~    = E / (1 - nu^2)                    plane-strain modulus      [Pa]
//   kappa = (E~ / P)^(2/3)                    stiffness level           [-]
//   I     = eps_dot * sqrt(m / (a P))         inertia number            [-]
//
// Defaults are glass beads as in Agnolin et al. (2005): E = 70 GPa, nu = 0.3;
// the density 2500 kg/m^3 and the diameter 0.35 mm are *choices* (docs/physics.md).
#pragma once

#include <cmath>
#include <numbers>

#include "core/parameter.hpp"

namespace packwave {

/// Volume of a sphere of radius r, (4/3) pi r^3 [m^3].
[[nodiscard]] constexpr double sphere_volume(double radius) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

struct Material {
  double diameter = 0.35e-3;    ///< reference grain diameter a [m]
  double young_modulus = 70e9;  ///< E [Pa]
  double poisson_ratio = 0.3;   ///< nu [-], in (-1, 0.5)
  double density = 2500.0;      ///< rho_s [kg/m^3] (choice: not stated in the papers)

  /// E~ = E / (1 - nu^2) [Pa].
  [[nodiscard]] double plane_strain_modulus() const {
    return young_modulus / (1.0 - poisson_ratio * poisson_ratio);
  }
  /// kappa = (E~ / P)^(2/3) [-].
  [[nodiscard]] double stiffness_level(double pressure) const {
    return std::pow(plane_strain_modulus() / pressure, 2.0 / 3.0);
  }
  /// Mass of a sphere of radius r [kg].
  [[nodiscard]] double sphere_mass(double radius) const { return density * sphere_volume(radius); }
  /// Inertial time t_i = a sqrt(rho_s / P) [s]: the damping rates' unit.
  [[nodiscard]] double inertial_time(double pressure) const {
    return diameter * std::sqrt(density / pressure);
  }
  /// Moment of inertia of a solid sphere, (2/5) m r^2 [kg m^2].
  [[nodiscard]] double sphere_inertia(double radius) const {
    return 0.4 * sphere_mass(radius) * radius * radius;
  }
  /// The declared parameters (core/parameter.hpp): [material] of the configuration.
  template <class Self, class Visit>
  static void parameters(Self& m, Visit&& visit) {
    visit(m.diameter,
          ParameterSpec{"diameter", "m", "reference grain diameter a (0.3-0.4 mm beads in the experiments)",
                        0.0, kNoBound, true, false});
    visit(m.young_modulus,
          ParameterSpec{"young_modulus", "Pa", "Young modulus E of the grains (glass: 70 GPa)", 0.0, kNoBound,
                        true});
    visit(m.poisson_ratio, ParameterSpec{"poisson_ratio", "-", "Poisson ratio nu of the grains (glass: 0.3)",
                                         -1.0, 0.5, true, true});
    visit(m.density,
          ParameterSpec{"density", "kg/m^3", "grain density rho_s (choice: not stated in the papers)", 0.0,
                        kNoBound, true});
  }

  /// Strain rate that corresponds to an inertia number I at pressure P for a
  /// grain of the reference diameter: eps_dot = I sqrt(a P / m) [1/s].
  [[nodiscard]] double strain_rate_for_inertia(double inertia_number, double pressure) const {
    const double m = sphere_mass(0.5 * diameter);
    return inertia_number * std::sqrt(diameter * pressure / m);
  }
};

}  // namespace packwave
