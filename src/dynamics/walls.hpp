// Rigid walls and gravity: the container of the laboratory's sample
// (../shared/MODEL.md, section 10; docs/laboratory.md).
//
// A wall is a body of infinite mass: a horizontal plane (the floor, a piston)
// or a vertical cylinder (the side of the container), seen by each grain
// through the contact law of grain pairs (contact/hertz_mindlin.hpp) with
//   R* = R            for a plane,
//   R* = sqrt(R_a R_b), 1/R_a = 1/R - 1/R_c, R_b = R, inside a cylinder of
//                     radius R_c (concave across, flat along its axis: the
//                     equivalent radius of an elliptical contact, an
//                     approximation for R_c >> R; a *choice*, MODEL.md s.10),
//   m* = m,
// and the moduli of two materials, 1/E* = (1 - nu_g^2)/E_g + (1 - nu_w^2)/E_w,
// 1/G* = (2 - nu_g)/G_g + (2 - nu_w)/G_w: F_N^e = (4/3) E* sqrt(R*) h^(3/2),
// K_N = 2 E* c, K_T = 8 G* c, c = sqrt(R* h), which the pair law computes when
// its E~ is 2 E* and its K_T / K_N, 2 (1 - nu) / (2 - nu), is 4 G* / E*
// (wall_law()). Each grain keeps its own tangential history with each wall.
//
// Walls move along z, and an imposed plane across too: fixed, imposed (an
// offset against time common to the imposed walls: the container's in a tap,
// the top piston as a pulse's source, wave/piston_pulse.hpp; its x and y parts
// a plane's sliding, which moves no contact point but shears every contact,
// as a shear transducer does), or driven by a stress (a piston of mass M
// under a load sigma A toward the grains, with a viscous damping rate gamma:
// M dv/dt = F_z + f sigma A - M gamma' v, f the side the grains are on, the
// damping gamma' = gamma min(1, |F_z| / sigma A) in proportion to the load the
// grains carry: a piston on a few loose grains of the surface is not held
// back, one that carries its load is damped at gamma),
// advanced by semi-implicit Euler before each drift (Simulation::run).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"
#include "core/names.hpp"
#include "dynamics/grains.hpp"
#include "dynamics/wall_material.hpp"

