// What the laboratory's sample is asked, as values without the engine: the
// container, the deposition (pouring, layers and taps, the lubricated
// surrogate) and the oedometer's path (protocols/laboratory.hpp;
// docs/laboratory.md). The configuration's [laboratory] section.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/names.hpp"
#include "core/parameter.hpp"
#include "dynamics/wall_material.hpp"

namespace packwave {

/// The sample's container: a vertical cylinder with a floor and a top piston,
/// or a box periodic across (x, y) and bounded along z by the floor and the piston.
enum class Container { Cylinder, Periodic };
template <>
struct EnumNames<Container> {
  static constexpr std::string_view what = "container";
  static constexpr std::array table{std::pair{Container::Cylinder, "cylinder"},
                                    std::pair{Container::Periodic, "periodic"}};
};

/// How the grains are deposited (docs/laboratory.md):
///   Layers      poured in `layers` layers, each tapped `taps` times (the dry E1 samples);
///   Pour        poured at once, not tapped;
///   Lubricated  poured in layers with the friction mu0 everywhere, not tapped,
///               the friction restored before the oedometer (the E2 surrogate).
enum class Deposition { Layers, Pour, Lubricated };
template <>
struct EnumNames<Deposition> {
  static constexpr std::string_view what = "deposition";
  static constexpr std::array table{std::pair{Deposition::Layers, "layers"},
                                    std::pair{Deposition::Pour, "pour"},
                                    std::pair{Deposition::Lubricated, "lubricated"}};
};

struct LaboratoryParams {
  Container container = Container::Cylinder;
  Deposition deposition = Deposition::Layers;
  double width = 20.0;                 ///< container's inner diameter, or the periodic box's side [a]
  double height = 20.0;                ///< height of the bed to pour [a]
  double size_min = 0.3 / 0.35;        ///< smallest bead diameter [a] (the laboratory's 0.3-0.4 mm)
  double size_max = 0.4 / 0.35;        ///< largest [a]; diameters uniform in between
  double flux = 100.0;                 ///< mass poured per unit area and time [kg/m^2/s]
  double drop_height = 5.0;            ///< fall of a grain onto the bed [a]
  std::int64_t layers = 4;             ///< layers of the deposition
  std::int64_t taps = 3;               ///< taps after each layer (Layers)
  double tap_acceleration = 2.0;       ///< peak acceleration of a tap, Gamma [g]
  double tap_duration = 10e-3;         ///< duration of a tap [s]
  double settle_time = 5e-3;           ///< longest settling after a layer or a tap [s]
  double settle_energy = 1e-6;         ///< settled: kinetic energy per grain below this m g a [-]
  double settle_force = 1e-2;          ///< and every grain's net force below this m g [-]
  double lubricated_friction = 0.02;   ///< mu0 of the lubricated deposition [-]
  double deposition_stiffness = 1e-3;  ///< Young moduli during the deposition over their own [-]
  double stiffening_damping = 0.3;     ///< damping of the stiffening's settling, rate in 1/t_g [-]
  double stiffening_time = 2.0;        ///< longest settling of each stiffening stage [t_g]
  double loose_grain_damping = 0.1;    ///< oedometer: damping of grains on < 3 contacts, rate in 1/t_i [-]
  double gravity = 9.81;               ///< g along -z [m/s^2]
  double gravity_ramp = 0.0;           ///< time over which g grows from zero [s]
  WallMaterial wall;
  double piston_mass = 1.0;     ///< piston mass / the grains' mass [-]
  double piston_damping = 1.0;  ///< piston damping, fraction of its critical damping [-]
  std::vector<double> preload = {30e3, 100e3, 400e3, 100e3, 30e3};  ///< the preload cycle [Pa]
  std::vector<double> stresses = {30e3, 100e3, 316e3, 1e6};         ///< the measured path [Pa]
  double core_margin = 5.0;            ///< the core: centres farther than this from every wall [a]
  double slice = 1.0;                  ///< thickness of the profiles' slices [a]
  std::int64_t max_steps = 2'000'000;  ///< step budget of each stress of the path
  std::int64_t check_interval = 500;   ///< steps between equilibrium checks

