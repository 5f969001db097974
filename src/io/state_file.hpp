// packwave state files (.pwstate): the complete state of a simulation, so that
// a run resumed from a saved state continues bit for bit as if it had never
// stopped. This header owns the format.
//
// Layout (little-endian, as written by x86-64 and arm64):
//   "PKWSTATE"            8 bytes magic
//   u32 version           6 (versions 1 to 5 are still read)
//   u64 payload size
//   payload
//   u64 checksum          FNV-1a 64 of the payload
// Payload of version 4:
//   a keyed section: u64 count, then per entry the key (u32 length, bytes),
//     a kind (u8: 0 real f64, 1 integer i64, 2 text u32 + bytes, 3 reals u32
//     count + f64s) and the value. It holds every parameter of the simulation
//     by name ("material.*", "contact.*", "integration.*" in SI units,
//     "cell.*" the cell law, "drive.*" its drive), the step and time
//     ("state.*") and free metadata ("meta.*", e.g. the checkpoint record of
//     io/checkpoint.hpp). A reader takes each key it knows, with the default of
//     the struct when it is missing, and ignores others: a new parameter needs
//     no new version. Enums are text, by their names (core/names.hpp):
//     "contact.lever_arm" (e.g. "contact_point") and "drive.mode" (the modes
//     of x, y, z, e.g. "strain,strain,stress"); the first version-4 files held
//     them as an integer and three reals 0 or 1, which are still read.
//   the arrays: cell matrix, velocity gradient, stress; the grains (radius,
//     mass, inertia, reduced position, velocity, angular velocity, force,
//     torque); the Verlet list (pairs, reference positions, cell at build,
//     skin, largest radius, builds); per pair the contact history, the normal
//     force and the touching flag (dynamics/contact_table.hpp).
//   version 5 adds, last: gravity (3 f64), its start and ramp times; u64 the
//     number of walls, then per wall its name, shape and drive (texts), its
//     16 numbers (facing, position, base, axis x and y, radius, velocity,
//     area, target stress, mass, damping rate, largest speed, E_w, nu_w,
//     mu_w, zeta_w), its force (3 f64), and per grain its contact with the
//     wall: F_T (3 f64), K_T, F_N, touching (u8) (dynamics/walls.hpp).
//   version 6 adds, last: per pair u8 1 when it holds a liquid bridge, then
//     per wall and grain u8 1 when a bridge holds the grain to the wall
//     (dynamics/capillary.hpp; the liquid's parameters are the keyed
//     "capillary.*": liquid content, surface tension [N/m], contact angle
//     [rad], law; io/state_bridges.hpp); earlier files are dry.
// Versions 1-3 hold the parameters by position instead of the keyed section
// (version 3 added the cell's deviatoric damping ratio, equal to its damping
// ratio before; version 1 kept each pair's force and torques instead of its
// normal force and touching flag).
// A truncated or corrupted file is rejected with an InputError that names the
// file and the field; no partial state is ever returned.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "core/parameter.hpp"
#include "dynamics/simulation.hpp"
#include "io/state_validation.hpp"

namespace packwave {

inline constexpr const char* kStateExtension = ".pwstate";

/// Free metadata of a state ("meta.<key>" entries of the keyed section).
using StateMetadata = std::map<std::string, std::string>;

[[nodiscard]] std::string encode_state(const Simulation& sim, const StateMetadata& metadata = {});
/// `metadata`, when given, receives the file's metadata (empty for versions 1-3).
[[nodiscard]] Simulation decode_state(std::string_view bytes, const std::string& source, int threads = 1,
                                      const StateValidation& validation = {},
                                      StateMetadata* metadata = nullptr);

/// Atomic save (see atomic_file.hpp).
void save_state(const std::filesystem::path& path, const Simulation& sim, const StateMetadata& metadata = {});
[[nodiscard]] Simulation load_state(const std::filesystem::path& path, int threads = 1,
                                    const StateValidation& validation = {},
                                    StateMetadata* metadata = nullptr);

/// Checks shared by every reader: finite values, positive radii and masses,
/// no overlap beyond the bound (searched with a neighbour list). Throws
/// InputError naming `source`.
void validate_packing(const Simulation& sim, const std::string& source, const StateValidation& validation);

/// FNV-1a 64-bit hash.
[[nodiscard]] std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace packwave
