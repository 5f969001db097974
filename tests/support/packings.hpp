// Test packings: small, deterministic configurations with known geometry.
#pragma once

#include "dynamics/simulation.hpp"
#include "protocols/preparation.hpp"

namespace packwave::test {

/// Glass material of docs/physics.md, section 1 with diameter a.
Material glass(double diameter = 0.35e-3);

/// Contact law of the material with friction mu and damping ratio zeta.
HertzMindlinParams law_of(const Material& m, double mu, double zeta);

/// Face-centred cubic lattice of `cells`^3 cubic unit cells (4 grains each),
/// with nearest-neighbour distance a - h (overlap h), fixed cell.
Simulation fcc_lattice(const Material& m, const HertzMindlinParams& law, int cells, double overlap, double dt,
                       int threads = 1);

/// A packing prepared by `protocol` (the library's procedure, default
/// configuration) with `grains` grains and `seed`, asserted in equilibrium.
Simulation prepared_sample(Protocol protocol, Index grains, long seed);

/// A triclinic cell shape (sheared and stretched), for tests of the general-H paths.
Mat3 sheared_shape();

/// A dense random packing: a granular gas of N grains scaled affinely to
/// solid fraction phi (many overlaps), then given random velocities and spins
/// of scale v [m/s] and w [rad/s]; fixed cell matrix h_shape * edge.
Simulation dense_random(const Material& m, const HertzMindlinParams& law, Index n, double phi,
                        std::uint64_t seed, double v, double w, const Mat3& shape = Mat3::Identity(),
                        int threads = 1, double polydispersity = 0.2);

}  // namespace packwave::test
