// The laboratory's sample (docs/laboratory.md; ../shared/MODEL.md, section 10):
// the container and its walls, the deposition under gravity (pouring at a
// flux from a drop height, layers, taps, the lubricated surrogate) and the
// oedometer (the top piston under a stress, the bottom one fixed).
//
// Pouring: grains are released in batches from a slab of 2 a just above the
// bed's surface (the highest top of the grains that touch something, or the
// floor), at random positions without overlap, moving down at the speed of
// their fall from `drop_height`, sqrt(2 g h): the free fall above the slab is
// the closed form, not simulated. A batch holds about 15 % of the slab's
// volume in grains; the next one comes after the time that pours its mass at
// the flux, inserted mass / (flux A). A grain that finds no room waits for the
// next batch. A layer ends with the settling: until the kinetic energy per
// grain is below settle_energy m g a and every grain's net force below
// settle_force m g (m, the mass of a bead of diameter a), or settle_time.
// Softened deposition (a choice, docs/model_choices.md): during the deposition
// the Young moduli of grains and walls are deposition_stiffness times their
// own. Under the weight of a bed of 20 a the stiffness number kappa = (E~ /
// rho g H)^(2/3) stays near 1e4 at 1e-3 (the rigid limit; the paper's states
// at 1 MPa have 1 800), the restitution is the damping ratio's whatever the
// modulus (MODEL.md s.2), and the impact time step grows as E^(-2/5), 16
// times at 1e-3. The moduli are then restored by stages of a factor of 10 at
// most, each stage settled as a layer is, the last exactly the material's.
// That settling is a numerical step between two static beds, so every grain
// is damped viscously there, at stiffening_damping / t_g with t_g = a sqrt(rho_s
// / sigma_g), sigma_g the bed's weight over its floor: undamped, a rattler
// rolling on the floor (no rolling resistance, MODEL.md s.2) kept the energy
// above the bound and each stage ran to settle_time (docs/laboratory.md).
// A stage lasts at most settle_time, and no more than stiffening_time t_g
// where that is shorter (deep beds, long settle_time): the contacts
// re-equilibrate under the new moduli within a fraction of t_g, and what still
// moves after it, beads of the surface rolling under their weight, goes on in
// the next stage or the oedometer at the same pace whatever the moduli, at a
// time step that the stiffer stages make up to 16 times smaller.
// Tapping: the floor and the side (the container) rise and fall by one cosine
// bump, z(t) = Z (1 - cos(2 pi t / tau)) / 2, Z = 2 Gamma g (tau / 2 pi)^2, so
// that its peak acceleration is Gamma g; then the settling.
// The oedometer: the piston placed on the highest grain's top, of mass
// piston_mass x the grains', damped at piston_damping of the critical rate
// 2 sqrt(k / M) of a bed of stiffness k = E~^(2/3) sigma^(1/3) A / H (the
// modulus scale of a Hertzian packing) times the fraction of its load the
// grains carry (dynamics/walls.hpp), its speed capped at the inertia
// number I_max of the cell law (H sqrt(a sigma / m) I_max). Each stress of
// the path ends at equilibrium: every grain's force below force a^2 sigma
// and torque below torque a^3 sigma, the piston's force within stress x
// sigma A of its load, the kinetic energy per grain below kinetic sigma a^3
// (the tolerances of dynamics/equilibrium_tolerances.hpp with sigma for P).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "analysis/laboratory_measures.hpp"
#include "dynamics/equilibrium.hpp"
#include "dynamics/equilibrium_tolerances.hpp"
#include "dynamics/simulation.hpp"
#include "protocols/laboratory_params.hpp"

