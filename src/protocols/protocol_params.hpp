// What the procedures are asked to do, as values the configuration holds
// without the engine: the procedures' and loading paths' names, the end game,
// the parameters of C's mixing (protocols/mixing.hpp) and of the enthalpy
// minimiser (protocols/enthalpy_minimiser.hpp), each with its declared
// parameters (core/parameter.hpp) and its names (core/names.hpp).
#pragma once

#include <cstdint>

#include "core/names.hpp"
#include "core/parameter.hpp"

namespace packwave {

enum class Protocol { A, B, C, D };
template <>
struct EnumNames<Protocol> {
  static constexpr std::string_view what = "protocol";
  static constexpr std::array table{std::pair{Protocol::A, "A"}, std::pair{Protocol::B, "B"},
                                    std::pair{Protocol::C, "C"}, std::pair{Protocol::D, "D"}};
};

/// How a frictionless assembly (A, and the A state of C) comes to rest once the
/// gas has jammed (docs/physics.md, section 5; docs/model_choices.md "End game"):
/// the damped dynamics alone, or (the default) the enthalpy minimiser
/// (enthalpy_minimiser.hpp) at minimiser.preload x P0, then at P0, and then the
/// dynamics from rest, which confirms the criterion.
enum class EndGame { Dynamics, Minimise };
/// preparation.end_game; the default first, as the configuration lists them.
template <>
struct EnumNames<EndGame> {
  static constexpr std::string_view what = "end game";
  static constexpr std::array table{std::pair{EndGame::Minimise, "minimise"},
                                    std::pair{EndGame::Dynamics, "dynamics"}};
};

/// How the cell is loaded along a path:
///   Isotropic   every axis under stress control at the target pressure P;
///   Oedometric  the stress along `axis` driven to the target sigma_aa, the
///               lateral cell lengths fixed (strain control at rate 0: the
///               lateral strains stay exactly zero), the lateral stresses free
///               (the laboratory's oedometer, docs/physics.md, section 10).
///   Triaxial    the lateral stresses held at P (stress control), the length
///               along `axis` prescribed: strained at the capped rate of the
///               cell law to the step's target, then held while the sample
///               comes to rest (docs/physics.md, section 10).
/// The equilibrium criterion is the one of the isotropic paths, on the
/// stress-controlled axes, with the target as its stress scale.
enum class Loading { Isotropic, Oedometric, Triaxial };
/// `packwave compress --path`, study.path, path.loading of summaries.
template <>
struct EnumNames<Loading> {
  static constexpr std::string_view what = "loading path";
  static constexpr std::array table{std::pair{Loading::Isotropic, "isotropic"},
                                    std::pair{Loading::Oedometric, "oedometric"},
                                    std::pair{Loading::Triaxial, "triaxial"}};
};

struct MixingParams {
  double dilation = 1.005;       ///< lambda [-]
  double velocity = 1.0;         ///< r.m.s. velocity per component of the agitation [m/s]
  double msd_target = 1.0;       ///< mean square displacement to reach [a^2]
  long max_steps = 5'000'000;    ///< step budget of the mixing
  long check_interval = 500;     ///< steps between displacement updates
  long plateau_window = 100000;  ///< steps over which a levelled-off MSD ends the mixing; 0: never
  double plateau_growth = 0.02;  ///< relative MSD growth below which it has levelled off [-]
  double dt_factor = 0.15;       ///< as integration.dt_factor, for the collision stiffness [-]
  std::uint64_t seed = 1;

