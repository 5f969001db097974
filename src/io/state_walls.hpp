// The walls' section of a state file (version 5, io/state_file.hpp owns the
// layout): gravity, the walls and each grain's contact with each wall.
#pragma once

#include <cstddef>

#include "dynamics/walls.hpp"
#include "io/binary.hpp"

namespace packwave {

void put_walls(binary::Writer& w, const WallSet& set);
/// InputError naming the reader's source for an unknown shape or drive, or a bad flag.
[[nodiscard]] WallSet get_walls(binary::Reader& r, std::size_t grains);

}  // namespace packwave
