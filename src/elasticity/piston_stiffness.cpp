#include "elasticity/piston_stiffness.hpp"

#include <chrono>
#include <cmath>
#include <numeric>

#include "analysis/packing_stats.hpp"
#include "core/errors.hpp"
#include "dynamics/contact_view.hpp"
#include "elasticity/stiffness_system.hpp"

namespace packwave {

using namespace stiffness_system;

namespace {

using Mat9 = Eigen::Matrix<double, 9, 9>;

/// A wall contact's block on (u_g, theta_g, u_w) (header); `kt` its K_T.
Mat9 wall_block(const WallContactView& c, const Wall& wall, double kt, bool elastic, bool geometric) {
  const Vec3& n = c.normal;
  const Mat3 nn = n * n.transpose();
  Mat9 k = Mat9::Zero();
  if (elastic) {
    Eigen::Matrix<double, 3, 9> g = Eigen::Matrix<double, 3, 9>::Zero();
    g.block<3, 3>(0, 0) = -Mat3::Identity();
    g.block<3, 3>(0, 3) = c.lever * cross_matrix(n);
    g.block<3, 3>(0, 6) = Mat3::Identity();
    const Mat3 kc = c.normal_stiffness * nn + kt * (Mat3::Identity() - nn);
    k.noalias() += g.transpose() * kc * g;
  }
  if (geometric && wall.shape == WallShape::Cylinder) {
    const Vec3 across = Vec3::UnitZ().cross(n);
    const double rho = wall.radius - c.branch.norm();  // the centre's distance from the axis
    k.block<3, 3>(0, 0) += (c.normal_elastic / rho) * across * across.transpose();
  }
  return k;
}

/// The walls' contacts as the matrix takes them: K_T as the pairs' (options).
struct WallLink {
  WallContactView view;
  double kt = 0.0;
  bool piston = false;
};

/// The grains in the system: not rattlers (wall contacts counted), in a
/// cluster of pair contacts that touches the floor or the side wall.
void held_network(Index n, const std::vector<StiffnessContact>& pairs, const std::vector<WallLink>& walls,
                  const StiffnessOptions& options, Network& net) {
  net.count.assign(static_cast<size_t>(n), 0);
  std::vector<std::pair<Index, Index>> ij;
  for (const StiffnessContact& c : pairs) {
    ++net.count[c.i], ++net.count[c.j];
    ij.emplace_back(c.i, c.j);
  }
  for (const WallLink& w : walls) ++net.count[w.view.grain];
  const std::vector<char> rattler = recursive_rattlers(ij, net.count, options.tangential ? 2 : 4);
  // Clusters by union-find over the pairs between non-rattlers.
  std::vector<Index> root(static_cast<size_t>(n));
  std::iota(root.begin(), root.end(), Index{0});
  auto find = [&](Index g) {
    while (root[g] != g) g = root[g] = root[root[g]];
    return g;
  };
  for (const StiffnessContact& c : pairs)
    if (!rattler[c.i] && !rattler[c.j]) root[find(c.i)] = find(c.j);
  std::vector<char> held(static_cast<size_t>(n), 0);
  for (const WallLink& w : walls)
    if (!w.piston && !rattler[w.view.grain]) held[find(w.view.grain)] = 1;
  net.active.assign(static_cast<size_t>(n), 0);
  net.cluster.assign(static_cast<size_t>(n), -1);
  for (Index g = 0; g < n; ++g)
    if (!rattler[g] && held[find(g)]) {
      net.active[g] = 1;
      net.cluster[g] = find(g);
    }
  for (const StiffnessContact& c : pairs)
    if (net.active[c.i] && net.active[c.j]) net.contacts.push_back(c);
}

/// The affine stiffness (header) [N/m]: grain g moved by s_g e, s_g = (z_g -
/// z_floor) / H, the piston by e.
Mat3 affine_piston_stiffness(const Simulation& sim, const std::vector<StiffnessContact>& pairs,
                             const std::vector<WallLink>& walls, const PistonSample& sample, bool geometric) {
  Mat3 k = Mat3::Zero();
  const double h = sample.height;
  for (const StiffnessContact& c : pairs) {
    const double r = c.branch.norm();
    const Vec3 n = c.branch / r;
    const Mat3 nn = n * n.transpose();
    Mat3 kc = c.normal_stiffness * nn + c.tangential_stiffness * (Mat3::Identity() - nn);
    if (geometric) kc -= (c.normal_force / r) * (Mat3::Identity() - nn);
    const double ds = c.branch.z() / h;  // s_j - s_i
    k += ds * ds * kc;
  }
  const double floor = sim.walls().walls[sample.floor].position;
  for (const WallLink& w : walls) {
    const WallContactView& c = w.view;
    const Wall& wall = sim.walls().walls[c.wall];
    const double s = (sim.cell().matrix() * sim.grains().reduced[c.grain]).z() - floor;
    // u_g = s_g e, no spin, u_w = s_w e (s_w = 1 for the piston, 0 else).
    Eigen::Matrix<double, 9, 3> q = Eigen::Matrix<double, 9, 3>::Zero();
    q.block<3, 3>(0, 0) = (s / h) * Mat3::Identity();
    if (w.piston) q.block<3, 3>(6, 0) = Mat3::Identity();
    k += q.transpose() * wall_block(c, wall, w.kt, true, geometric) * q;
  }
  return 0.5 * (k + k.transpose());
}

PistonStiffness compute_once(const Simulation& sim, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PistonStiffness out;
  out.sample = piston_sample(sim);
  const Grains& grains = sim.grains();
  const Index n = grains.size();
  const std::vector<StiffnessContact> pairs = stiffness_contacts(sim, options);
  std::vector<WallLink> walls;
  for (const WallContactView& v : wall_contacts(sim)) {
    const double kt =
        options.tangential ? v.tangential_stiffness * (v.sliding ? options.sliding_tangential : 1.0) : 0.0;
    walls.push_back({v, kt, static_cast<int>(v.wall) == out.sample.piston});
  }
  // The liquid bridges to the walls, as the pairs' (stiffness_contacts,
  // docs/physics.md, section 15): a touching grain's pull lowers its
  // contact's pre-stress; a grain apart is held by a spring of its own, K_N =
  // dF/ds (negative), no K_T, pre-stress -F, its lever the radius.
  std::vector<std::vector<Index>> link_of(sim.walls().walls.size());
  for (size_t l = 0; l < walls.size(); ++l) {
    std::vector<Index>& at = link_of[walls[l].view.wall];
    at.resize(static_cast<size_t>(n), -1);
    at[static_cast<size_t>(walls[l].view.grain)] = static_cast<Index>(l);
  }
  for (const WallBridgeView& b : wall_bridge_views(sim)) {
    const std::vector<Index>& at = link_of[b.wall];
    if (!at.empty() && at[static_cast<size_t>(b.grain)] >= 0) {
      walls[static_cast<size_t>(at[static_cast<size_t>(b.grain)])].view.normal_elastic -= b.force;
      continue;
    }
    if (!(b.gap > 0.0) || b.force == 0.0) continue;  // touching without force, or past rupture
    WallContactView v;
    v.wall = b.wall;
    v.grain = b.grain;
    v.branch = b.branch;
    v.normal = b.normal;
    v.lever = grains.radius[b.grain];
    v.normal_stiffness = b.stiffness;
    v.normal_elastic = -b.force;
    walls.push_back({v, 0.0, static_cast<int>(b.wall) == out.sample.piston});
  }
  out.affine_stiffness = affine_piston_stiffness(sim, pairs, walls, out.sample, options.geometric);
  Network net;
  held_network(n, pairs, walls, options, net);
  std::erase_if(walls, [&](const WallLink& w) { return !net.active[w.view.grain]; });
  for (const WallLink& w : walls) out.piston_contacts += w.piston ? 1 : 0;
  out.wall_contacts = static_cast<Index>(walls.size());
  out.contacts = static_cast<Index>(net.contacts.size());
  if (out.piston_contacts == 0) {
    out.message =
        "the piston touches no grain that the floor or the side wall holds: no network between them";
    return out;
  }
  std::vector<Mat6> own(static_cast<size_t>(n), Mat6::Zero());
  for (const StiffnessContact& c : net.contacts) {
    const Mat18 k = contact_block(c, true, false);
    own[c.i] += k.block<6, 6>(0, 0);
    own[c.j] += k.block<6, 6>(6, 6);
  }
  for (const WallLink& w : walls)
    own[w.view.grain] +=
        wall_block(w.view, sim.walls().walls[w.view.wall], w.kt, true, false).block<6, 6>(0, 0);
  GrainBases bases = grain_bases(net, own, grains, options, out);
  number_unknowns(net, bases);
  out.grains = n - out.removed_grains;
  out.unknowns = bases.unknowns;
  ReducedSystem s(bases.unknowns, 3);
  for (const StiffnessContact& c : net.contacts) {
    const Mat18 k = contact_block(c, true, options.geometric);
    const Index g[2] = {c.i, c.j};
    for (int a = 0; a < 2; ++a)
      for (int e = 0; e < 2; ++e) s.add_grains(bases, g[a], g[e], k.block<6, 6>(6 * a, 6 * e));
  }
  for (const WallLink& w : walls) {
    const Mat9 k = wall_block(w.view, sim.walls().walls[w.view.wall], w.kt, true, options.geometric);
    s.add_grains(bases, w.view.grain, w.view.grain, k.block<6, 6>(0, 0));
    if (!w.piston) continue;
    s.add_coupling(bases, w.view.grain, k.block<6, 3>(0, 6));
    s.add_boundary(k.block<3, 3>(6, 6));
  }
  s.finish();
  Eigen::MatrixXd x;
  if (!condense(s, net, bases, options, start, out, x)) return out;
  const Mat3 kp = s.kbb() - s.kub().transpose() * x;
  out.stiffness = 0.5 * (kp + kp.transpose());
  const double scale = out.sample.height / out.sample.area;
  out.modulus = scale * out.stiffness(2, 2);
  out.shear_modulus = 0.5 * scale * (out.stiffness(0, 0) + out.stiffness(1, 1));
  out.modulus_affine = scale * out.affine_stiffness(2, 2);
  out.shear_modulus_affine = 0.5 * scale * (out.affine_stiffness(0, 0) + out.affine_stiffness(1, 1));
  const double rho = out.sample.density;
  out.v_p = out.modulus > 0.0 ? std::sqrt(out.modulus / rho) : 0.0;
  out.v_s = out.shear_modulus > 0.0 ? std::sqrt(out.shear_modulus / rho) : 0.0;
  out.status = out.regularized ? ModuliStatus::Shifted : ModuliStatus::Ok;
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

PistonSample piston_sample(const Simulation& s) {
  PistonSample out;
  out.piston = s.walls().find("piston");
  out.floor = s.walls().find("floor");
  if (out.piston < 0 || out.floor < 0)
    throw InputError(
        "no top piston and floor: not a laboratory sample (packwave laboratory); a periodic packing "
        "takes pulse.sample = \"periodic\"");
  const Wall& p = s.walls().walls[out.piston];
  const Wall& f = s.walls().walls[out.floor];
  if (p.shape != WallShape::Plane || f.shape != WallShape::Plane || p.facing > 0.0 || f.facing < 0.0 ||
      !(p.position > f.position) || !(p.area > 0.0))
    throw InputError(
        "the piston and floor are not planes above and under the grains with an area, as packwave "
        "laboratory makes them");
  out.height = p.position - f.position;
  out.area = p.area;
  const Grains& g = s.grains();
  const double mass = std::accumulate(g.mass.begin(), g.mass.end(), 0.0);
  out.density = mass / (out.area * out.height);
  return out;
}

PistonStiffness compute_piston_stiffness(const Simulation& sim, const StiffnessOptions& options) {
  return with_geometric_fallback<PistonStiffness>(
      [&](const StiffnessOptions& o) { return compute_once(sim, o); }, options);
}

}  // namespace packwave
