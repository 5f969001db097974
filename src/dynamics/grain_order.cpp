#include "dynamics/grain_order.hpp"

#include <cmath>
#include <vector>

#include "dynamics/replicate.hpp"
#include "geometry/space_filling.hpp"

namespace packwave {

GrainOrderSpread grain_order_spread(const Simulation& sim) {
  const Grains& g = sim.grains();
  const Index n = g.size();
  const auto pairs = sim.neighbors().pairs();
  GrainOrderSpread s;
  if (n == 0 || pairs.empty()) return s;
  double r_mean = 0.0;
  for (double r : g.radius) r_mean += r / double(n);
  const std::vector<Index> order = morton_order(sim.cell(), g.reduced, 2.0 * r_mean);
  std::vector<Index> rank(order.size());
  for (size_t k = 0; k < order.size(); ++k) rank[static_cast<size_t>(order[k])] = static_cast<Index>(k);
  double current = 0.0;
  double morton = 0.0;
  for (const NeighborPair& p : pairs) {
    current += std::abs(double(p.j) - double(p.i));
    morton += std::abs(double(rank[static_cast<size_t>(p.j)]) - double(rank[static_cast<size_t>(p.i)]));
  }
  s.current = current / double(pairs.size());
  s.morton = morton / double(pairs.size());
  s.scattered = s.current > kRenumberSpread * s.morton;
  return s;
}

bool renumber_if_scattered(Simulation& sim, Index min_grains, double spread) {
  if (sim.grains().size() < min_grains) return false;
  const GrainOrderSpread s = grain_order_spread(sim);
  if (!(s.current > spread * s.morton)) return false;
  sim = replicate(sim, {1, 1, 1}, sim.threads());
  return true;
}

}  // namespace packwave
