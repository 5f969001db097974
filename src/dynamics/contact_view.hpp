// The touching contacts of a packing as its consumers see them: the packing
// statistics, the stiffness matrix, the VTK writer, the validation of input
// packings and the energy tests all read the contacts through this one
// function, with the one touching predicate of contact/hertz_mindlin.hpp.
//
// For a pair (i, j, n) of a neighbour list at reduced positions s:
//   r_ij = H (s_j + n - s_i), distance |r_ij|, normal n = r_ij / |r_ij|,
//   overlap h = (R_i + R_j) - |r_ij| >= 0 for a touching pair,
//   lever arms l = R - h/2 (contact point) or R (contact.lever_arm),
//   F_N^e = (2/3) E~ sqrt(R*) h^(3/2), K_N = E~ sqrt(R* h), K_T = 2(1-nu)/(2-nu) K_N
//   (docs/physics.md, section 2), and from the contact table of the last force
//   pass, when given: F_N (damping included), F_T, and whether F_T is at the
//   Coulomb bound (sliding: |F_T| >= mu F_N^e to within 1e-9 of it).
// A contact is force-carrying when F_N^e > 0, i.e. h > 0 (docs/physics.md,
// section 6): a touching pair at h = 0 exactly is touching but carries nothing.
#pragma once

#include <span>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "dynamics/contact_table.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

class Simulation;

struct ContactView {
  Index pair = 0;                        ///< index in the neighbour list
  Index i = 0, j = 0;                    ///< grains, i < j
  ImageShift shift;                      ///< periodic image of j
  Vec3 branch = Vec3::Zero();            ///< r_ij [m]
  double distance = 0.0;                 ///< |r_ij| [m]
  Vec3 normal = Vec3::Zero();            ///< n [-]
  double overlap = 0.0;                  ///< h [m]
  double lever_i = 0.0, lever_j = 0.0;   ///< [m]
  double reduced_radius = 0.0;           ///< R* [m]
  double normal_elastic = 0.0;           ///< F_N^e [N]
  double normal_stiffness = 0.0;         ///< K_N [N/m]
  double tangential_stiffness = 0.0;     ///< K_T (Mindlin) [N/m]
  double normal_force = 0.0;             ///< F_N of the last pass [N] (0 without a table)
  Vec3 tangential_force = Vec3::Zero();  ///< F_T, force of j on i [N] (0 without a table)
  bool sliding = false;                  ///< |F_T| at mu F_N^e (false without friction or table)

  [[nodiscard]] bool carries_force() const { return normal_elastic > 0.0; }
};

/// The touching pairs of `pairs` at reduced positions `reduced` (those the list
/// was built with); `table` (parallel to `pairs`, or null) gives the forces.
[[nodiscard]] std::vector<ContactView> touching_contacts(
    const PeriodicCell& cell, std::span<const Vec3> reduced, std::span<const double> radius,
    const HertzMindlinParams& law, std::span<const NeighborPair> pairs, const ContactTable* table);
/// The touching pairs of a simulation's list, at its current positions.
[[nodiscard]] std::vector<ContactView> touching_contacts(const Simulation& sim);

/// A liquid bridge (dynamics/capillary.hpp) at the current positions: its
/// pair, branch, gap s = |r| - R_i - R_j (negative in overlap), its pull F
/// and dF/ds (contact/liquid_bridge.hpp).
struct BridgeView {
  Index pair = 0;
  Index i = 0, j = 0;
  ImageShift shift;
  Vec3 branch = Vec3::Zero();  ///< r_ij [m]
  double gap = 0.0;            ///< [m]
  double force = 0.0;          ///< F, attractive [N]
  double stiffness = 0.0;      ///< dF/ds [N/m], <= 0
};
/// The bridges of a simulation, in pair order (none when it is dry).
[[nodiscard]] std::vector<BridgeView> bridge_views(const Simulation& sim);

/// A grain's force-carrying contact with a wall (dynamics/walls.hpp), by the
/// pair law with the wall's R* (Simulation::wall_law_of): the branch from the
/// centre to the wall, n = branch / |branch| (toward the wall), h > 0, the lever
/// l = R - h/2 or R, F_N^e, K_N and K_T as for a pair, and the tangential force
/// of the grain's history with that wall (force of the wall on the grain).
struct WallContactView {
  std::size_t wall = 0;
  Index grain = 0;
  Vec3 branch = Vec3::Zero();                               ///< centre to the wall [m]
  Vec3 normal = Vec3::Zero();                               ///< toward the wall [-]
  double overlap = 0.0, lever = 0.0, reduced_radius = 0.0;  ///< [m]
  double normal_elastic = 0.0, normal_stiffness = 0.0, tangential_stiffness = 0.0;  ///< [N], [N/m]
  Vec3 tangential_force = Vec3::Zero();                                             ///< [N]
  bool sliding = false;  ///< |F_T| at mu_w F_N^e (as ContactView's)
};
/// The grains' force-carrying wall contacts of the last pass, wall by wall, in grain order.
[[nodiscard]] std::vector<WallContactView> wall_contacts(const Simulation& sim);

/// A grain's liquid bridge with a wall (dynamics/capillary.hpp) at the current
/// positions: the branch from the centre to the wall (length R + s), the
/// normal toward the wall, the gap s (negative in overlap), its pull F and
/// dF/ds.
struct WallBridgeView {
  std::size_t wall = 0;
  Index grain = 0;
  Vec3 branch = Vec3::Zero();  ///< centre to the wall [m]
  Vec3 normal = Vec3::Zero();  ///< toward the wall [-]
  double gap = 0.0;            ///< [m]
  double force = 0.0;          ///< F, attractive [N]
  double stiffness = 0.0;      ///< dF/ds [N/m], <= 0
};
/// The grains' bridges with the walls, wall by wall, in grain order (none when dry).
[[nodiscard]] std::vector<WallBridgeView> wall_bridge_views(const Simulation& sim);

/// Elastic energy of the touching contacts, sum (2/5) F_N^e h + |F_T|^2 / (2 K_T)
/// [J] (docs/physics.md, section 2: (2/5) F_N^e h = (4/15) E~ sqrt(R*) h^(5/2) is
/// the potential of the Hertz force; the tangential spring's energy with it),
/// the grain-wall contacts' included.
[[nodiscard]] double elastic_energy(const Simulation& sim);

}  // namespace packwave
