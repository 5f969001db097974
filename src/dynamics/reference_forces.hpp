// The all-pairs reference path (the oracle for the fast force pass): the same
// contact law, the current history of the simulation for the pairs it lists,
// no neighbour list. O(N^2), for tests only.
#pragma once

#include <vector>

#include "dynamics/simulation.hpp"

namespace packwave {

struct ReferenceForces {
  std::vector<Vec3> force;   ///< [N]
  std::vector<Vec3> torque;  ///< [N m]
  Mat3 stress;               ///< [Pa], positive in compression
};

/// By default the law advances the history by one step, as compute_forces()
/// does (the next force evaluation); with `advance_history = false` it is
/// evaluated with dt = 0, which gives the tangential forces the last pass left
/// (the forces of the current state, the damping taken with the current
/// velocities).
[[nodiscard]] ReferenceForces reference_forces(const Simulation& sim, bool advance_history = true);

}  // namespace packwave
