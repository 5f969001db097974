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
#include "protocols/protocol_params.hpp"

namespace packwave {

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