namespace packwave {

enum class WallShape { Plane, Cylinder };
template <>
struct EnumNames<WallShape> {
  static constexpr std::string_view what = "wall shape";
  static constexpr std::array table{std::pair{WallShape::Plane, "plane"},
                                    std::pair{WallShape::Cylinder, "cylinder"}};
};

enum class WallDrive { Fixed, Imposed, Stress };
template <>
struct EnumNames<WallDrive> {
  static constexpr std::string_view what = "wall drive";
  static constexpr std::array table{std::pair{WallDrive::Fixed, "fixed"},
                                    std::pair{WallDrive::Imposed, "imposed"},
                                    std::pair{WallDrive::Stress, "stress"}};
};

/// The pair law of a grain of `grains` against a wall of `wall` (header):
/// E~ = 2 E*, nu such that 2 (1 - nu) / (2 - nu) = 4 G* / E*, mu_w, zeta_w.
/// `stiffness_scale` multiplies both Young moduli (so E* and G*): the walls
/// follow a pair law softened by that factor (a deposition's, laboratory.hpp).
[[nodiscard]] HertzMindlinParams wall_law(const Material& grains, const WallMaterial& wall, LeverArm lever,
                                          double stiffness_scale = 1.0);

/// R* of a grain of radius r inside a cylinder of radius rc (header).
[[nodiscard]] double cylinder_reduced_radius(double r, double rc);

struct Wall {
  std::string name;  ///< "floor", "piston", "side" (reports)
  WallShape shape = WallShape::Plane;
  WallDrive drive = WallDrive::Fixed;
  double facing = 1.0;    ///< plane: +1 grains above it (a floor), -1 grains below it (a top piston)
  double position = 0.0;  ///< plane: its height z; cylinder: its offset along z [m]
  double base = 0.0;      ///< position at zero imposed offset [m]
  double center_x = 0.0;  ///< cylinder axis [m]
  double center_y = 0.0;
  double radius = 0.0;    ///< cylinder radius R_c [m] (it is unbounded along z)
  double velocity = 0.0;  ///< along z [m/s]
  /// Across z, of an imposed wall: the x and y parts of the imposed offset's
  /// rate over the step [m/s] (z left 0); not saved (whoever imposes it sets
  /// it again). A cylinder's axis moves with it.
  Vec3 lateral_velocity = Vec3::Zero();
  double area = 0.0;           ///< a plane's loaded area (the container's cross-section) [m^2]
  double target_stress = 0.0;  ///< stress drive: the load per area, toward the grains [Pa]
  double mass = 0.0;           ///< stress drive: M [kg]
  double damping_rate = 0.0;   ///< stress drive: gamma [1/s]
  double max_speed = 0.0;      ///< stress drive: |v| bound [m/s], 0: none
  WallMaterial material;
  Vec3 force = Vec3::Zero();  ///< force of the grains on the wall at the last pass [N]
};

/// What each grain keeps of its contact with one wall: history and F_N are
/// zero where `touching` is 0 (the pass clears them when a contact opens and
/// touches nothing else; a state file's are made so when read).
struct WallContacts {
  std::vector<ContactHistory> history;  ///< per grain
  std::vector<double> normal_force;     ///< F_N at the last pass [N]
  std::vector<std::uint8_t> touching;   ///< 1 when touching at the last pass
  std::vector<std::uint8_t> bridged;  ///< 1 when a liquid bridge holds the grain to the wall (capillary.hpp)
};

/// The surface gap s [m] between a grain of radius r at x and a wall
/// (negative in overlap), and the unit normal from the grain toward the wall.
struct WallSurfaceGap {
  double gap = 0.0;
  Vec3 toward = Vec3::Zero();
};
[[nodiscard]] WallSurfaceGap wall_surface_gap(const Wall& wall, const Vec3& x, double r);

struct WallSet {
  std::vector<Wall> walls;
  std::vector<WallContacts> contacts;  ///< one per wall, one entry per grain
  Vec3 gravity = Vec3::Zero();         ///< g [m/s^2] (full value)
  double gravity_start = 0.0;          ///< time at which g starts growing [s]
  double gravity_ramp = 0.0;           ///< duration of its linear growth from zero [s]; 0: at once
  /// The offset of the imposed walls against time [m] (a tap along z,
  /// protocols/laboratory.hpp; a pulse's piston, wave/piston_pulse.hpp); not
  /// saved: whoever imposes it sets it again.
  std::function<Vec3(double t)> imposed_offset;

  [[nodiscard]] bool active() const { return !walls.empty() || gravity != Vec3::Zero(); }
  [[nodiscard]] Vec3 gravity_at(double t) const;
  /// One entry per grain in every wall's contacts (new grains touch nothing).
  void resize(Index grains);
  /// The walls' positions and velocities over [t, t + dt] (header).
  void advance(double t, double dt);
  /// Forget every grain-wall history (friction switched on, as for pairs).
  void reset_tangential();
  [[nodiscard]] std::size_t memory_bytes() const;
  /// Index of the wall of that name, or -1.
  [[nodiscard]] int find(const std::string& name) const;
};

/// Where a grain of radius r at x meets a wall: `touching` when its surface
/// reaches it, the branch from the centre to the wall along the wall's
/// normal (its length the centre's distance, at least 1e-6 r: a centre past
/// the wall, a blow-up, keeps the wall's normal), the overlap h = r - |branch|
/// and R* (header).
struct WallGap {
  bool touching = false;
  Vec3 branch = Vec3::Zero();
  double overlap = 0.0;
  double reduced_radius = 0.0;
};
[[nodiscard]] WallGap wall_gap(const Wall& wall, const Vec3& x, double r);

/// What the force pass needs to add the walls and gravity to grains [b0, b1).
struct BodyForceInput {
  const WallSet* set = nullptr;
  const HertzMindlinParams* laws = nullptr;  ///< one per wall (wall_law())
  double dt = 0.0;
  Vec3 gravity = Vec3::Zero();  ///< at this pass [m/s^2]
};

/// Adds gravity and the grain-wall contacts to the forces and torques of
/// grains [b0, b1) at positions x, counts their wall contacts in `counts`,
/// updates their histories in `contacts`, and sets wall_force[w] to the
/// reaction, the force of these grains on wall w. Pure in everything but its outputs.
void add_body_forces(const BodyForceInput& in, Index b0, Index b1, const Vec3* x, Grains& grains,
                     std::vector<WallContacts>& contacts, std::uint16_t* counts, Vec3* wall_force);

}  // namespace packwave
