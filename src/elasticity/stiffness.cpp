#include "elasticity/stiffness.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "analysis/packing_stats.hpp"
#include "dynamics/contact_view.hpp"
#include "elasticity/stiffness_system.hpp"

namespace packwave {

bool has_moduli(std::string_view status) {
  const auto s = parse_enum<ModuliStatus>(status);
  return s && has_moduli(*s);
}

using namespace stiffness_system;

std::vector<StiffnessContact> stiffness_contacts(const Simulation& sim, const StiffnessOptions& options) {
  std::vector<StiffnessContact> out;
  // A pair's contact in `out`, for its bridge below (-1: none).
  std::vector<Index> at(sim.neighbors().pairs().size(), -1);
  auto contact = [&](Index i, Index j, const Vec3& branch, const ImageShift& shift) {
    StiffnessContact c;
    c.i = i;
    c.j = j;
    c.branch = branch;
    c.shift = shift;
    return c;
  };
  for (const ContactView& v : touching_contacts(sim)) {
    if (!v.carries_force()) continue;
    StiffnessContact c = contact(v.i, v.j, v.branch, v.shift);
    c.normal_stiffness = v.normal_stiffness;
    c.tangential_stiffness =
        options.tangential ? v.tangential_stiffness * (v.sliding ? options.sliding_tangential : 1.0) : 0.0;
    c.normal_force = v.normal_elastic;
    c.lever_i = v.lever_i;
    c.lever_j = v.lever_j;
    at[static_cast<size_t>(v.pair)] = static_cast<Index>(out.size());
    out.push_back(c);
  }
  // The liquid bridges (docs/physics.md, section 15): in contact, a constant
  // pull that lowers the pre-stress of the geometric term; apart, a contact of
  // its own with K_N = dF/ds (negative: the pull weakens as the grains part),
  // no K_T, and the pull -F as its pre-stress.
  for (const BridgeView& b : bridge_views(sim)) {
    if (const Index k = at[static_cast<size_t>(b.pair)]; k >= 0) {
      out[static_cast<size_t>(k)].normal_force -= b.force;
      continue;
    }
    if (!(b.gap > 0.0) || b.force == 0.0) continue;  // touching without force, or past rupture
    StiffnessContact c = contact(b.i, b.j, b.branch, b.shift);
    c.normal_stiffness = b.stiffness;
    c.normal_force = -b.force;
    c.lever_i = sim.grains().radius[b.i];  // no K_T: the lever arms do not enter
    c.lever_j = sim.grains().radius[b.j];
    out.push_back(c);
  }
  return out;
}

SpMat assemble_stiffness(const Simulation& sim, const StiffnessOptions& options) {
  const Index n = sim.grains().size();
  const Index strain = 6 * n;
  std::vector<Eigen::Triplet<double>> t;
  for (const StiffnessContact& c : stiffness_contacts(sim, options)) {
    const Mat18 k = contact_block(c, true, options.geometric);
    const Index base[3] = {6 * c.i, 6 * c.j, strain};
    for (int a = 0; a < 18; ++a)
      for (int b = 0; b < 18; ++b)
        if (k(a, b) != 0.0) t.emplace_back(base[a / 6] + a % 6, base[b / 6] + b % 6, k(a, b));
  }
  SpMat m(6 * n + 6, 6 * n + 6);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

namespace {

/// The periodic network: per cluster, whether it wraps around the cell.
struct PeriodicNetwork : Network {
  std::vector<char> wraps;
};

/// The clusters of the contacts between active grains, each grain's in
/// `net.cluster`, and whether each cluster wraps around the periodic cell (a
/// loop of contacts with a non-zero net image shift), in `net.wraps`.
void find_clusters(Index n, const std::vector<StiffnessContact>& all, PeriodicNetwork& net) {
  const std::vector<char>& active = net.active;
  struct Edge {
    Index other;
    std::array<int, 3> shift;  // image of `other` seen from this grain
  };
  std::vector<std::vector<Edge>> edges(static_cast<size_t>(n));
  for (const auto& c : all)
    if (active[c.i] && active[c.j]) {
      const std::array<int, 3> s{c.shift.x, c.shift.y, c.shift.z};
      edges[c.i].push_back({c.j, s});
      edges[c.j].push_back({c.i, {-s[0], -s[1], -s[2]}});
    }
  std::vector<Index>& cluster = net.cluster;
  std::vector<char>& wraps = net.wraps;
  cluster.assign(static_cast<size_t>(n), -1);
  std::vector<std::array<int, 3>> image(static_cast<size_t>(n), {0, 0, 0});
  std::vector<Index> queue;
  for (Index root = 0; root < n; ++root) {
    if (!active[root] || cluster[root] >= 0) continue;
    const Index id = static_cast<Index>(wraps.size());
    wraps.push_back(0);
    cluster[root] = id;
    queue.assign(1, root);
    while (!queue.empty()) {
      const Index g = queue.back();
      queue.pop_back();
      for (const Edge& e : edges[g]) {
        const std::array<int, 3> at{image[g][0] + e.shift[0], image[g][1] + e.shift[1],
                                    image[g][2] + e.shift[2]};
        if (cluster[e.other] < 0) {
          cluster[e.other] = id;
          image[e.other] = at;
          queue.push_back(e.other);
        } else if (image[e.other] != at) {
          wraps[id] = 1;
        }
      }
    }
  }
}

/// Step 1: the rattlers out, by the recursive rule of the packing statistics
/// (`stats`, same criterion h > 0, with 4 contacts instead of 2 without K_T),
/// then the clusters that do not wrap: such a cluster carries no force in
/// equilibrium (virial of an isolated body) and adds only rigid-body null
/// modes (stiffness.hpp; docs/physics.md, section 7). False when no cluster
/// spans the cell.
bool spanning_network(Index n, const std::vector<StiffnessContact>& all, const PackingStats& stats,
                      PeriodicNetwork& net) {
  net.count.assign(static_cast<size_t>(n), 0);
  for (const auto& c : all) ++net.count[c.i], ++net.count[c.j];
  net.active.resize(static_cast<size_t>(n));
  for (Index g = 0; g < n; ++g) net.active[g] = !stats.rattler[g];
  find_clusters(n, all, net);
  for (Index g = 0; g < n; ++g)
    if (net.active[g] && !net.wraps[net.cluster[g]]) net.active[g] = 0;
  if (std::find(net.wraps.begin(), net.wraps.end(), 1) == net.wraps.end()) return false;
  for (const auto& c : all)
    if (net.active[c.i] && net.active[c.j]) net.contacts.push_back(c);
  return true;
}

/// Step 2: each active grain's own elastic block and the basis of its
/// non-floppy modes (stiffness_system.hpp), then one grain per spanning
/// cluster, held against translation by its own contacts, keeps only its
/// rotations (the global translations out: stiffness.hpp). Counts the removed
/// grains and floppy modes in `out`; false (`out` says why) when a spanning
/// cluster has no such grain.
bool periodic_bases(const PeriodicNetwork& net, const Grains& grains, const StiffnessOptions& options,
                    Moduli& out, GrainBases& b) {
  const Index n = grains.size();
  std::vector<Mat6> own(static_cast<size_t>(n), Mat6::Zero());
  for (const auto& c : net.contacts) {
    const Mat18 k = contact_block(c, true, false);
    own[c.i] += k.block<6, 6>(0, 0);
    own[c.j] += k.block<6, 6>(6, 6);
  }
  b = grain_bases(net, own, grains, options, out);
  const double tol = options.floppy_tolerance;
  std::vector<Index> pinned(net.wraps.size(), -1);
  for (Index g = 0; g < n; ++g)
    if (net.active[g] && pinned[net.cluster[g]] < 0 &&
        grain_basis(own[g], grains.radius[g], 0, 3, tol).cols() == 3)
      pinned[net.cluster[g]] = g;
  for (size_t k = 0; k < net.wraps.size(); ++k) {
    if (!net.wraps[k]) continue;
    const Index g = pinned[k];
    if (g < 0) {
      out.status = ModuliStatus::Singular;
      out.message =
          "a spanning cluster has no grain held against translation by its own contacts: it is a mechanism";
      return false;
    }
    out.floppy_modes -= 6 - b.basis[g].cols();
    b.basis[g] =
        options.tangential ? grain_basis(own[g], grains.radius[g], 3, 3, tol) : Eigen::MatrixXd::Zero(6, 0);
    out.floppy_modes += options.tangential ? 3 - b.basis[g].cols() : 3;
  }
  number_unknowns(net, b);
  return true;
}

/// Step 3: the contacts' blocks projected on the grains' bases, summed in
/// contact order (stiffness.hpp: the moduli are (1/V)(K_ee - K_eu K_uu^-1 K_ue)).
ReducedSystem reduced_system(const std::vector<StiffnessContact>& contacts, const GrainBases& b,
                             bool geometric) {
  ReducedSystem s(b.unknowns, 6);
  for (const auto& c : contacts) {
    const Mat18 k = contact_block(c, true, geometric);
    const Index g[2] = {c.i, c.j};
    for (int a = 0; a < 2; ++a) {
      s.add_coupling(b, g[a], k.block<6, 6>(6 * a, 12));
      for (int e = 0; e < 2; ++e) s.add_grains(b, g[a], g[e], k.block<6, 6>(6 * a, 6 * e));
    }
    s.add_boundary(k.block<6, 6>(12, 12));
  }
  s.finish();
  return s;
}

/// Step 5: the moduli and velocities of the relaxed stiffness `c`, their
/// affine bounds and the effective-medium estimate (docs/physics.md, sections
/// 7 and 8).
void set_moduli(const Mat6& c, const Simulation& sim, const PackingStats& stats, bool tangential,
                Moduli& out) {
  const Grains& grains = sim.grains();
  const Index n = grains.size();
  out.stiffness = 0.5 * (c + c.transpose());
  out.bulk = bulk_modulus_of(out.stiffness);
  out.shear = shear_modulus_of(out.stiffness);
  out.bulk_voigt = bulk_modulus_of(out.affine_stiffness);
  out.shear_voigt = shear_modulus_of(out.affine_stiffness);
  out.v_p = p_wave_velocity(out.bulk, out.shear, out.density);
  out.v_s = s_wave_velocity(out.shear, out.density);
  const double diameter =
      2.0 * std::accumulate(grains.radius.begin(), grains.radius.end(), 0.0) / static_cast<double>(n);
  const EffectiveMedium emt =
      effective_medium(sim.law(), diameter, stats.z, stats.phi, sim.pressure(), tangential);
  out.bulk_emt = emt.bulk;
  out.shear_emt = emt.shear;
}

Moduli compute_moduli_once(const Simulation& sim, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Moduli out;
  const Grains& grains = sim.grains();
  const Index n = grains.size();
  const double volume = sim.cell().volume();
  out.density = sim.solid_fraction() * sim.material().density;
  const std::vector<StiffnessContact> all = stiffness_contacts(sim, options);
  // The statistics' rattlers (step 1) and z and Phi (the effective medium).
  const int min_contacts = options.tangential ? 2 : 4;
  const PackingStats stats = packing_stats(sim, PackingStatsOptions{min_contacts});
  PeriodicNetwork net;
  if (!spanning_network(n, all, stats, net)) {
    out.message = "no contact network spans the cell: every cluster of grains is finite";
    return out;
  }
  out.contacts = static_cast<Index>(net.contacts.size());
  GrainBases bases;
  if (!periodic_bases(net, grains, options, out, bases)) return out;
  out.grains = n - out.removed_grains;
  out.unknowns = bases.unknowns;
  const ReducedSystem s = reduced_system(net.contacts, bases, options.geometric);
  out.affine_stiffness = s.kbb() / volume;
  Eigen::MatrixXd x;
  if (!condense(s, net, bases, options, start, out, x)) return out;
  // C = (1/V) (K_ee - K_eu K_uu^-1 K_ue) (stiffness.hpp).
  const Mat6 c = (s.kbb() - s.kub().transpose() * x) / volume;
  set_moduli(c, sim, stats, options.tangential, out);
  out.status = out.regularized ? ModuliStatus::Shifted : ModuliStatus::Ok;
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

Moduli compute_moduli(const Simulation& sim, const StiffnessOptions& options) {
  return with_geometric_fallback<Moduli>(
      [&](const StiffnessOptions& o) { return compute_moduli_once(sim, o); }, options);
}

}  // namespace packwave
