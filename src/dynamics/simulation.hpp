// The simulation: owns the mutable state of a periodic packing (cell, grains,
// neighbour list, contact table) and advances it in time.
//
// One time step (velocity Verlet, kick-drift-kick; Allen & Tildesley 2017 s.3.2):
//   1. v~ += dt/2 F/m,  omega += dt/2 T/I                  (half kick)
//   2. L from the cell law and the last stress              (cell_control.hpp)
//   3. H <- (I + dt L) H                                    (cell update)
//   4. s <- s + dt H^-1 v~                                  (drift, reduced coordinates)
//   5. rebuild the Verlet list if the bound says so         (neighbor_list.hpp)
//   6. forces, torques and stress at the new positions, with the half-step
//      velocities (damping and tangential increments use them) (force_pass.hpp)
//   7. v~ += dt/2 F/m,  omega += dt/2 T/I                  (half kick, in the pass)
// Newton's law acts on the fluctuating velocity v~ (docs/physics.md, section 3);
// the contact law sees the full relative velocity, affine part L r_ij included.
//
// The jobs are in their own units: the force pass and its thread partition
// (force_pass.hpp), the cell law as a pure function (cell_control.hpp), the
// per-pair state (contact_table.hpp), the touching contacts as consumers see
// them (contact_view.hpp), the stable time step (time_step.hpp) and the slow
// all-pairs oracle (reference_forces.hpp). This class holds the state and runs
// the integrator.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"
#include "core/names.hpp"
#include "dynamics/capillary.hpp"
#include "dynamics/cell_control.hpp"
#include "dynamics/contact_table.hpp"
#include "dynamics/force_pass.hpp"
#include "dynamics/grains.hpp"
#include "dynamics/walls.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

struct IntegrationParams {
  double time_step = 0.0;               ///< dt [s]
  double skin = 0.0;                    ///< Verlet skin [m]
  double max_step_displacement = 0.05;  ///< blow-up guard: largest |v| dt / R_min allowed [-]
  /// Rate [1/s] of a viscous damping of the fluctuating velocity and the spin of
  /// grains that touch nothing (gas grains, rattlers): v~ <- v~ exp(-rate dt).
  /// It leaves every force-carrying contact, hence every static state, as it is;
  /// it removes the energy of rattlers, which otherwise keep the kinetic energy
  /// above the equilibrium bound for ever. 0 disables it. See docs/model_choices.md.
  double free_grain_damping = 0.0;
  /// Rate [1/s] of a viscous damping of the fluctuating velocity and spin of
  /// every grain (a numerical accelerator of the approach to rest; 0 disables).
  double global_damping = 0.0;
  /// A grain with fewer touching contacts (walls included) than this is free
  /// for the damping: 1, those that touch nothing. Under gravity a grain on
  /// one or two contacts cannot rest either (protocols/oedometer.cpp takes 3).
  std::int64_t free_contacts = 1;
  /// 1: free grains take the global damping too; 0: only free_grain_damping
  /// (under gravity, a viscous damping makes a grain that cannot rest creep
  /// at its terminal speed instead of falling into place).
  std::int64_t free_global = 1;
};

enum class RunStatus { Completed, Stopped, NumericalTrouble };
/// "status" of the run report (report/reports.hpp, run_report_json).
template <>
struct EnumNames<RunStatus> {
  static constexpr std::string_view what = "run status";
  static constexpr std::array table{std::pair{RunStatus::Completed, "completed"},
                                    std::pair{RunStatus::Stopped, "stopped"},
                                    std::pair{RunStatus::NumericalTrouble, "numerical_trouble"}};
};

struct RunReport {
  RunStatus status = RunStatus::Completed;
  long steps = 0;       ///< steps advanced in this call
  std::string message;  ///< what went wrong, for NumericalTrouble
};

/// Called by Simulation::run every `interval` steps; return false to stop the run.
struct RunObserver {
  long interval = 1000;
  std::function<bool(const class Simulation&)> callback;
};

