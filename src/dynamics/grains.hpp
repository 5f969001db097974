// Grain data, structure of arrays: each quantity is one contiguous array indexed
// by grain, so the force pass and the integrator stream through memory.
#pragma once

#include <vector>

#include "core/material.hpp"
#include "core/types.hpp"

namespace packwave {

struct Grains {
  std::vector<double> radius;   ///< R [m]
  std::vector<double> mass;     ///< m [kg]
  std::vector<double> inertia;  ///< moment of inertia (2/5) m R^2 [kg m^2]
  std::vector<Vec3> reduced;    ///< reduced coordinates s (r = H s) [-]
  std::vector<Vec3> velocity;   ///< fluctuating velocity v~ (full velocity is L r + v~) [m/s]
  std::vector<Vec3> omega;      ///< angular velocity [rad/s]
  std::vector<Vec3> force;      ///< net force of the last evaluation [N]
  std::vector<Vec3> torque;     ///< net torque of the last evaluation [N m]

  [[nodiscard]] Index size() const { return static_cast<Index>(radius.size()); }

  /// Grains of the given radii at rest, with mass and inertia from the material density.
  static Grains make(const Material& material, const std::vector<double>& radii,
                     const std::vector<Vec3>& reduced_positions);
  /// Sum of sphere volumes [m^3].
  [[nodiscard]] double solid_volume() const;
  [[nodiscard]] double total_mass() const;
};

}  // namespace packwave