  /// The declared parameters (core/parameter.hpp): [mixing] of the configuration
  /// (dt_factor and seed come from [integration] and [preparation]).
  template <class Self, class Visit>
  static void parameters(Self& m, Visit&& visit) {
    visit(m.dilation,
          ParameterSpec{"dilation", "-",
                        "procedure C: factor lambda on the cell and the coordinates of the A state", 1.0, 1.5,
                        true, false});
    visit(m.velocity, ParameterSpec{"velocity", "m/s",
                                    "procedure C: r.m.s. velocity per component of the agitation (elastic "
                                    "frictionless collisions; choice)",
                                    0.0, kNoBound, true});
    visit(m.msd_target,
          ParameterSpec{"msd_target", "-",
                        "procedure C: mix until the mean square displacement reaches this, in a^2", 0.0,
                        kNoBound, true});
    visit(m.max_steps, ParameterSpec{"max_steps", "-", "procedure C: step budget of the mixing", 1.0, 1e15});
    visit(m.plateau_window, ParameterSpec{"plateau_window", "-",
                                          "procedure C: the mixing also ends when the MSD grew by less than "
                                          "plateau_growth over this many steps (0: never)",
                                          0.0, 1e15});
    visit(m.plateau_growth,
          ParameterSpec{"plateau_growth", "-",
                        "procedure C: relative growth of the MSD over plateau_window below which "
                        "it has levelled off",
                        0.0, 1.0, true});
  }
};

/// FIRE 2.0 or L-BFGS (see the header).
enum class MinimiserMethod { Fire, Lbfgs };
/// minimiser.method; the default first, as the configuration lists them.
template <>
struct EnumNames<MinimiserMethod> {
  static constexpr std::string_view what = "minimiser method";
  static constexpr std::array table{std::pair{MinimiserMethod::Lbfgs, "lbfgs"},
                                    std::pair{MinimiserMethod::Fire, "fire"}};
};

struct MinimiserParams {
  /// The method: declared with the configuration's keys (config/config.cpp,
  /// minimiser.method), not in parameters() below (a choice, not a number).
  MinimiserMethod method = MinimiserMethod::Lbfgs;
  /// Largest FIRE step, in units of the dynamics' time step [-].
  double max_step = 2.0;
  /// Smallest FIRE step, same units [-].
  double min_step = 0.02;
  /// Downhill steps before the step may grow (FIRE 2.0's N_delay) [-].
  long delay = 20;
  double step_growth = 1.1;    ///< f_inc [-]
  double step_shrink = 0.5;    ///< f_dec [-]
  double mixing_start = 0.25;  ///< alpha_start [-]
  double mixing_decay = 0.99;  ///< f_alpha [-]
  long uphill_limit = 2000;    ///< consecutive uphill steps that stop it (N_P-max) [-]
  double cell_factor = 1.0;    ///< c = cell_factor sqrt(V / a) [-]
  /// The minimiser stops when every residual is below this fraction of its
  /// tolerance (the dynamics then confirms the criterion itself) [-].
  double margin = 0.5;
  long max_evaluations = 500'000;  ///< force evaluations budget
  /// The dynamical assembly hands over once the controlled stresses are within
  /// this of P (the gas has jammed) [-]. 1 (the default): at the first check,
  /// so that the minimiser compresses the gas itself: the dynamics' compression
  /// of the gas to 2 % of P0 alone costs 300 000 steps at 4000 grains
  /// (docs/performance.md, "L-BFGS from the gas").
  double handover_stress = 1.0;
  /// Steps of the dynamics after the minimisation, from rest, before the
  /// criterion is checked again (the state must stay at rest) [-].
  long confirm_steps = 1000;
  /// First relax the grains in the fixed cell (the energy, not the enthalpy),
  /// then the grains and the cell together (see the header) [-].
  bool fixed_cell_first = false;
  /// Correction pairs (s, y) that L-BFGS keeps [-].
  long lbfgs_memory = 10;
  /// The preload: the minimiser first finds the equilibrium at preload x P0,
  /// then unloads to P0 (protocols/preparation.hpp; 1: at P0 directly). Near
  /// jamming the frictionless packing creeps towards its jammed density, and the
  /// creep is shorter where the packing is stiffer: at 10 P0 the A assemblies
  /// reach the strict equilibrium in fewer force evaluations, within the
  /// dynamics' scatter of Phi, z* and moduli (docs/performance.md, "The
  /// preload") [-].
  double preload = 10.0;

  /// The declared parameters (core/parameter.hpp): [minimiser] of the configuration.
  template <class Self, class Visit>
  static void parameters(Self& t, Visit&& visit) {
    visit(t.method,
          ParameterSpec{"method", "-",
                        "the enthalpy minimiser of the frictionless end game: lbfgs (limited-memory BFGS "
                        "with a backtracking line search) or fire (FIRE 2.0 with the cell's stretches; "
                        "choice)"});
    visit(t.max_step, ParameterSpec{"max_step", "-", "largest FIRE step, in units of the dynamics' time step",
                                    0.0, 100.0, true, false});
    visit(t.min_step,
          ParameterSpec{"min_step", "-", "smallest FIRE step, in units of the dynamics' time step", 0.0, 1.0,
                        true, false});
    visit(t.delay,
          ParameterSpec{"delay", "-", "downhill steps before the FIRE step may grow (N_delay)", 0.0, 1e6});
    visit(t.step_growth,
          ParameterSpec{"step_growth", "-", "factor of the FIRE step after a downhill step (f_inc)", 1.0, 2.0,
                        true, false});
    visit(t.step_shrink,
          ParameterSpec{"step_shrink", "-", "factor of the FIRE step after an uphill step (f_dec)", 0.0, 1.0,
                        true, true});
    visit(t.mixing_start,
          ParameterSpec{"mixing_start", "-", "initial mixing of the velocity towards the force (alpha_start)",
                        0.0, 1.0, true, true});
    visit(t.mixing_decay,
          ParameterSpec{"mixing_decay", "-", "factor of the mixing after a downhill step (f_alpha)", 0.0, 1.0,
                        true, false});
    visit(t.uphill_limit,
          ParameterSpec{"uphill_limit", "-", "consecutive uphill steps that stop the minimiser", 1.0, 1e9});
    visit(t.cell_factor, ParameterSpec{"cell_factor", "-",
                                       "the cell's stretch variables are cell_factor sqrt(V/a) ln(lambda)",
                                       0.0, kNoBound, true});
    visit(t.margin, ParameterSpec{"margin", "-",
                                  "the minimiser stops below this fraction of each equilibrium tolerance",
                                  0.0, 1.0, true, false});
    visit(t.max_evaluations,
          ParameterSpec{"max_evaluations", "-", "force evaluations budget of the minimiser", 1.0, 1e15});
    visit(t.handover_stress,
          ParameterSpec{"handover_stress", "-",
                        "the dynamics hands over to the minimiser once each controlled stress is within "
                        "this of P (the gas has jammed; 1: at the first check, from the gas)",
                        0.0, 1.0, true, false});
    visit(t.confirm_steps,
          ParameterSpec{"confirm_steps", "-",
                        "steps of the dynamics from rest after the minimisation before the criterion is "
                        "checked again",
                        0.0, 1e9});
    visit(t.fixed_cell_first,
          ParameterSpec{"fixed_cell_first", "-",
                        "first relax the grains in the fixed cell, then the grains and the cell together"});
    visit(t.lbfgs_memory,
          ParameterSpec{"lbfgs_memory", "-", "correction pairs that L-BFGS keeps", 1.0, 1000.0});
    visit(t.preload, ParameterSpec{"preload", "-",
                                   "the minimiser first finds the equilibrium at preload x P0, then unloads "
                                   "to P0 (1: at P0 directly; choice)",
                                   1.0, 1e4});
  }
};

}  // namespace packwave