/// The threads a run of N grains uses when none are asked for (`--threads
/// auto`, run.threads = 0): one per 2000 grains, at least 1, at most the
/// processors OpenMP offers: below that, two threads were no faster than one
/// on this project's 2-core machine (docs/performance.md, "Measurements
/// moved out of the source"). Any count gives the same bits.
[[nodiscard]] int auto_threads(Index grains);

class Simulation;
/// `--threads auto` measured at the start of a run: when auto_threads() offers
/// more than one thread, `steps` trial steps on copies of `sim` (the
/// simulation itself does not move) with one thread and with that count, twice
/// each, alternately; the larger count only if its faster trial is at least 5 %
/// faster than one thread's (on a noisy 2-core VM two threads at 4000 grains
/// went from 1.4x one thread to none over a few days). Any count gives the same
/// bits, so the choice changes the wall time only.
[[nodiscard]] int measured_auto_threads(const Simulation& sim, long steps = 300);

/// Grains whose motion is imposed (the source of a pulse, wave/pulse.hpp): no
/// force changes their velocity or spin; before each step their velocity is
/// set to `velocity(t, dt)`, the displacement over [t, t + dt] divided by dt
/// (so that their positions follow the imposed displacement exactly, and the
/// contact law sees the velocity of that displacement), and their spin to 0.
struct ImposedMotion {
  std::vector<Index> grains;
  std::function<Vec3(double t, double dt)> velocity;
};

/// Force and torques of one pair at the last evaluation.
struct PairContact {
  Vec3 force_on_i = Vec3::Zero();  ///< f_i = -F_N n + F_T; f_j = -f_i [N]
  Vec3 torque_i = Vec3::Zero();    ///< [N m]
  Vec3 torque_j = Vec3::Zero();    ///< [N m]
};

class Simulation {
 public:
  Simulation(const Material& material, const HertzMindlinParams& law, const PeriodicCell& cell, Grains grains,
             const IntegrationParams& integration, const CellControl& control, int threads = 1);

  /// Advance by `steps` time steps.
  RunReport run(long steps, const RunObserver* observer = nullptr);

  /// Recompute forces, torques and stress at the current positions and velocities,
  /// updating the contact history by one step (this *is* step 6 above).
  void compute_forces();
  /// The same after a procedure moved the grains (mutable_grains().reduced) or
  /// the cell (set_cell_matrix) outside a time step, as a minimiser does: the
  /// neighbour list is rebuilt first when its bound says so.
  void evaluate_forces();
  /// Stop every motion: fluctuating velocities, spins and the cell's rate
  /// (the next force evaluation then sees no damping force).
  void come_to_rest();

