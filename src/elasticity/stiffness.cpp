#include "elasticity/stiffness.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>

#include <omp.h>

#include <fmt/format.h>

#include "analysis/packing_stats.hpp"
#include "dynamics/contact_view.hpp"

namespace packwave {

namespace {

using Mat3x18 = Eigen::Matrix<double, 3, 18>;
using Mat18 = Eigen::Matrix<double, 18, 18>;
using SpMat = Eigen::SparseMatrix<double>;

/// [n]x: the matrix of theta -> n x theta.
Mat3 cross_matrix(const Vec3& n) {
  Mat3 m;
  m << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return m;
}

/// d(E(e) r)/de, Voigt order xx, yy, zz, yz, xz, xy with engineering shears.
Eigen::Matrix<double, 3, 6> strain_map(const Vec3& r) {
  Eigen::Matrix<double, 3, 6> b = Eigen::Matrix<double, 3, 6>::Zero();
  b(0, 0) = r.x();
  b(1, 1) = r.y();
  b(2, 2) = r.z();
  b(1, 3) = 0.5 * r.z();  // yz
  b(2, 3) = 0.5 * r.y();
  b(0, 4) = 0.5 * r.z();  // xz
  b(2, 4) = 0.5 * r.x();
  b(0, 5) = 0.5 * r.y();  // xy
  b(1, 5) = 0.5 * r.x();
  return b;
}

/// The contact's 18 x 18 block on (u_i, theta_i, u_j, theta_j, e). `elastic`
/// and `geometric` select the two parts (the floppy-mode analysis uses the
/// elastic part alone).
Mat18 contact_block(const StiffnessContact& c, bool elastic, bool geometric) {
  const double r = c.branch.norm();
  const Vec3 n = c.branch / r;
  const Mat3 nn = n * n.transpose();
  const Mat3 perp = Mat3::Identity() - nn;
  Mat3x18 g = Mat3x18::Zero();  // delta_c = g q (header)
  g.block<3, 3>(0, 0) = -Mat3::Identity();
  g.block<3, 3>(0, 6) = Mat3::Identity();
  g.block<3, 6>(0, 12) = strain_map(c.branch);
  Mat18 k = Mat18::Zero();
  if (geometric && c.normal_force > 0.0) {
    // dr has no rotation part: the centres do not move when the grains spin.
    k.noalias() -= g.transpose() * ((c.normal_force / r) * perp) * g;
  }
  if (elastic) {
    const Mat3 x = cross_matrix(n);
    g.block<3, 3>(0, 3) = c.lever_i * x;
    g.block<3, 3>(0, 9) = c.lever_j * x;
    const Mat3 kc = c.normal_stiffness * nn + c.tangential_stiffness * perp;
    k.noalias() += g.transpose() * kc * g;
  }
  return k;
}

/// The factorisation, with access to the column where it failed.
class Cholesky : public Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> {
 public:
  /// Unknown (in the matrix's own numbering) at which the factorisation
  /// failed, or -1.
  [[nodiscard]] Index failed_unknown() const {
    if (!m_cholmodFactor || m_cholmodFactor->minor >= m_cholmodFactor->n) return -1;
    const auto* perm = static_cast<const int*>(m_cholmodFactor->Perm);
    const auto k = static_cast<Index>(m_cholmodFactor->minor);
    return perm ? static_cast<Index>(perm[k]) : k;
  }
};

}  // namespace

std::vector<StiffnessContact> stiffness_contacts(const Simulation& sim, const StiffnessOptions& options) {
  std::vector<StiffnessContact> out;
  for (const ContactView& v : touching_contacts(sim)) {
    if (!v.carries_force()) continue;
    StiffnessContact c;
    c.i = v.i;
    c.j = v.j;
    c.branch = v.branch;
    c.shift = v.shift;
    c.normal_stiffness = v.normal_stiffness;
    c.tangential_stiffness =
        options.tangential ? v.tangential_stiffness * (v.sliding ? options.sliding_tangential : 1.0) : 0.0;
    c.normal_force = v.normal_elastic;
    c.lever_i = v.lever_i;
    c.lever_j = v.lever_j;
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

/// The grains and contacts that carry the network's stiffness (step 1 of
/// compute_moduli_once).
struct Network {
  std::vector<int> count;                  // contacts per grain, all of them, for messages
  std::vector<char> active;                // per grain: a non-rattler of a spanning cluster
  std::vector<Index> cluster;              // per grain: its cluster, -1 for a rattler
  std::vector<char> wraps;                 // per cluster: whether it wraps around the cell
  std::vector<StiffnessContact> contacts;  // between active grains
};

/// The clusters of the contacts between active grains, each grain's in
/// `net.cluster`, and whether each cluster wraps around the periodic cell (a
/// loop of contacts with a non-zero net image shift), in `net.wraps`.
void find_clusters(Index n, const std::vector<StiffnessContact>& all, Network& net) {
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
                      Network& net) {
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

/// A basis of the modes of a grain's own block `own` (in scaled unknowns (u,
/// R theta), R = `radius`) in the sub-block [first, first + count_dofs): the
/// eigenvectors with a non-negligible eigenvalue, mapped back to physical
/// unknowns (6 x r); the others are its floppy modes (stiffness.hpp).
Eigen::MatrixXd grain_basis(const Mat6& own, double radius, int first, int count_dofs, double tolerance) {
  Vec6 scale = Vec6::Ones();
  scale.tail<3>().setConstant(1.0 / radius);
  const Mat6 scaled = scale.asDiagonal() * own * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled.block(first, first, count_dofs, count_dofs));
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double top = lambda.cwiseAbs().maxCoeff();
  std::vector<int> keep;
  for (int k = 0; k < count_dofs; ++k)
    if (lambda(k) > tolerance * top) keep.push_back(k);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(6, static_cast<Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k)
    q.block(first, static_cast<Index>(k), count_dofs, 1) = eig.eigenvectors().col(keep[k]);
  return Eigen::MatrixXd(scale.asDiagonal() * q);
}

/// The reduced unknowns of the active grains (step 2).
struct GrainBases {
  std::vector<Eigen::MatrixXd> basis;  // per grain: 6 x r_g, physical unknowns
  std::vector<Index> offset;           // per grain: its first reduced unknown, -1 if not active
  Index unknowns = 0;
};

/// Step 2: each active grain's own elastic block and the basis of its
/// non-floppy modes, then one grain per spanning cluster, held against
/// translation by its own contacts, keeps only its rotations (the global
/// translations out: stiffness.hpp). Counts the removed grains and floppy
/// modes in `out`; false (`out` says why) when a spanning cluster has no such
/// grain.
bool grain_bases(const Network& net, const Grains& grains, const StiffnessOptions& options, Moduli& out,
                 GrainBases& b) {
  const Index n = grains.size();
  const std::vector<char>& active = net.active;
  std::vector<Mat6> own(static_cast<size_t>(n), Mat6::Zero());
  for (const auto& c : net.contacts) {
    const Mat18 k = contact_block(c, true, false);
    own[c.i] += k.block<6, 6>(0, 0);
    own[c.j] += k.block<6, 6>(6, 6);
  }
  const int per_grain = options.tangential ? 6 : 3;
  const double tol = options.floppy_tolerance;
  std::vector<Eigen::MatrixXd>& basis = b.basis;
  basis.resize(static_cast<size_t>(n));
  std::vector<Index> pinned(net.wraps.size(), -1);
  for (Index g = 0; g < n; ++g) {
    if (!active[g]) {
      ++out.removed_grains;
      continue;
    }
    basis[g] = grain_basis(own[g], grains.radius[g], 0, per_grain, tol);
    out.floppy_modes += 6 - basis[g].cols();
    if (pinned[net.cluster[g]] < 0 && grain_basis(own[g], grains.radius[g], 0, 3, tol).cols() == 3)
      pinned[net.cluster[g]] = g;
  }
  for (size_t k = 0; k < net.wraps.size(); ++k) {
    if (!net.wraps[k]) continue;
    const Index g = pinned[k];
    if (g < 0) {
      out.status = ModuliStatus::Singular;
      out.message =
          "a spanning cluster has no grain held against translation by its own contacts: it is a mechanism";
      return false;
    }
    out.floppy_modes -= 6 - basis[g].cols();
    basis[g] =
        options.tangential ? grain_basis(own[g], grains.radius[g], 3, 3, tol) : Eigen::MatrixXd::Zero(6, 0);
    out.floppy_modes += options.tangential ? 3 - basis[g].cols() : 3;
  }
  b.offset.assign(static_cast<size_t>(n), -1);
  Index m = 0;
  for (Index g = 0; g < n; ++g)
    if (active[g]) {
      b.offset[g] = m;
      m += basis[g].cols();
    }
  b.unknowns = m;
  return true;
}

/// The reduced system of step 3: K_uu (sparse, lower triangle), K_ue, K_ee.
struct ReducedSystem {
  SpMat kuu;
  Eigen::MatrixXd kue;
  Mat6 kee;
};

/// Step 3: the contacts' blocks projected on the grains' bases, summed in
/// contact order (stiffness.hpp: the moduli are (1/V)(K_ee - K_eu K_uu^-1 K_ue)).
ReducedSystem reduced_system(const std::vector<StiffnessContact>& contacts, const GrainBases& b,
                             bool geometric) {
  const Index m = b.unknowns;
  const std::vector<Eigen::MatrixXd>& basis = b.basis;
  const std::vector<Index>& offset = b.offset;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(contacts.size() * 3 * 36);
  ReducedSystem s{SpMat(m, m), Eigen::MatrixXd::Zero(m, 6), Mat6::Zero()};
  Eigen::MatrixXd& kue = s.kue;
  Mat6& kee = s.kee;
  for (const auto& c : contacts) {
    const Mat18 k = contact_block(c, true, geometric);
    const Index g[2] = {c.i, c.j};
    for (int a = 0; a < 2; ++a) {
      const Eigen::MatrixXd& qa = basis[g[a]];
      if (qa.cols() == 0) continue;
      kue.middleRows(offset[g[a]], qa.cols()) += qa.transpose() * k.block<6, 6>(6 * a, 12);
      for (int b = 0; b < 2; ++b) {
        const Eigen::MatrixXd& qb = basis[g[b]];
        if (qb.cols() == 0) continue;
        const Eigen::MatrixXd kab = qa.transpose() * k.block<6, 6>(6 * a, 6 * b) * qb;
        for (Index r = 0; r < kab.rows(); ++r)
          for (Index s = 0; s < kab.cols(); ++s) {
            const Index row = offset[g[a]] + r, col = offset[g[b]] + s;
            if (row >= col) t.emplace_back(row, col, kab(r, s));
          }
      }
    }
    kee += k.block<6, 6>(12, 12);
  }
  s.kuu.setFromTriplets(t.begin(), t.end());
  return s;
}

/// The active grain whose unknowns hold reduced unknown `unknown`.
Index grain_of_unknown(const Network& net, const GrainBases& b, Index unknown) {
  Index g = 0;
  for (Index k = 0; k < static_cast<Index>(net.active.size()); ++k)
    if (net.active[k] && b.offset[k] <= unknown) g = k;
  return g;
}

/// Step 4: factorise K_uu and solve K_uu x = K_ue, with the diagonal shift of
/// the header where the plain factorisation meets a mechanism; records the
/// times (from `start`), the residual and what went wrong in `out`. False when
/// the matrix stays singular or the solve is inaccurate.
bool condense(const ReducedSystem& s, const Network& net, const GrainBases& b,
              const StiffnessOptions& options, std::chrono::steady_clock::time_point start, Moduli& out,
              Eigen::MatrixXd& x) {
  const SpMat& kuu = s.kuu;
  const Eigen::MatrixXd& kue = s.kue;
  const Index m = b.unknowns;
  Cholesky chol;
  chol.cholmod().print = 0;  // the library never prints: failures are reported in the result
  // The dense kernels of the supernodal factorisation run in the BLAS, whose
  // OpenMP threads follow omp_get_max_threads(): hold them to ours, so that
  // samples run side by side do not oversubscribe the cores.
  const int outer_threads = omp_get_max_threads();
  omp_set_num_threads(std::max(1, options.threads));
  const auto assembled = std::chrono::steady_clock::now();
  out.assembly_seconds = std::chrono::duration<double>(assembled - start).count();
  chol.compute(kuu);
  out.factor_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - assembled).count();
  if (chol.info() != Eigen::Success) {
    // A collective mechanism (or an unstable state): note where, and try
    // again with the diagonal shift of the header.
    const Index u = chol.failed_unknown();
    const Index g = u >= 0 ? grain_of_unknown(net, b, u) : -1;
    if (g >= 0) out.singular_grains.push_back(g);
    out.message = g >= 0
                      ? fmt::format(
                            "the stiffness matrix is singular: the factorisation failed at unknown {} of {} "
                            "(grain {}, {} contacts), a mechanism of several grains or an unstable state",
                            u, m, g, net.count[g])
                      : std::string("the stiffness matrix could not be factorised");
    chol.setShift(options.regularization * kuu.diagonal().mean());
    chol.factorize(kuu);
    out.factor_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - assembled).count();
    if (chol.info() != Eigen::Success) {
      omp_set_num_threads(outer_threads);
      out.status = ModuliStatus::Singular;
      out.message += "; it stays singular with a diagonal shift";
      return false;
    }
    out.regularized = true;
    out.message +=
        fmt::format("; solved with a diagonal shift of {:.0e} x the mean diagonal", options.regularization);
  }
  x = chol.solve(kue);
  omp_set_num_threads(outer_threads);
  const double norm_b = kue.norm();
  out.residual =
      norm_b > 0.0 ? (Eigen::MatrixXd(kuu.selfadjointView<Eigen::Lower>() * x) - kue).norm() / norm_b : 0.0;
  if (chol.info() != Eigen::Success || !x.allFinite() || !(out.residual <= options.residual_tolerance)) {
    out.status = ModuliStatus::IllConditioned;
    out.message += fmt::format("{}the solve is inaccurate: relative residual {:.3g} (bound {:.1g}){}",
                               out.message.empty() ? "" : "; ", out.residual, options.residual_tolerance,
                               out.regularized ? ": a mechanism that the strain excites" : "");
    return false;
  }
  return true;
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
  Network net;
  if (!spanning_network(n, all, stats, net)) {
    out.message = "no contact network spans the cell: every cluster of grains is finite";
    return out;
  }
  out.contacts = static_cast<Index>(net.contacts.size());
  GrainBases bases;
  if (!grain_bases(net, grains, options, out, bases)) return out;
  out.grains = n - out.removed_grains;
  out.unknowns = bases.unknowns;
  const ReducedSystem s = reduced_system(net.contacts, bases, options.geometric);
  out.affine_stiffness = s.kee / volume;
  Eigen::MatrixXd x;
  if (!condense(s, net, bases, options, start, out, x)) return out;
  // C = (1/V) (K_ee - K_eu K_uu^-1 K_ue) (stiffness.hpp).
  const Mat6 c = (s.kee - s.kue.transpose() * x) / volume;
  set_moduli(c, sim, stats, options.tangential, out);
  out.status = ModuliStatus::Ok;
  out.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

Moduli compute_moduli(const Simulation& sim, const StiffnessOptions& options) {
  Moduli out = compute_moduli_once(sim, options);
  if (out.status != ModuliStatus::Singular || !options.geometric) return out;
  // The geometric term can make a collective mechanism of the elastic part an
  // unstable mode (negative energy); the tangential-force terms that may
  // stabilise it are not in the matrix (header). Say so and fall back to the
  // elastic matrix, whose error is of order h/a.
  StiffnessOptions elastic = options;
  elastic.geometric = false;
  Moduli again = compute_moduli_once(sim, elastic);
  again.message = out.message + "; computed again without the geometric term" +
                  (again.message.empty() ? "" : ": " + again.message);
  again.geometric_dropped = true;
  again.singular_grains.insert(again.singular_grains.begin(), out.singular_grains.begin(),
                               out.singular_grains.end());
  return again;
}

}  // namespace packwave
