#include "dynamics/contact_table.hpp"

namespace packwave {

void ContactTable::carry(std::span<const Index> previous, std::size_t pairs) {
  std::vector<ContactHistory> fresh(pairs);
  std::vector<std::uint8_t> flags(pairs, 0);
  std::vector<double> normal(pairs, 0.0);
  std::vector<std::uint8_t> bridges(pairs, 0);
  for (std::size_t p = 0; p < pairs; ++p)
    if (!previous.empty() && previous[p] >= 0) {
      const auto q = static_cast<std::size_t>(previous[p]);
      fresh[p] = history[q];
      if (q < touching.size()) flags[p] = touching[q];
      if (q < normal_force.size()) normal[p] = normal_force[q];
      if (q < bridged.size()) bridges[p] = bridged[q];
    }
  history = std::move(fresh);
  touching = std::move(flags);
  normal_force = std::move(normal);
  bridged = std::move(bridges);
}

void ContactTable::refresh_derived(std::span<const NeighborPair> pairs, const Grains& grains) {
  constants.resize(pairs.size());
  image_code.resize(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const NeighborPair& pr = pairs[p];
    image_code[p] = packwave::image_code(pr.shift);
    constants[p] = {reduced_radius(grains.radius[pr.i], grains.radius[pr.j]),
                    reduced_mass(grains.mass[pr.i], grains.mass[pr.j]), grains.radius[pr.i],
                    grains.radius[pr.j]};
  }
}

void ContactTable::forget_all() {
  history.assign(history.size(), ContactHistory{});
  touching.assign(touching.size(), 0);
  normal_force.assign(normal_force.size(), 0.0);
  bridged.assign(bridged.size(), 0);
}

void ContactTable::mark_pairs_with_history() {
  touching.resize(history.size(), 0);
  normal_force.resize(history.size(), 0.0);
  bridged.resize(history.size(), 0);
  for (std::size_t p = 0; p < history.size(); ++p)
    if (history[p].tangential_stiffness != 0.0 || !history[p].tangential_force.isZero(0.0)) touching[p] = 1;
}

std::size_t ContactTable::memory_bytes() const {
  return history.capacity() * sizeof(ContactHistory) + normal_force.capacity() * sizeof(double) +
         touching.capacity() + bridged.capacity() + constants.capacity() * sizeof(PairConstants) +
         image_code.capacity();
}

}  // namespace packwave
