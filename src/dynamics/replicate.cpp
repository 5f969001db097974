#include "dynamics/replicate.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "geometry/space_filling.hpp"

namespace packwave {

Simulation replicate(const Simulation& sim, const std::array<int, 3>& times, int threads) {
  for (int a = 0; a < 3; ++a)
    if (times[a] < 1 || times[a] > 1000)
      throw InputError("replicate: each repetition count must be in [1, 1000], got " +
                       std::to_string(times[a]));
  const Index n = sim.grains().size();
  const long tiles = long(times[0]) * times[1] * times[2];
  if (tiles > 1 && !sim.walls().walls.empty())
    throw InputError("replicate: the sample is in walls, not periodic: it cannot be repeated");
  if (tiles * n >= (1L << 31)) throw InputError("replicate: the copy would have 2^31 grains or more");
  const auto total = static_cast<Index>(tiles * n);
  const Grains& g = sim.grains();
  const NeighborList& list = sim.neighbors();  // read in place: no copy of the pairs
  const auto pairs = list.pairs();
  const auto s_ref_small = list.reference_positions();
  Mat3 scale = Mat3::Zero();
  for (int a = 0; a < 3; ++a) scale(a, a) = times[a];
  const Mat3 h = sim.cell().matrix() * scale;

  // Tile t = (a0 k1 + a1) k2 + a2; the copy of grain i in tile t is t n + i
  // before the renumbering.
  auto tile_of = [&](long t) {
    return std::array<int, 3>{int(t / (times[1] * times[2])), int(t / times[2] % times[1]),
                              int(t % times[2])};
  };
  auto reduced_copy = [&](const Vec3& s, const std::array<int, 3>& a) {
    return Vec3((s.x() + a[0]) / times[0], (s.y() + a[1]) / times[1], (s.z() + a[2]) / times[2]);
  };
  std::vector<Vec3> reduced(static_cast<size_t>(total));
  for (long t = 0; t < tiles; ++t)
    for (Index i = 0; i < n; ++i)
      reduced[static_cast<size_t>(t * n + i)] = reduced_copy(g.reduced[i], tile_of(t));
  double r_mean = 0.0;
  for (double r : g.radius) r_mean += r / double(n);
  const std::vector<Index> order = morton_order(PeriodicCell(h), reduced, 2.0 * r_mean);
  std::vector<Index> rank(order.size());  // new index of copy c
  for (size_t k = 0; k < order.size(); ++k) rank[static_cast<size_t>(order[k])] = static_cast<Index>(k);

  Grains out;
  auto resize = [&](auto&... v) { (v.resize(static_cast<size_t>(total)), ...); };
  resize(out.radius, out.mass, out.inertia, out.reduced, out.velocity, out.omega, out.force, out.torque);
  std::vector<Vec3> s_ref(static_cast<size_t>(total));
  for (size_t c = 0; c < order.size(); ++c) {
    const auto k = static_cast<size_t>(rank[c]);
    const auto i = static_cast<Index>(c % static_cast<size_t>(n));
    out.radius[k] = g.radius[i];
    out.mass[k] = g.mass[i];
    out.inertia[k] = g.inertia[i];
    out.reduced[k] = reduced[c];
    out.velocity[k] = g.velocity[i];
    out.omega[k] = g.omega[i];
    out.force[k] = g.force[i];
    out.torque[k] = g.torque[i];
    if (!s_ref_small.empty()) s_ref[k] = reduced_copy(s_ref_small[i], tile_of(long(c) / n));
  }

  // Pairs: copies in every tile, reversed where the numbering requires it,
  // then sorted as the list keeps them, (i, j, n), with their history.
  struct Copy {
    NeighborPair pair;
    ContactHistory history;
    double normal_force;
    std::uint8_t touching;
    std::uint8_t bridged;
  };
  const ContactTable& pf = sim.contacts();
  std::vector<Copy> copies;
  copies.reserve(static_cast<size_t>(tiles) * pairs.size());
  for (long t = 0; t < tiles; ++t) {
    const std::array<int, 3> a = tile_of(t);
    for (size_t p = 0; p < pairs.size(); ++p) {
      const NeighborPair& q = pairs[p];
      const int shift[3] = {q.shift.x, q.shift.y, q.shift.z};
      std::array<int, 3> b{};
      int m[3];
      for (int d = 0; d < 3; ++d) {
        const int c = a[d] + shift[d];
        m[d] = int(std::floor(double(c) / times[d]));
        b[d] = c - m[d] * times[d];
      }
      const long tb = (long(b[0]) * times[1] + b[1]) * times[2] + b[2];
      Copy cp;
      cp.pair.i = rank[static_cast<size_t>(t * n + q.i)];
      cp.pair.j = rank[static_cast<size_t>(tb * n + q.j)];
      cp.pair.shift = {static_cast<std::int8_t>(m[0]), static_cast<std::int8_t>(m[1]),
                       static_cast<std::int8_t>(m[2])};
      cp.history = pf.history[p];
      cp.normal_force = p < pf.normal_force.size() ? pf.normal_force[p] : 0.0;
      cp.touching = p < pf.touching.size() ? pf.touching[p] : 0;
      cp.bridged = p < pf.bridged.size() ? pf.bridged[p] : 0;
      if (cp.pair.i > cp.pair.j) {
        std::swap(cp.pair.i, cp.pair.j);
        cp.pair.shift = {static_cast<std::int8_t>(-m[0]), static_cast<std::int8_t>(-m[1]),
                         static_cast<std::int8_t>(-m[2])};
        cp.history.tangential_force = -cp.history.tangential_force;
      }
      copies.push_back(cp);
    }
  }
  std::sort(copies.begin(), copies.end(), [](const Copy& x, const Copy& y) { return x.pair < y.pair; });

  Simulation::Restore saved;
  saved.velocity_gradient = sim.velocity_gradient();
  saved.stress = sim.stress();
  saved.step = sim.step();
  saved.time = sim.time();
  if (s_ref_small.empty()) s_ref.clear();  // never built: the copy builds its own list
  saved.list.reduced_at_build = std::move(s_ref);
  saved.list.cell_at_build = list.cell_at_build() * scale;
  saved.list.skin = list.skin();
  saved.list.max_radius = list.max_radius();
  saved.list.builds = list.builds();
  saved.list.pairs.reserve(copies.size());
  saved.contacts.history.reserve(copies.size());
  for (const Copy& c : copies) {
    saved.list.pairs.push_back(c.pair);
    saved.contacts.history.push_back(c.history);
    saved.contacts.normal_force.push_back(c.normal_force);
    saved.contacts.touching.push_back(c.touching);
    saved.contacts.bridged.push_back(c.bridged);
  }
  saved.capillary = sim.capillary();
  Simulation copy = Simulation::restore(sim.material(), sim.law(), PeriodicCell(h), std::move(out),
                                        sim.integration(), sim.control(), std::move(saved), threads);
  if (sim.walls().active()) {
    // One tile (above): gravity, the walls, and each grain's contact and
    // bridge with each wall, under the grain's new index.
    WallSet walls = sim.walls();
    for (size_t w = 0; w < walls.contacts.size(); ++w) {
      const WallContacts& from = sim.walls().contacts[w];
      WallContacts& to = walls.contacts[w];
      for (size_t c = 0; c < order.size() && c < from.history.size(); ++c) {
        const auto k = static_cast<size_t>(rank[c]);
        to.history[k] = from.history[c];
        to.normal_force[k] = from.normal_force[c];
        to.touching[k] = from.touching[c];
        to.bridged[k] = from.bridged[c];
      }
    }
    copy.set_walls(std::move(walls));
  }
  return copy;
}

}  // namespace packwave
