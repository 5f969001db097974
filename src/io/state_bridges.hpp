// The liquid bridges' section of a state file (version 6, io/state_file.hpp
// owns the layout): one flag per pair of the list, then per wall one per grain.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dynamics/walls.hpp"
#include "io/binary.hpp"

namespace packwave {

/// `bridged` (one flag per pair; missing ones written 0), then each wall's
/// WallContacts::bridged for `grains` grains.
void put_bridges(binary::Writer& w, const std::vector<std::uint8_t>& bridged, std::size_t pairs,
                 const WallSet& walls, std::size_t grains);
/// The same read back into `bridged` (resized to `pairs`) and the walls'
/// flags; InputError naming `source` for a flag that is neither 0 nor 1.
void get_bridges(binary::Reader& r, const std::string& source, std::vector<std::uint8_t>& bridged,
                 std::size_t pairs, WallSet& walls, std::size_t grains);

}  // namespace packwave