  // --- changes of the procedure -------------------------------------------------
  /// Change mu. Existing tangential forces are reset to zero when `reset` is
  /// true (docs/physics.md: switching friction on starts every contact at F_T = 0).
  void set_friction(double mu, bool reset_tangential);
  void set_control(const CellControl& control) {
    control_ = control;
    scales_ = cell_law_scales(control_, material_);
  }
  void set_drive(const CellDrive& drive) { set_control({drive, control_.law}); }
  void set_cell_law(const CellLaw& law) { set_control({control_.drive, law}); }
  /// Replace the contact law (e.g. the elastic, frictionless mixing of procedure C).
  void set_law(const HertzMindlinParams& law) { law_ = law; }
  void set_time_step(double dt) { integration_.time_step = dt; }
  void set_free_grain_damping(double rate) { integration_.free_grain_damping = rate; }
  void set_global_damping(double rate) { integration_.global_damping = rate; }
  /// Step 2 of the tangential law (contact/hertz_mindlin.hpp), a diagnostic switch.
  void set_tangential_unloading(TangentialUnloading u) { law_.tangential_unloading = u; }
  /// Which grains are free for the damping, and whether they take the global
  /// damping too (IntegrationParams::free_contacts, free_global).
  void set_free_grains(std::int64_t below_contacts, bool global_damping) {
    integration_.free_contacts = below_contacts;
    integration_.free_global = global_damping ? 1 : 0;
  }
  /// Impose the motion of some grains (see ImposedMotion); an empty list frees them.
  void set_imposed_motion(ImposedMotion motion);
  /// A damping rate [1/s] of the velocity and spin of each grain, on top of the
  /// others (an absorbing layer, wave/pulse.hpp); empty: none. It has one entry
  /// per grain and follows the grains' numbering.
  void set_grain_damping(std::vector<double> rates);
  /// OpenMP threads of the steps; 0 (or less): auto_threads(N).
  void set_threads(int threads);
  /// Replace the cell matrix, moving grains affinely (reduced coordinates kept).
  void set_cell_matrix(const Mat3& h) { cell_.set_matrix(h); }
  /// Mutable grain access for procedures (velocities, positions); the list is
  /// rebuilt on the next step if positions change enough.
  Grains& mutable_grains() { return grains_; }
  /// Forget all contact history and rebuild the neighbour list now.
  void reset_contacts();
  /// Gravity and rigid walls (dynamics/walls.hpp); their contacts get one
  /// entry per grain. A simulation with walls keeps its cell fixed (the
  /// periodic directions are those the walls leave open).
  void set_walls(WallSet walls);
  /// The walls to change between runs (drive, target, friction, the imposed
  /// offset); their number and shapes stay.
  WallSet& mutable_walls() { return walls_; }
  /// Wet the grains (or dry them: liquid_content 0): liquid bridges
  /// (dynamics/capillary.hpp) form at once on every pair that touched at the
  /// last pass, and later on every pair that comes to touch; the list is
  /// rebuilt with a skin that reaches the largest bridge's rupture distance.
  /// Throws InputError, changing nothing, for a liquid capillary_error refuses.
  void set_capillary(const CapillaryParams& capillary);
  /// Append grains (deposition: protocols/laboratory.hpp); they touch nothing
  /// yet; the list is rebuilt before the next pass.
  void add_grains(const Grains& more);

  // --- read access ------------------------------------------------------------
  [[nodiscard]] const Material& material() const { return material_; }
  [[nodiscard]] const HertzMindlinParams& law() const { return law_; }
  [[nodiscard]] const PeriodicCell& cell() const { return cell_; }
  [[nodiscard]] const Grains& grains() const { return grains_; }
  [[nodiscard]] const IntegrationParams& integration() const { return integration_; }
  [[nodiscard]] const CellControl& control() const { return control_; }
  [[nodiscard]] const NeighborList& neighbors() const { return list_; }
  /// The per-pair state, parallel to neighbors().pairs().
  [[nodiscard]] const ContactTable& contacts() const { return table_; }
  /// Force and torques of pair p of the list at the last evaluation, from its
  /// normal force, its tangential force (history) and the geometry; the same bits
  /// as the force pass used, as long as neither the grains nor the cell have
  /// changed since.
  [[nodiscard]] PairContact pair_contact(Index p) const;
  [[nodiscard]] const WallSet& walls() const { return walls_; }
  [[nodiscard]] const CapillaryParams& capillary() const { return capillary_; }
  /// The liquid bridges at the grains' positions now (none when dry).
  [[nodiscard]] BridgeSummary bridges() const {
    const auto pairs = list_.pairs();
    return bridges_.summary(cell_.volume(), [&](Index p) { return branch(pairs[static_cast<size_t>(p)]); });
  }
  /// Which pairs hold a bridge, with their volumes and laws (contact_view.hpp, bridge_views).
  [[nodiscard]] const Bridges& bridge_set() const { return bridges_; }
  /// The pair law of grains against wall w as the force pass uses it
  /// (wall_law(), softened as the pair law is).
  [[nodiscard]] HertzMindlinParams wall_law_of(std::size_t w) const;
  [[nodiscard]] const Mat3& velocity_gradient() const { return velocity_gradient_; }
  [[nodiscard]] long step() const { return step_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] int threads() const { return threads_; }
  /// Stress tensor of the last force evaluation, positive in compression [Pa]:
  /// sigma = (1/V) [ sum_c f_j (x) r_ij + sum_i m_i v~_i (x) v~_i ].
  [[nodiscard]] const Mat3& stress() const { return stress_; }
  [[nodiscard]] double pressure() const { return stress_.trace() / 3.0; }
  /// Solid fraction Phi = sum of grain volumes / V.
  [[nodiscard]] double solid_fraction() const;
  [[nodiscard]] double kinetic_energy() const;  ///< translational + rotational [J]
  /// Bytes held by the simulation's arrays (grains, neighbour list, contact
  /// table, force-pass partition and scratch; capacities, not sizes): the
  /// engine's memory, without the transients of reading or writing files.
  [[nodiscard]] std::size_t memory_bytes() const;

