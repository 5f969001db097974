// What the laboratory's sample shows (docs/laboratory.md): the stresses on
// its walls, K0 and the Janssen ratio, its solid fraction whole and in its
// core, the coordination and fabric of its core, and its profiles along z.
//
// The walls are found by their names (protocols/laboratory.hpp): "floor" (a
// plane facing up), "piston" (a plane facing down; without it the top of the
// sample is the highest grain's top) and "side" (the cylinder; without it the
// sample is periodic across). Stresses are positive in compression:
//   sigma_top     F_z(piston) / A,  sigma_bottom  -F_z(floor) / A;
//   sigma_lateral sum of the side's normal forces / (2 pi R_c H), or, periodic
//                 across, (sigma_xx + sigma_yy) / 2 of the grain contacts
//                 over the sample's volume A H;
//   K0 = sigma_lateral / ((sigma_top + sigma_bottom) / 2);
//   Janssen ratio sigma_bottom / sigma_top (1 without wall friction or weight).
// Volumes of grains in a slab z1 < z < z2 are exact (the sphere's slice,
// pi [R^2 u - u^3 / 3] between its bounds); across (the core's radius) a grain
// counts by its centre. The core's coordination z* is the mean number of
// touching contacts of its grains with at least two (fewer cannot hold a
// grain under gravity: the rattlers).
#pragma once

#include <vector>

#include "dynamics/contact_view.hpp"
#include "dynamics/simulation.hpp"

namespace packwave {

struct LaboratoryMeasures {
  double floor = 0.0;  ///< z of the floor [m]
  double top = 0.0;    ///< z of the piston, or of the highest grain's top [m]
  double area = 0.0;   ///< cross-section A [m^2]
  double sigma_top = 0.0, sigma_bottom = 0.0, sigma_lateral = 0.0;  ///< [Pa]
  double k0 = 0.0, janssen_ratio = 0.0;                             ///< [-]
  double phi = 0.0;                                                 ///< grains' volume / (A H) [-]
  double phi_core = 0.0;  ///< in the core (NaN when the sample has none) [-]
  double z_star_core = 0.0;
  double fabric_zz = 0.0;  ///< <n_z^2> of the grain contacts [-] (1/3 when isotropic)
  Index core_grains = 0;
  Index contacts = 0;  ///< touching grain-grain contacts
};

struct ProfileSlice {
  double z = 0.0;             ///< height of the slice's middle above the floor [m]
  double phi = 0.0;           ///< solid fraction [-]
  double coordination = 0.0;  ///< mean touching contacts (walls included) of its grains [-]
  double sigma_zz = 0.0;      ///< [Pa], from the grains whose centres are in it
  Index grains = 0;
};

/// Touching contacts per grain, `pairs` (touching_contacts(sim)) and walls.
[[nodiscard]] std::vector<int> contact_counts(const Simulation& sim, const std::vector<ContactView>& pairs);

/// `core_margin` [m]: the core's distance from every wall.
[[nodiscard]] LaboratoryMeasures measure_laboratory(const Simulation& sim, double core_margin);
/// Slices of thickness `slice` [m] from the floor to the top.
[[nodiscard]] std::vector<ProfileSlice> laboratory_profile(const Simulation& sim, double slice);

/// Volume of a sphere of radius r centred at zc between the planes z1 < z2 [m^3].
[[nodiscard]] double sphere_slab_volume(double r, double zc, double z1, double z2);

}  // namespace packwave
