#include "dense_packing.hpp"

#include <cmath>

#include "core/rng.hpp"
#include "protocols/granular_gas.hpp"
#include "session/setup.hpp"

namespace packwave::bench {

Simulation dense_packing(Index grains, int threads, std::uint64_t seed) {
  Config cfg;
  GasParams gp;
  gp.grains = grains;
  gp.seed = seed;
  const GranularGas gas = make_granular_gas(cfg.material, gp);
  const double scale = std::cbrt(0.45 / 0.60);  // header: Phi 0.60 stays jammed
  Grains g = Grains::make(cfg.material, gas.radii, gas.reduced);
  for (Index k = 0; k < grains; ++k)
    for (int a = 0; a < 3; ++a) g.velocity[k][a] = 1e-3 * random_normal(seed, RngStream::Test, a, k);
  // Time step for the largest overlaps of this state (~1 MPa-like contacts).
  Simulation sim(cfg.material, cfg.contact_law(), PeriodicCell(gas.cell.matrix() * scale), std::move(g),
                 integration_for(cfg, 0.5 * cfg.material.diameter, 1e7), CellControl{}, threads);
  sim.run(200);
  return sim;
}

}  // namespace packwave::bench
