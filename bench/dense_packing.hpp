// A dense frictional packing for throughput measurements, cheap to make at any
// size: a granular gas at Phi = 0.45 scaled affinely to Phi = 0.60, mu = 0.3,
// zeta = 0.98, with random velocities, then 200 steps of dynamics so that
// tangential histories exist. Not an equilibrium state, but jammed: at fixed
// volume it relaxes to about 5 contacts per grain and stays there, what the
// force pass and the neighbour list of a packing under load see. (Scaled to
// Phi 0.58, below the frictional jamming of such a gas, it lost its contacts
// within the timed runs, about 1 per grain at their end: bench_throughput
// prints z; docs/performance.md, "The dense packing of the benchmarks".)
#pragma once

#include "dynamics/simulation.hpp"

namespace packwave::bench {

Simulation dense_packing(Index grains, int threads, std::uint64_t seed = 1);

}  // namespace packwave::bench
