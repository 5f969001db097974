#include "geometry/space_filling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

namespace packwave {

namespace {
/// Interleave the low 21 bits of x, y, z (Morton / Z-order code).
std::uint64_t morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint64_t v) {
    v &= 0x1fffffULL;
    v = (v | v << 32U) & 0x1f00000000ffffULL;
    v = (v | v << 16U) & 0x1f0000ff0000ffULL;
    v = (v | v << 8U) & 0x100f00f00f00f00fULL;
    v = (v | v << 4U) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2U) & 0x1249249249249249ULL;
    return v;
  };
  return spread(x) | spread(y) << 1U | spread(z) << 2U;
}
}  // namespace

std::vector<Index> morton_order(const PeriodicCell& cell, std::span<const Vec3> reduced, double bin_width) {
  std::array<double, 3> bins{};
  for (int a = 0; a < 3; ++a)
    bins[a] = std::clamp(std::floor(cell.perpendicular_width(a) / bin_width), 1.0, double(1 << 21));
  std::vector<std::pair<std::uint64_t, Index>> key(reduced.size());
  for (size_t k = 0; k < reduced.size(); ++k) {
    std::array<std::uint32_t, 3> b{};
    for (int a = 0; a < 3; ++a) {
      const double s = reduced[k][a] - std::floor(reduced[k][a]);  // wrapped into [0, 1)
      b[a] = static_cast<std::uint32_t>(std::min(bins[a] - 1.0, s * bins[a]));
    }
    key[k] = {morton(b[0], b[1], b[2]), static_cast<Index>(k)};
  }
  std::sort(key.begin(), key.end());
  std::vector<Index> order(reduced.size());
  for (size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

}  // namespace packwave