namespace packwave {

struct LaboratoryPlan {
  LaboratoryParams params;
  std::uint64_t seed = 1;
  double friction = 0.3;             ///< mu of the grains (and walls: params.wall.friction) when loaded [-]
  double damping_ratio = 0.98;       ///< zeta of the grain contacts [-]
  double dt_factor = 0.15;           ///< of the time steps (dynamics/time_step.hpp)
  double force_factor = 10.0;        ///< of the oedometer's time step (dynamics/time_step.hpp)
  double max_inertia_number = 1e-3;  ///< the piston's speed cap [-]
  double skin = 0.1;                 ///< Verlet skin [a]
  /// Global damping of the oedometer's steps (none during deposition; grains
  /// on fewer than three contacts take params.loose_grain_damping instead,
  /// oedometer.cpp), in units of 1 / t_i, t_i = a sqrt(rho_s / sigma)
  /// (config/config.hpp, [integration]) [-].
  double global_damping = 0.3;
  EquilibriumTolerances tolerances;
};

/// Where a deposition is, for checkpoints: what it has done.
struct DepositionProgress {
  std::int64_t layer = 0;      ///< layers finished (poured, settled, tapped)
  std::int64_t poured = 0;     ///< grains poured in all
  std::int64_t batch = 0;      ///< batches released in all
  std::int64_t tap = 0;        ///< taps done in the current layer
  bool settled = false;        ///< the current layer's pouring has settled
  std::int64_t stiffened = 0;  ///< stages of the moduli's restoring done (after the layers)
  std::int64_t settlings = 0;  ///< settlings done (after each layer, tap and stiffening stage)
  std::int64_t unsettled = 0;  ///< of them, those that ended at their longest, not at rest
};

/// The grains the container is filled with: the count for the bed's height
/// at a solid fraction of 0.6 and each one's diameter, from the seed [m].
[[nodiscard]] std::vector<double> laboratory_diameters(const LaboratoryParams& p, const Material& m,
                                                       std::uint64_t seed);

/// The empty container (walls, gravity, the cell around them) with the
/// first batch of grains; the time step for the impacts of the deposition.
[[nodiscard]] Simulation make_container(const Material& material, const LaboratoryPlan& plan, int threads);

/// The steps the plan is expected to take: its deposition's (the pouring time
/// M / (flux A) at a solid fraction of 0.6, each layer's settling and each
/// tap with its settling, all at their longest, over the deposition's time
/// step, and each stage of the stiffening at its longest settling) and
/// kOedometerSteps per stress of its path (the mean over the stresses of the
/// three samples of docs/performance.md, "The laboratory's sample", which
/// does not grow with the sample's size there). For the study's cost
/// (study/plan.hpp).
inline constexpr double kOedometerSteps = 7.3e4;
[[nodiscard]] double expected_laboratory_steps(const Material& material, const LaboratoryPlan& plan);

/// Reasons the plan cannot make a sample, for the front doors' messages: a
/// container narrower than 3 diameters, beads that do not fit, an empty path.
[[nodiscard]] std::vector<std::string> laboratory_plan_errors(const LaboratoryParams& p);

/// Progress of a deposition or of the oedometer: a label ("layer 2 pour", "tap
/// 3", "sigma 1e5"), the simulation; return false to stop. `checkpoint` is
/// true where a saved state resumes to the same bits (between batches and taps).
using LaboratoryProgress = std::function<bool(const std::string& stage, const Simulation& sim,
                                              const DepositionProgress& where, bool checkpoint)>;

struct DepositionOutcome {
  bool completed = false;  ///< false: stopped by the progress callback
  RunStatus status = RunStatus::Completed;
  std::string message;
  long steps = 0;
  Index grains = 0;
  double poured_time = 0.0;  ///< physical time of the pouring [s]
};

/// Pour (and tap) the grains of the plan into `sim` (from make_container, or a
/// checkpoint with `where`), ending settled with the loading friction.
DepositionOutcome deposit(Simulation& sim, const LaboratoryPlan& plan, DepositionProgress& where,
                          const LaboratoryProgress& progress = {});

struct OedometerStep {
  double target = 0.0;  ///< sigma on the piston [Pa]
  bool equilibrium = false;
  long steps = 0;
  double force_residual = 0.0, torque_residual = 0.0, stress_residual = 0.0, kinetic_residual = 0.0;
  RunStatus status = RunStatus::Completed;
  std::string message;
  LaboratoryMeasures measures;
};

/// The residuals of the oedometer's equilibrium at the piston's stress
/// `target` (header): the largest net force on a grain over a^2 target, its
/// torque over a^3 target, the piston's force against target A, the kinetic
/// energy per grain over target a^3 (a = material.diameter); `worst`, when
/// given, is set to the grain with the largest force.
[[nodiscard]] EquilibriumResiduals oedometer_residuals(const Simulation& sim, double target,
                                                       Index* worst = nullptr);

/// Put the piston on the bed (the first call), then load it to `target`.
OedometerStep oedometer_step(Simulation& sim, const LaboratoryPlan& plan, double target,
                             const LaboratoryProgress& progress = {});

}  // namespace packwave
