// Walled test samples with closed-form linear dynamics and statics: a chain
// of equal spheres between a floor and a piston, and an FCC crystal between
// them with its (100) faces on the walls, periodic across. Both are in
// equilibrium to rounding without gravity, every contact at the Hertz overlap
// of its load.
#pragma once

#include "dynamics/simulation.hpp"

namespace packwave::test {

struct Chain {
  Simulation sim;
  double k_pair = 0.0, k_wall = 0.0, mass = 0.0, spacing = 0.0;
};

/// n spheres of `m` on the z axis of a box 4R wide (no lateral neighbour), a
/// floor under them and a piston over them under the force f, friction mu.
Chain chain(const Material& m, int n, double f, double mu);

struct FccColumn {
  Simulation sim;
  int layers = 0, per_layer = 0;
  double lattice = 0.0;   ///< cubic lattice constant a [m]; layers a / 2 apart
  double k_normal = 0.0;  ///< K_N of the grain pairs [N/m]
  double k_tangential = 0.0;
  double pair_force = 0.0;  ///< F_N of the grain pairs [N]
  double k_wall = 0.0;      ///< K_N of a wall contact [N/m]
  double mass = 0.0;        ///< of a grain [kg]
};

/// `layers` (100) layers of an FCC crystal of `m`, `cells` x `cells` cubic
/// cells across (2 cells^2 grains a layer; periodic across), the pairs at the
/// overlap h, a floor under the first layer and a piston over the last one at
/// the overlap that balances the 4 pairs of a layer's grain with the next
/// layer (F_w = 2 sqrt(2) F_N), friction mu, the piston loaded at its force.
FccColumn fcc_column(const Material& m, int layers, int cells, double overlap, double mu);

}  // namespace packwave::test
