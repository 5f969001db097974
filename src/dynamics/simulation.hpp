// The simulation: owns the mutable state of a periodic packing (cell, grains,
// neighbour list, contact history) and advances it in time.
//
// One time step (velocity Verlet, kick-drift-kick; Allen & Tildesley 2017 s.3.2):
//   1. v~ += dt/2 F/m,  omega += dt/2 T/I                  (half kick)
//   2. L from the cell control and the last stress          (cell_control.hpp)
//   3. H <- (I + dt L) H                                    (cell update)
//   4. s <- s + dt H^-1 v~                                  (drift, reduced coordinates)
//   5. rebuild the Verlet list if the bound says so         (neighbor_list.hpp)
//   6. forces, torques and stress at the new positions, with the half-step
//      velocities (damping and tangential increments use them)
//   7. v~ += dt/2 F/m,  omega += dt/2 T/I                  (half kick)
// Newton's law acts on the fluctuating velocity v~ (MODEL.md section 3); the
// contact law sees the full relative velocity, affine part L r_ij included.
//
// The force pass is contact-centric: one loop over the pairs of the Verlet list
// (sorted by first grain, then second) evaluates the contact law once per pair
// and adds its force and torques to both grains at once (Newton's third law).
// Each grain therefore receives its contributions in ascending pair order, and
// the threaded pass keeps that order exactly, so the result is the same bits for
// any number of threads:
//   - thread t owns a contiguous range of grains (whole blocks of kGrainBlock
//     grains, balanced by pair count) and the pairs whose first grain it owns;
//   - a pair whose second grain belongs to a later thread (a "cross" pair, a few
//     per cent of the list with grains numbered along a space-filling curve) is
//     evaluated first, in phase A, by the thread that owns its first grain, and
//     its share for the second grain is kept;
//   - after one barrier, phase B: each thread starts its grains from the shares
//     of the cross pairs that reach them (all earlier in pair order than its own
//     pairs), then runs its own pairs in order, adding everything directly;
//   - the stress is summed per grain block, in pair order, and the blocks in
//     block order, whatever the thread count.
// Within a block the pairs are first screened (touching or not) and the
// touching ones compacted, so the contact law runs in a loop without the
// unpredictable branch of the screening.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"
#include "dynamics/cell_control.hpp"
#include "dynamics/grains.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

struct IntegrationParams {
  double time_step = 0.0;             ///< dt [s]
  double skin = 0.0;                  ///< Verlet skin [m]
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
};

/// dt = dt_factor sqrt(m_min / K_N(F_max)), F_max = force_factor <F>(P_max):
/// a fraction of the oscillation time of the stiffest contact expected up to
/// the pressure P_max [s]. See docs/model_choices.md.
[[nodiscard]] double stable_time_step(const Material& material, const HertzMindlinParams& law,
                                      double min_radius, double max_pressure, double dt_factor,
                                      double force_factor);

enum class RunStatus { Completed, Stopped, NumericalTrouble };

struct RunReport {
  RunStatus status = RunStatus::Completed;
  long steps = 0;            ///< steps advanced in this call
  std::string message;       ///< what went wrong, for NumericalTrouble
};

/// Called by Simulation::run every `interval` steps; return false to stop the run.
struct RunObserver {
  long interval = 1000;
  std::function<bool(const class Simulation&)> callback;
};

/// What the force pass keeps for each pair of the Verlet list (with the
/// contact history, enough to give back each pair's force: pair_contact()).
struct PairForces {
  std::vector<double> normal_force;    ///< F_N = max(0, F_N^e + F_N^v) of the last evaluation [N]
  std::vector<std::uint8_t> touching;  ///< 1 when h > 0 at the last evaluation
};

/// Force and torques of one pair at the last evaluation.
struct PairContact {
  Vec3 force_on_i = Vec3::Zero();  ///< f_i = -F_N n + F_T; f_j = -f_i [N]
  Vec3 torque_i = Vec3::Zero();    ///< [N m]
  Vec3 torque_j = Vec3::Zero();    ///< [N m]
};