  template <class Self, class Visit>
  static void parameters(Self& p, Visit&& visit) {
    visit(p.container,
          ParameterSpec{"container", "-", "cylinder (floor, side, top piston) or periodic across"});
    visit(p.deposition,
          ParameterSpec{"deposition", "-",
                        "layers (poured in layers and tapped: E1), pour (at once, untapped), lubricated "
                        "(poured in layers with mu0: E2)"});
    visit(p.width, ParameterSpec{"width", "a", "inner diameter of the cylinder or side of the periodic box",
                                 3.0, kNoBound});
    visit(p.height, ParameterSpec{"height", "a", "height of the bed to pour", 1.0, kNoBound});
    visit(p.size_min, ParameterSpec{"size_min", "a", "smallest bead diameter (uniform in diameter)", 0.0,
                                    kNoBound, true});
    visit(p.size_max, ParameterSpec{"size_max", "a", "largest bead diameter; size_min for equal beads", 0.0,
                                    kNoBound, true});
    visit(p.flux,
          ParameterSpec{"flux", "kg/m^2/s", "mass poured per unit area and time", 0.0, kNoBound, true});
    visit(p.drop_height,
          ParameterSpec{"drop_height", "a", "height a grain falls onto the bed", 0.0, kNoBound, false});
    visit(p.layers, ParameterSpec{"layers", "-", "layers of the deposition", 1.0, 1e4});
    visit(p.taps, ParameterSpec{"taps", "-", "taps after each layer (deposition = layers)", 0.0, 1e6});
    visit(p.tap_acceleration,
          ParameterSpec{"tap_acceleration", "g", "peak acceleration Gamma of a tap", 0.0, kNoBound, true});
    visit(p.tap_duration,
          ParameterSpec{"tap_duration", "s", "duration of a tap (one cosine bump)", 0.0, kNoBound, true});
    visit(p.settle_time,
          ParameterSpec{"settle_time", "s", "longest settling after a layer or a tap", 0.0, kNoBound, true});
    visit(p.settle_energy,
          ParameterSpec{"settle_energy", "-", "settled: kinetic energy per grain below this, in m g a", 0.0,
                        kNoBound, true});
    visit(p.settle_force,
          ParameterSpec{"settle_force", "-", "settled: and every grain's net force below this, in m g", 0.0,
                        kNoBound, true});
    visit(p.lubricated_friction,
          ParameterSpec{"lubricated_friction", "-", "friction mu0 of the lubricated deposition", 0.0, 100.0});
    visit(
        p.deposition_stiffness,
        ParameterSpec{"deposition_stiffness", "-",
                      "Young moduli of grains and walls during the deposition over their own (1: as loaded)",
                      0.0, 1.0, true});
    visit(
        p.stiffening_damping,
        ParameterSpec{"stiffening_damping", "-",
                      "viscous damping of every grain while the moduli are restored, rate in units of 1/t_g, "
                      "t_g = a sqrt(rho_s / floor's weight stress); 0: none (choice)",
                      0.0});
    visit(p.stiffening_time, ParameterSpec{"stiffening_time", "-",
                                           "longest settling of each stage of the moduli's restoring, in "
                                           "units of t_g, where shorter than settle_time (choice)",
                                           0.0, kNoBound, true});
    visit(p.loose_grain_damping,
          ParameterSpec{
              "loose_grain_damping", "-",
              "viscous damping in the oedometer of the grains on fewer than three contacts (walls "
              "included), which cannot rest under gravity, rate in units of 1/t_i, t_i = a sqrt(rho_s "
              "/ sigma); the others take [integration] global_damping (choice)",
              0.0});
    visit(p.gravity, ParameterSpec{"gravity", "m/s^2", "gravity g along -z", 0.0, kNoBound, true});
    visit(p.gravity_ramp, ParameterSpec{"gravity_ramp", "s", "time over which g grows from zero (0: at once)",
                                        0.0, kNoBound});
    WallMaterial::parameters(p.wall, visit);
    visit(p.piston_mass, ParameterSpec{"piston_mass", "-", "mass of the top piston over the grains' mass",
                                       0.0, kNoBound, true});
    visit(p.piston_damping, ParameterSpec{"piston_damping", "-",
                                          "damping of the top piston, fraction of critical", 0.0, kNoBound});
    visit(p.preload,
          ParameterSpec{"preload", "Pa", "stresses of the preload cycle, in order", 0.0, kNoBound, true});
    visit(p.stresses,
          ParameterSpec{"stresses", "Pa", "stresses of the measured path, in order", 0.0, kNoBound, true});
    visit(p.core_margin,
          ParameterSpec{"core_margin", "a", "the core: grain centres farther than this from every wall", 0.0,
                        kNoBound});
    visit(p.slice, ParameterSpec{"slice", "a", "thickness of the profiles' slices", 0.0, kNoBound, true});
    visit(p.max_steps, ParameterSpec{"max_steps", "-", "step budget of each stress of the path", 1.0, 1e15});
    visit(p.check_interval,
          ParameterSpec{"check_interval", "-", "steps between equilibrium checks of the path", 1.0, 1e9});
  }
};

}  // namespace packwave
