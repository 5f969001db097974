// Numbering of grains along a space-filling curve (Morton / Z order), so that
// grains close in space are close in memory: the force pass and the neighbour
// search then find a grain's neighbours in cache (docs/performance.md).
#pragma once

#include <span>
#include <vector>

#include "core/types.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

/// The order of the grains along a Morton curve through bins of about
/// `bin_width` [m] (a grain diameter is a good choice): order[k] is the index,
/// in `reduced`, of the k-th grain along the curve; ties keep their order.
/// `reduced` are reduced coordinates, wrapped into [0, 1) or not.
[[nodiscard]] std::vector<Index> morton_order(const PeriodicCell& cell, std::span<const Vec3> reduced,
                                              double bin_width);

}  // namespace packwave
