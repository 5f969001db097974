// packwave state files (.pwstate): the complete state of a simulation, so that
// a run resumed from a saved state continues bit for bit as if it had never
// stopped.
//
// Layout (little-endian, as written by x86-64 and arm64):
//   "PKWSTATE"            8 bytes magic
//   u32 version           (currently 2; version 1 is still read)
//   u64 payload size
//   payload               material, contact law, integration and cell-control
//                         parameters, step and time, cell matrix, velocity
//                         gradient and stress, grains (radius, mass, inertia,
//                         reduced position, velocity, angular velocity, force,
//                         torque), the Verlet list with its reference positions,
//                         the contact history, and per pair the normal force
//                         and whether it touches (version 1: force and torques)
//   u64 checksum          FNV-1a 64 of the payload
// A truncated or corrupted file is rejected with an InputError that names the
// file and the field; no partial state is ever returned.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "dynamics/simulation.hpp"

namespace packwave {

inline constexpr const char* kStateExtension = ".pwstate";

/// Validation applied to every state read from a file.
struct StateValidation {
  double max_overlap = 0.25;  ///< largest overlap allowed, as a fraction of the smaller radius [-]
};

[[nodiscard]] std::string encode_state(const Simulation& sim);
[[nodiscard]] Simulation decode_state(std::string_view bytes, const std::string& source,
                                      int threads = 1, const StateValidation& validation = {});

/// Atomic save (see atomic_file.hpp).
void save_state(const std::filesystem::path& path, const Simulation& sim);
[[nodiscard]] Simulation load_state(const std::filesystem::path& path, int threads = 1,
                                    const StateValidation& validation = {});

/// Checks shared by every reader: finite values, positive radii and masses,
/// no overlap beyond the bound (searched with a neighbour list). Throws
/// InputError naming `source`.
void validate_packing(const Simulation& sim, const std::string& source,
                      const StateValidation& validation);

/// FNV-1a 64-bit hash.
[[nodiscard]] std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace packwave