class Simulation {
 public:
  Simulation(const Material& material, const HertzMindlinParams& law, const PeriodicCell& cell,
             Grains grains, const IntegrationParams& integration, const CellControl& control,
             int threads = 1);

  /// Advance by `steps` time steps.
  RunReport run(long steps, const RunObserver* observer = nullptr);

  /// Recompute forces, torques and stress at the current positions and velocities,
  /// updating the contact history by one step (this *is* step 6 above).
  void compute_forces();

  // --- changes of the procedure -------------------------------------------------
  /// Change mu. Existing tangential forces are reset to zero when `reset` is
  /// true (MODEL.md: switching friction on starts every contact at F_T = 0).
  void set_friction(double mu, bool reset_tangential);
  void set_control(const CellControl& control) {
    control_ = control;
    refresh_control_scales();
  }
  /// Replace the contact law (e.g. the elastic, frictionless mixing of procedure C).
  void set_law(const HertzMindlinParams& law) { law_ = law; }
  void set_time_step(double dt) { integration_.time_step = dt; }
  void set_free_grain_damping(double rate) { integration_.free_grain_damping = rate; }
  void set_global_damping(double rate) { integration_.global_damping = rate; }
  void set_threads(int threads) {
    threads_ = threads < 1 ? 1 : threads;
    list_.set_threads(threads_);
    partition_pairs();
  }
  /// Replace the cell matrix, moving grains affinely (reduced coordinates kept).
  void set_cell_matrix(const Mat3& h);
  /// Mutable grain access for procedures (velocities, positions); the list is
  /// rebuilt on the next step if positions change enough.
  Grains& mutable_grains() { return grains_; }
  /// Forget all contact history and rebuild the neighbour list now.
  void reset_contacts();

  // --- read access ------------------------------------------------------------
  [[nodiscard]] const Material& material() const { return material_; }
  [[nodiscard]] const HertzMindlinParams& law() const { return law_; }
  [[nodiscard]] const PeriodicCell& cell() const { return cell_; }
  [[nodiscard]] const Grains& grains() const { return grains_; }
  [[nodiscard]] const IntegrationParams& integration() const { return integration_; }
  [[nodiscard]] const CellControl& control() const { return control_; }
  [[nodiscard]] const NeighborList& neighbors() const { return list_; }
  [[nodiscard]] const std::vector<ContactHistory>& history() const { return history_; }
  [[nodiscard]] const PairForces& pair_forces() const { return pair_; }
  /// Force and torques of pair p of the list at the last evaluation, from its
  /// normal force, its tangential force (history) and the geometry; the same bits
  /// as the force pass used, as long as neither the grains nor the cell have
  /// changed since.
  [[nodiscard]] PairContact pair_contact(Index p) const;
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
  /// history, force-pass partition and scratch; capacities, not sizes): the
  /// engine's memory, without the transients of reading or writing files.
  [[nodiscard]] std::size_t memory_bytes() const;

