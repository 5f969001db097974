// The initial granular gas (docs/physics.md, section 5): N grains at random,
// non-overlapping positions at solid fraction Phi0 (default 0.45, a *choice*) in
// a cubic periodic cell, fixed by a seed.
//
// Random sequential addition jams near Phi = 0.38 in 3D, so Phi0 = 0.45 cannot
// be reached by it. Instead grains are placed uniformly at random (overlaps
// allowed) and the overlaps are then removed by a Jacobi relaxation: every
// overlapping pair is pushed apart by half its overlap (plus a margin) along
// its normal, repeatedly, until no pair overlaps. Far below jamming this
// converges in tens of sweeps; the result is a random non-overlapping state
// at exactly Phi0 (the cell is never rescaled). Radii: a/2 (1 + p (2u - 1)),
// u uniform in [0,1), p the polydispersity (0 for the paper's equal beads).
// Grains are numbered along a Morton curve (memory locality of neighbours).
#pragma once

#include <cstdint>
#include <vector>

#include "core/material.hpp"
#include "core/types.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

struct GasParams {
  Index grains = 1000;
  double solid_fraction = 0.45;  ///< Phi0 [-]
  double polydispersity = 0.0;   ///< relative half-width of the uniform radius spread [-]
  std::uint64_t seed = 1;
  int max_sweeps = 20000;
  /// Relative edge lengths of the rectangular cell (1, 1, 1: a cube); the
  /// volume is the one of the solid fraction whatever the shape. A long cell
  /// (1, 1, K) makes a sample for pulses at wavelengths near or below twice
  /// the edge of a cube, without the band gaps of copies (wave/pulse.hpp).
  Vec3 aspect = Vec3::Ones();
};

struct GranularGas {
  PeriodicCell cell;
  std::vector<double> radii;
  std::vector<Vec3> reduced;
  int sweeps = 0;  ///< relaxation sweeps that were needed
};

/// Throws InputError when the parameters are out of range or the overlaps
/// cannot be removed (Phi0 too close to jamming).
[[nodiscard]] GranularGas make_granular_gas(const Material& material, const GasParams& params);

}  // namespace packwave
