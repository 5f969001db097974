// The frictionless end game of an assembly by minimisation (issue 18; docs/physics.md,
// section 5, "end game").
//
// A frictionless Hertz packing held at an isotropic pressure P has an energy, the
// enthalpy
//   H(x, H_cell) = sum over contacts of (4/15) E~ sqrt(R*) h^(5/2) + P V,
// whose local minima are its equilibrium states: dH/dx_k = -F_k (the elastic force
// on grain k, since (4/15) E~ sqrt(R*) h^(5/2) is the potential of F_N^e), and for a
// stretch lambda_a of the cell edge a, at fixed reduced coordinates (affinely),
//   dH/d ln(lambda_a) = V (P - sigma_aa),
// sigma the contact stress of docs/physics.md, section 3 (positive in compression).
// Two minimisers work on the same coordinates (below), `minimiser.method`:
// L-BFGS (the default; Nocedal & Wright, Numerical Optimization, 2nd ed. 2006,
// algorithms 7.4-7.5, a backtracking line search on the Armijo condition, the
// step cut by the dynamics' blow-up guard), and FIRE 2.0. On the 4000-grain A
// assemblies L-BFGS, started from the gas at a preload of 10 P0 and then
// unloaded to P0 (protocols/preparation.cpp, MinimiserParams::preload), reaches
// the strict equilibrium in 4-11 times fewer force evaluations than the damped
// dynamics (docs/performance.md, "The preload").
// FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175 (2020)
// 109584, algorithm 2: semi-implicit Euler, the velocity mixed towards the force,
// the step raised after N_delay downhill steps, halved and the velocity zeroed
// when the power turns negative, with the half-step correction) on the grains'
// Cartesian displacements and, as in variable-cell relaxation, the cell's three
// logarithmic stretches u_a = c ln(lambda_a), c = cell_factor sqrt(V / a). With that
// length c the affine mode's stiffness V B / c^2 ~ B a is that of one grain's
// contacts, so one time step suits both. Every degree of freedom has the mean
// grain mass (a minimiser's mass, not a dynamics).
//
// The grains' velocities stay zero and the cell's rate too: the force pass then
// computes the elastic forces only (no damping), by its short elastic law
// (Simulation::evaluate_forces; contact/hertz_mindlin.hpp,
// hertz_mindlin_elastic), and the stress has no kinetic part.
// A frictionless law is required (mu = 0: F_T = 0, no torques, no history): a
// frictional packing has no energy to minimise.
#pragma once

#include <functional>
#include <string>

#include "core/names.hpp"
#include "core/parameter.hpp"
#include "dynamics/equilibrium.hpp"
#include "dynamics/simulation.hpp"

namespace packwave {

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

enum class MinimiserStatus { Converged, Budget, Uphill, Stopped, NumericalTrouble };
template <>
struct EnumNames<MinimiserStatus> {
  static constexpr std::string_view what = "minimiser status";
  static constexpr std::array table{
      std::pair{MinimiserStatus::Converged, "converged"}, std::pair{MinimiserStatus::Budget, "budget"},
      std::pair{MinimiserStatus::Uphill, "uphill"}, std::pair{MinimiserStatus::Stopped, "stopped"},
      std::pair{MinimiserStatus::NumericalTrouble, "numerical_trouble"}};
};

struct MinimiserOutcome {
  MinimiserStatus status = MinimiserStatus::Budget;
  MinimiserMethod method = MinimiserMethod::Lbfgs;
  long evaluations = 0;            ///< force evaluations
  EquilibriumResiduals residuals;  ///< at the end (kinetic 0: the grains are at rest)
  double enthalpy_start = 0.0;     ///< H at the start [J]
  double enthalpy_end = 0.0;       ///< H at the end [J]
  long restarts =
      0;  ///< FIRE: uphill steps (power F.v <= 0, velocities zeroed); L-BFGS: failed line searches
  long iterations = 0;     ///< FIRE steps or L-BFGS directions
  long capped = 0;         ///< L-BFGS directions whose step the blow-up guard cut
  double last_step = 0.0;  ///< the FIRE step at the end, in units of the dynamics' one [-]
  std::string message;
  [[nodiscard]] bool converged() const { return status == MinimiserStatus::Converged; }
};

/// The enthalpy H = elastic energy + P V of the current state [J] (P [Pa]).
[[nodiscard]] double enthalpy(const Simulation& sim, double pressure);

/// Progress: the simulation, the evaluations so far and the residuals; return
/// false to stop.
using MinimiserProgress = std::function<bool(const Simulation&, long, const EquilibriumResiduals&)>;

/// Minimise the enthalpy at isotropic pressure P [Pa] from the current state;
/// the grains and the cell are left at rest at the last evaluated state (forces
/// and stress of that state). Throws std::invalid_argument for a law with friction.
/// `progress` is called every `report_interval` evaluations.
MinimiserOutcome minimise_enthalpy(Simulation& sim, double pressure, const EquilibriumTolerances& tolerances,
                                   const MinimiserParams& params, const MinimiserProgress& progress = {},
                                   long report_interval = 200);

}  // namespace packwave