  /// Branch vector r_ij = H (s_j + n - s_i) of a pair of the list at the
  /// current positions [m]: the geometry every consumer of the contacts uses
  /// (contact_view.hpp).
  [[nodiscard]] Vec3 branch(const NeighborPair& p) const {
    return cell_.matrix() * (grains_.reduced[p.j] + p.shift.as_vec() - grains_.reduced[p.i]);
  }

  // --- state restore (io/state_file) -------------------------------------------
  struct Restore {
    Mat3 velocity_gradient;
    Mat3 stress;
    long step;
    double time;
    NeighborList::Snapshot list;
    ContactTable contacts;      ///< history, normal_force, touching (derived arrays recomputed)
    WallSet walls;              ///< gravity, walls and their contacts (empty: none)
    CapillaryParams capillary;  ///< the liquid (contacts.bridged: which pairs hold a bridge)
  };
  /// Rebuild a simulation exactly as it was saved (no force evaluation).
  static Simulation restore(const Material& material, const HertzMindlinParams& law, const PeriodicCell& cell,
                            Grains grains, const IntegrationParams& integration, const CellControl& control,
                            Restore saved, int threads = 1);

 private:
  struct NoInit {};
  Simulation(NoInit, const Material& material, const HertzMindlinParams& law, const PeriodicCell& cell,
             Grains grains, const IntegrationParams& integration, const CellControl& control, int threads);
  void rebuild_neighbors();
  /// The pass with `kick`; `at_rest`: ForcePassInput::at_rest (evaluate_forces).
  void force_pass(bool kick, bool at_rest = false);
  [[nodiscard]] ForcePassInput pass_input(bool kick);
  /// The walls' forces of the last pass, summed over the blocks in block order.
  void collect_wall_forces();
  /// After every pass: the walls' forces, the bridges' stress added to the
  /// pass's, the bridges that form and break.
  void finish_pass();
  /// The Verlet skin of the list: the configured one, or the largest bridge's
  /// rupture distance when that is longer (dynamics/capillary.hpp).
  [[nodiscard]] double list_skin() const;
  /// The bridges' lists after their flags or the pairs changed.
  void refresh_bridges();

  Material material_;
  HertzMindlinParams law_;
  PeriodicCell cell_;
  Grains grains_;
  IntegrationParams integration_;
  CellControl control_;
  CellLawScales scales_;
  int threads_ = 1;

  NeighborList list_;
  ContactTable table_;
  ForcePass pass_;
  Mat3 velocity_gradient_ = Mat3::Zero();
  Mat3 stress_ = Mat3::Zero();
  long step_ = 0;
  double time_ = 0.0;
  std::vector<double> inverse_mass_;  // 1/m, 1/I: refreshed by each run()
  std::vector<double> inverse_inertia_;
  ImposedMotion imposed_;
  std::vector<double> grain_damping_;      // rates [1/s], empty or one per grain
  std::vector<double> grain_kick_factor_;  // exp(-rate dt), refreshed by each run()
  double kick_factor_all_ = 1.0;           // damping factors of the closing half kick
  double kick_factor_free_ = 1.0;
  double min_radius_ = 0.0;
  double total_mass_ = 0.0;
  WallSet walls_;
  std::vector<HertzMindlinParams> wall_laws_;  // one per wall, at each pass
  std::vector<Vec3> wall_block_force_;         // per grain block and wall, the last pass
  CapillaryParams capillary_;
  Bridges bridges_;
};

}  // namespace packwave
