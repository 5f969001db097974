// A dense frictional packing for throughput measurements, cheap to make at any
// size: a granular gas at Phi = 0.45 scaled affinely to Phi = 0.58 (so about
// 4-5 contacts per grain with overlaps up to a few percent of a diameter),
// mu = 0.3, zeta = 0.98, with random velocities, then 200 steps of dynamics so
// that tangential histories exist. Not an equilibrium state: the force pass
// and the neighbour list see the contact counts and the pair counts of a dense
// packing, which is what their cost depends on.
#pragma once

#include "dynamics/simulation.hpp"

namespace packwave::bench {

Simulation dense_packing(Index grains, int threads, std::uint64_t seed = 1);

}  // namespace packwave::bench
