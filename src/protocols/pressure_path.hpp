// Loading paths (docs/physics.md, sections 5 and 10): from an equilibrium state,
// loaded with mu = 0.3, through a list of steps, each to equilibrium:
//   - pressure paths (isotropic, oedometric): a list of pressures (by default
//     the half-decades 10 kPa ... 100 MPa), optionally back down the same
//     steps (a pressure cycle);
//   - the triaxial test: an isotropic consolidation at the lateral pressure P
//     (step 0), then the axial strain increased in steps to E at constant
//     lateral stress P.
//
// At each step the time step and the damping rates are set for the new
// pressure (their scales depend on P), and the cell is driven to it with the
// compression of compression.hpp.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "analysis/packing_stats.hpp"
#include "core/names.hpp"
#include "protocols/compression.hpp"
#include "protocols/protocol_params.hpp"

namespace packwave {

/// The half-decades 1e4, 3.16e4, ..., 1e8 Pa of the paper [Pa].
[[nodiscard]] std::vector<double> paper_pressures();

/// The drive of a step at `target` [Pa] along `axis` (0, 1, 2 for x, y, z);
/// for Triaxial, the lateral stresses at `target` and the axial length fixed.
[[nodiscard]] CellDrive loading_drive(Loading loading, int axis, double target);

/// The lengths |H e_a| of the cell's vectors [m].
[[nodiscard]] Vec3 cell_lengths(const PeriodicCell& cell);

struct PathPoint {
  int index = 0;           ///< position along the path, from 0
  double pressure = 0.0;   ///< target [Pa] (the lateral stress of a triaxial test)
  bool unloading = false;  ///< on the way down of a cycle
  /// Triaxial: the axial strain reached at the end of the step, counted from
  /// the consolidated state of step 0, compression positive [-]; 0 elsewhere.
  double axial_strain = 0.0;
};

/// The points of a path: `pressures` in the given order, then, with `cycle`,
/// the same ones back down (the top is not repeated).
[[nodiscard]] std::vector<PathPoint> path_points(const std::vector<double>& pressures, bool cycle);

/// The points of a triaxial test: step 0 the isotropic consolidation at the
/// lateral pressure P [Pa], then `steps` equal increments of axial strain up to
/// `axial_strain` (> 0, compression).
[[nodiscard]] std::vector<PathPoint> triaxial_points(double pressure, double axial_strain, int steps);

/// The points of a path of `loading`: triaxial_points(pressures[0], ...) for a
/// triaxial test, else path_points of `pressures` (empty: paper_pressures()).
[[nodiscard]] std::vector<PathPoint> loading_points(Loading loading, const std::vector<double>& pressures,
                                                    bool cycle, double axial_strain, int strain_steps);

/// Whether the cell's vectors are along the axes (its off-diagonal entries
/// zero to 1e-12 of its size): what the strain steps of a triaxial test need.
[[nodiscard]] bool rectangular(const PeriodicCell& cell);

struct PathResult {
  PathPoint point;
  CompressionOutcome outcome;
  PackingStats stats;
  double wall_seconds = 0.0;
};

/// Follow `points` from `first` on. `settings(P)` gives the step settings at P;
/// `done(sim, result)` is called after each step (to save it) and may return
/// false to stop. Returns false when a step failed to reach equilibrium (the
/// path stops there) or was stopped. `reference_lengths` are the cell lengths
/// the axial strains of a triaxial test are counted from: set here to the
/// lengths of the consolidated state when step 0 is done, before `done`, and
/// read when the path resumes after it.
bool follow_pressure_path(Simulation& sim, Loading loading, int axis, const std::vector<PathPoint>& points,
                          size_t first, Vec3& reference_lengths,
                          const std::function<StepSettings(double)>& settings,
                          const std::function<bool(const Simulation&, const PathResult&)>& done,
                          const CompressionProgress& progress = {});

}  // namespace packwave
