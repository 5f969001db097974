// The laboratory's pouring (protocols/laboratory.hpp, docs/laboratory.md,
// "Deposition"): the container's geometry in the cell, the bed's surface, and
// the batches of beads released in a slab just above it. Internal to the
// laboratory's protocol (laboratory.cpp), apart from its stepping.
#pragma once

#include <cstdint>
#include <vector>

#include "dynamics/simulation.hpp"
#include "protocols/laboratory_params.hpp"

namespace packwave::laboratory_pour {

/// Fraction of the release slab's volume a batch fills (laboratory.hpp).
inline constexpr double kBatchFill = 0.15;
/// Thickness of the release slab [a].
inline constexpr double kSlab = 2.0;

/// The mean of d^3 for d uniform in [d1, d2], (d2^4 - d1^4) / (4 (d2 - d1)).
[[nodiscard]] double mean_cube(double d1, double d2);

/// The container's geometry in the cell (make_container).
struct Geometry {
  bool cylinder = true;
  double lx = 0.0, ly = 0.0, lz = 0.0;  ///< the cell [m]
  double cx = 0.0, cy = 0.0, rc = 0.0;  ///< the cylinder's axis and radius [m]
  double floor = 0.0;                   ///< z of the floor at rest [m]
  double area = 0.0;                    ///< cross-section [m^2]
};
[[nodiscard]] Geometry geometry_of(const LaboratoryParams& p, const Material& m);
/// The same, its floor where the sample's floor wall stands.
[[nodiscard]] Geometry geometry_of(const Simulation& sim, const LaboratoryParams& p);

/// The top of the bed: the highest top of the grains that touch something, or
/// the floor. From the contact table's flags, which a saved state holds (the
/// force pass's counts are not saved: a resumed run must see what the
/// uninterrupted one saw).
[[nodiscard]] double bed_surface(const Simulation& sim, double floor);

/// The grains of the next batch (laboratory.hpp), as Cartesian positions.
struct Batch {
  std::vector<Vec3> x;
  std::vector<double> radius;
};
/// Beads first .. first + count of `diameters` at random places without
/// overlap in the slab above the bed of `sim` (none: an empty container),
/// drawn from (seed, batch); those that find no place wait for the next batch.
[[nodiscard]] Batch release_batch(const Simulation* sim, const Geometry& geo, const Material& m,
                                  const std::vector<double>& diameters, Index first, Index count,
                                  std::int64_t batch, std::uint64_t seed);
/// The batch as grains of the material, falling at `speed` [m/s].
[[nodiscard]] Grains grains_of(const Batch& b, const Material& m, const Geometry& geo, double speed);
/// The batch's capacity (laboratory.hpp).
[[nodiscard]] Index batch_capacity(const LaboratoryParams& p, const Material& m, const Geometry& geo);
/// sqrt(2 g h) of a fall from drop_height [m/s].
[[nodiscard]] double fall_speed(const LaboratoryParams& p, const Material& m);

}  // namespace packwave::laboratory_pour