  /// Branch vector r_ij of a pair of the list at the current positions [m].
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
    std::vector<ContactHistory> history;
    PairForces pair;
  };
  /// Rebuild a simulation exactly as it was saved (no force evaluation).
  static Simulation restore(const Material& material, const HertzMindlinParams& law,
                            const PeriodicCell& cell, Grains grains,
                            const IntegrationParams& integration, const CellControl& control,
                            Restore saved, int threads = 1);

 private:
  struct NoInit {};
  Simulation(NoInit, const Material& material, const HertzMindlinParams& law,
             const PeriodicCell& cell, Grains grains, const IntegrationParams& integration,
             const CellControl& control, int threads);
  void rebuild_neighbors();
  /// Thread ranges, cross pairs and their shares (see the header comment);
  /// recomputed after each rebuild and when the thread count changes.
  void partition_pairs();
  /// Phase A (cross pairs) or B (own pairs, then the kick when `kick`) of the
  /// force pass for thread t.
  void force_phase_a(int t);
  void force_phase_b(int t, bool kick);
  void force_pass(bool kick);
  void refresh_images();     // image_ from the current cell
  void refresh_positions();  // position_ = H s, serially (the threaded pass has its own loop)
  /// The strain-rate cap and the stiffness estimate of the cell law depend only
  /// on the control and the material: computed when the control changes, not
  /// at every step.
  void refresh_control_scales();
  void update_cell_rate();

  Material material_;
  HertzMindlinParams law_;
  PeriodicCell cell_;
  Grains grains_;
  IntegrationParams integration_;
  CellControl control_;
  int threads_ = 1;

  NeighborList list_;
  std::vector<ContactHistory> history_;  // parallel to list_.pairs()
  PairForces pair_;
  Mat3 velocity_gradient_ = Mat3::Zero();
  Mat3 stress_ = Mat3::Zero();
  long step_ = 0;
  double time_ = 0.0;
  std::vector<std::uint16_t> contact_count_;  // touching contacts per grain, last evaluation

  // Force-pass partition (partition_pairs) and scratch.
  struct CrossShare {
    Vec3 force_on_i, torque_i, torque_j, branch;
    std::uint8_t touching = 0;
  };
  struct Screened {  // a touching pair of a block, after the screening
    Index pair;
    Index cross;     // slot in cross_ when the pair is a cross pair, else -1
    Vec3 branch;
  };
  std::vector<Index> thread_grain_begin_;    // thread t owns [begin[t], begin[t+1])
  std::vector<Index> pair_begin_by_grain_;   // CSR of pairs by first grain
  std::vector<Index> cross_;                 // cross pairs, ascending
  std::vector<Index> cross_begin_;           // per thread (owner of i), into cross_
  std::vector<Index> incoming_;              // slots of cross_, grouped by owner of j, ascending
  std::vector<Index> incoming_begin_;        // per thread, into incoming_
  std::vector<CrossShare> cross_share_;      // per slot of cross_
  std::vector<std::array<double, 2>> pair_reduced_;  // R*, m* per pair
  std::vector<std::uint8_t> image_code_;     // per pair, into image_ (255: not in the table)
  std::array<Vec3, 125> image_;              // H n for n in [-2, 2]^3, this pass
  std::vector<Vec3> position_;               // x = H s, this pass
  bool positions_fresh_ = false;             // position_ set by the drift of run(), for its pass
  std::vector<std::vector<Screened>> screened_;  // per thread
  std::vector<Mat3> block_stress_;           // per grain block, contact + kinetic parts
  std::vector<double> inverse_mass_;         // 1/m, 1/I: refreshed by each run()
  std::vector<double> inverse_inertia_;
  double kick_factor_all_ = 1.0;             // damping factors of the closing half kick
  double kick_factor_free_ = 1.0;
  double control_rate_cap_ = 0.0;        // |L_aa| bound from I_max [1/s]
  double control_bulk_estimate_ = 0.0;   // B_est of the cell damping [Pa]
  double min_radius_ = 0.0;
  double total_mass_ = 0.0;
};

/// Forces and torques on every grain by the all-pairs reference path (the
/// oracle for the fast path): the same contact law, the current history of the
/// simulation for pairs it lists, no neighbour list. O(N^2), tests only.
struct ReferenceForces {
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  Mat3 stress;
};
/// By default the law advances the history by one step, as compute_forces()
/// does (the next force evaluation); with `advance_history = false` it is
/// evaluated with dt = 0, which gives the tangential forces the last pass left
/// (the forces of the current state, the damping taken with the current
/// velocities).
[[nodiscard]] ReferenceForces reference_forces(const Simulation& sim, bool advance_history = true);

}  // namespace packwave
