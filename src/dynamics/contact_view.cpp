#include "dynamics/contact_view.hpp"

#include "dynamics/simulation.hpp"

namespace packwave {

std::vector<ContactView> touching_contacts(const PeriodicCell& cell, std::span<const Vec3> reduced,
                                           std::span<const double> radius, const HertzMindlinParams& law,
                                           std::span<const NeighborPair> pairs, const ContactTable* table) {
  std::vector<ContactView> out;
  const Mat3& h = cell.matrix();
  const double kt_ratio = law.tangential_ratio();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const NeighborPair& pr = pairs[p];
    const Vec3 r = h * (reduced[pr.j] + pr.shift.as_vec() - reduced[pr.i]);
    const double ri = radius[pr.i], rj = radius[pr.j];
    if (!touching(r, ri + rj)) continue;
    ContactView c;
    c.pair = static_cast<Index>(p);
    c.i = pr.i;
    c.j = pr.j;
    c.shift = pr.shift;
    c.branch = r;
    c.distance = r.norm();
    c.normal = r.normalized();
    c.overlap = ri + rj - c.distance;
    c.reduced_radius = ri * rj / (ri + rj);
    c.normal_elastic = law.normal_force(c.reduced_radius, c.overlap);
    c.normal_stiffness = law.normal_stiffness(c.reduced_radius, c.overlap);
    c.tangential_stiffness = kt_ratio * c.normal_stiffness;
    c.lever_i = ri;
    c.lever_j = rj;
    if (law.lever_arm == LeverArm::ContactPoint) {
      c.lever_i -= 0.5 * c.overlap;
      c.lever_j -= 0.5 * c.overlap;
    }
    if (table) {
      c.normal_force = p < table->normal_force.size() ? table->normal_force[p] : 0.0;
      c.tangential_force = table->history[p].tangential_force;
      c.sliding =
          law.friction > 0.0 && c.tangential_force.norm() >= law.friction * c.normal_elastic * (1.0 - 1e-9);
    }
    out.push_back(c);
  }
  return out;
}

std::vector<ContactView> touching_contacts(const Simulation& sim) {
  return touching_contacts(sim.cell(), sim.grains().reduced, sim.grains().radius, sim.law(),
                           sim.neighbors().pairs(), &sim.contacts());
}

double elastic_energy(const Simulation& sim) {
  double e = 0.0;
  for (const ContactView& c : touching_contacts(sim)) {
    if (!c.carries_force()) continue;
    e += sim.law().normal_energy(c.reduced_radius, c.overlap);
    if (c.tangential_stiffness > 0.0) e += c.tangential_force.squaredNorm() / (2.0 * c.tangential_stiffness);
  }
  for (const WallContactView& c : wall_contacts(sim)) {
    e += sim.wall_law_of(c.wall).normal_energy(c.reduced_radius, c.overlap);
    if (c.tangential_stiffness > 0.0) e += c.tangential_force.squaredNorm() / (2.0 * c.tangential_stiffness);
  }
  return e;
}

std::vector<WallContactView> wall_contacts(const Simulation& sim) {
  std::vector<WallContactView> out;
  const WallSet& set = sim.walls();
  const Grains& g = sim.grains();
  for (std::size_t w = 0; w < set.walls.size(); ++w) {
    const HertzMindlinParams law = sim.wall_law_of(w);
    const WallContacts& wc = set.contacts[w];
    for (Index k = 0; k < g.size(); ++k) {
      if (!wc.touching[k]) continue;
      const WallGap at = wall_gap(set.walls[w], sim.cell().matrix() * g.reduced[k], g.radius[k]);
      if (!at.touching || !(at.overlap > 0.0)) continue;
      WallContactView c;
      c.wall = w;
      c.grain = k;
      c.branch = at.branch;
      c.normal = at.branch.normalized();
      c.overlap = at.overlap;
      c.reduced_radius = at.reduced_radius;
      // The wall enters the pair law as a grain of radius 0 (walls.cpp).
      c.lever = contact_geometry(law, at.branch, g.radius[k], 0.0).lever_i;
      c.normal_elastic = law.normal_force(at.reduced_radius, at.overlap);
      c.normal_stiffness = law.normal_stiffness(at.reduced_radius, at.overlap);
      c.tangential_stiffness = law.tangential_ratio() * c.normal_stiffness;
      c.tangential_force = wc.history[k].tangential_force;
      c.sliding =
          law.friction > 0.0 && c.tangential_force.norm() >= law.friction * c.normal_elastic * (1.0 - 1e-9);
      out.push_back(c);
    }
  }
  return out;
}

std::vector<BridgeView> bridge_views(const Simulation& sim) {
  std::vector<BridgeView> out;
  const Bridges& set = sim.bridge_set();
  const auto pairs = sim.neighbors().pairs();
  const auto& radius = sim.grains().radius;
  for (Index b = 0; b < set.count(); ++b) {
    const Index p = set.pairs()[static_cast<size_t>(b)];
    const NeighborPair& pr = pairs[static_cast<size_t>(p)];
    BridgeView v;
    v.pair = p;
    v.i = pr.i;
    v.j = pr.j;
    v.shift = pr.shift;
    v.branch = sim.branch(pr);
    v.gap = v.branch.norm() - radius[pr.i] - radius[pr.j];
    v.force = bridge_force(set.law(), set.shape(b), v.gap);
    v.stiffness = bridge_stiffness(set.law(), set.shape(b), v.gap);
    out.push_back(v);
  }
  return out;
}

std::vector<WallBridgeView> wall_bridge_views(const Simulation& sim) {
  std::vector<WallBridgeView> out;
  const Bridges& set = sim.bridge_set();
  const WallSet& walls = sim.walls();
  const Grains& g = sim.grains();
  if (set.wall_count() == 0) return out;
  for (std::size_t w = 0; w < walls.walls.size(); ++w) {
    const std::vector<std::uint8_t>& bridged = walls.contacts[w].bridged;
    for (Index k = 0; k < g.size() && static_cast<size_t>(k) < bridged.size(); ++k) {
      if (!bridged[k]) continue;
      const Wall& wall = walls.walls[w];
      const WallSurfaceGap at = wall_surface_gap(wall, sim.cell().matrix() * g.reduced[k], g.radius[k]);
      const BridgeShape<double> shape = set.wall_shape(wall, k, g.radius[k]);
      WallBridgeView v;
      v.wall = w;
      v.grain = k;
      v.normal = at.toward;
      v.branch = (g.radius[k] + at.gap) * at.toward;
      v.gap = at.gap;
      v.force = bridge_force(set.law(), shape, at.gap);
      v.stiffness = bridge_stiffness(set.law(), shape, at.gap);
      out.push_back(v);
    }
  }
  return out;
}

}  // namespace packwave
