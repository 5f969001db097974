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

double bulk_modulus_of(const Mat6& c) {
  return (c(0, 0) + c(1, 1) + c(2, 2) + 2.0 * (c(0, 1) + c(0, 2) + c(1, 2))) / 9.0;
}

double shear_modulus_of(const Mat6& c) {
  return (c(0, 0) + c(1, 1) + c(2, 2) - c(0, 1) - c(0, 2) - c(1, 2) + 3.0 * (c(3, 3) + c(4, 4) + c(5, 5))) /
         15.0;
}

double p_wave_velocity(double bulk, double shear, double density) {
  return std::sqrt(std::max(0.0, bulk + 4.0 * shear / 3.0) / density);
}

double s_wave_velocity(double shear, double density) { return std::sqrt(std::max(0.0, shear) / density); }

EffectiveMedium effective_medium(const HertzMindlinParams& law, double diameter, double z, double phi,
                                 double pressure, bool tangential) {
  EffectiveMedium out;
  if (!(z > 0.0 && phi > 0.0 && pressure > 0.0)) return out;
  const double pi = 3.14159265358979323846;
  const double mean_force = pi * diameter * diameter * pressure / (z * phi);
  const double r_star = diameter / 4.0;
  const double kn = law.normal_stiffness(r_star, law.overlap_for_force(r_star, mean_force));
  const double kt = tangential ? law.tangential_ratio() * kn : 0.0;
  out.normal_stiffness = kn;
  out.bulk = z * phi * kn / (3.0 * pi * diameter);
  out.shear = z * phi * (2.0 * kn + 3.0 * kt) / (10.0 * pi * diameter);
  return out;
}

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

Moduli compute_moduli_once(const Simulation& sim, const StiffnessOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Moduli out;
  const Grains& grains = sim.grains();
  const Index n = grains.size();
  const double volume = sim.cell().volume();
  out.density = sim.solid_fraction() * sim.material().density;
  const std::vector<StiffnessContact> all = stiffness_contacts(sim, options);

  // 1. Rattlers: the recursive rule of the packing statistics (same
  //    criterion h > 0), with 4 contacts instead of 2 without K_T. The
  //    statistics also give z and Phi for the effective-medium estimate.
  const int min_contacts = options.tangential ? 2 : 4;
  const PackingStats stats = packing_stats(sim, PackingStatsOptions{min_contacts});
  std::vector<int> count(static_cast<size_t>(n), 0);  // contacts per grain, for messages
  for (const auto& c : all) ++count[c.i], ++count[c.j];
  std::vector<char> active(static_cast<size_t>(n));
  for (Index g = 0; g < n; ++g) active[g] = !stats.rattler[g];
  std::vector<Index> queue;
  // Clusters of the remaining network, and whether each one wraps around the
  // periodic cell (a loop of contacts with a non-zero net image shift). A
  // cluster that does not wrap carries no force in equilibrium (virial of an
  // isolated body) and adds only rigid-body null modes: it is left out.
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
  std::vector<Index> cluster(static_cast<size_t>(n), -1);
  std::vector<std::array<int, 3>> image(static_cast<size_t>(n), {0, 0, 0});
  std::vector<char> wraps;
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
  for (Index g = 0; g < n; ++g)
    if (active[g] && !wraps[cluster[g]]) active[g] = 0;
  if (std::find(wraps.begin(), wraps.end(), 1) == wraps.end()) {
    out.message = "no contact network spans the cell: every cluster of grains is finite";
    return out;
  }
  std::vector<StiffnessContact> contacts;
  for (const auto& c : all)
    if (active[c.i] && active[c.j]) contacts.push_back(c);
  out.contacts = static_cast<Index>(contacts.size());

  // 2. Each grain's own elastic block, in scaled unknowns (u, R theta), and
  //    its null space.
  std::vector<Mat6> own(static_cast<size_t>(n), Mat6::Zero());
  for (const auto& c : contacts) {
    const Mat18 k = contact_block(c, true, false);
    own[c.i] += k.block<6, 6>(0, 0);
    own[c.j] += k.block<6, 6>(6, 6);
  }
  const int per_grain = options.tangential ? 6 : 3;
  std::vector<Eigen::MatrixXd> basis(static_cast<size_t>(n));  // 6 x r_g, physical unknowns
  auto grain_basis = [&](Index g, int first, int count_dofs) {
    // Eigenvectors of the sub-block [first, first + count_dofs) with a
    // non-negligible eigenvalue, mapped back to physical unknowns.
    Vec6 scale = Vec6::Ones();
    scale.tail<3>().setConstant(1.0 / grains.radius[g]);
    const Mat6 scaled = scale.asDiagonal() * own[g] * scale.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled.block(first, first, count_dofs, count_dofs));
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double top = lambda.cwiseAbs().maxCoeff();
    std::vector<int> keep;
    for (int k = 0; k < count_dofs; ++k)
      if (lambda(k) > options.floppy_tolerance * top) keep.push_back(k);
    Eigen::MatrixXd q = Eigen::MatrixXd::Zero(6, static_cast<Index>(keep.size()));
    for (size_t k = 0; k < keep.size(); ++k)
      q.block(first, static_cast<Index>(k), count_dofs, 1) = eig.eigenvectors().col(keep[k]);
    return Eigen::MatrixXd(scale.asDiagonal() * q);
  };
  // Global translations: one grain per cluster, held against translation by
  // its own contacts, keeps only its rotations.
  std::vector<Index> pinned(wraps.size(), -1);
  for (Index g = 0; g < n; ++g) {
    if (!active[g]) {
      ++out.removed_grains;
      continue;
    }
    basis[g] = grain_basis(g, 0, per_grain);
    out.floppy_modes += 6 - basis[g].cols();
    if (pinned[cluster[g]] < 0 && grain_basis(g, 0, 3).cols() == 3) pinned[cluster[g]] = g;
  }
  for (size_t k = 0; k < wraps.size(); ++k) {
    if (!wraps[k]) continue;
    const Index g = pinned[k];
    if (g < 0) {
      out.status = ModuliStatus::Singular;
      out.message =
          "a spanning cluster has no grain held against translation by its own contacts: it is a mechanism";
      return out;
    }
    out.floppy_modes -= 6 - basis[g].cols();
    basis[g] = options.tangential ? grain_basis(g, 3, 3) : Eigen::MatrixXd::Zero(6, 0);
    out.floppy_modes += options.tangential ? 3 - basis[g].cols() : 3;
  }
  std::vector<Index> offset(static_cast<size_t>(n), -1);
  Index m = 0;
  for (Index g = 0; g < n; ++g)
    if (active[g]) {
      offset[g] = m;
      m += basis[g].cols();
    }
  out.grains = n - out.removed_grains;
  out.unknowns = m;

  // 3. Reduced system: K_uu (sparse, lower triangle), K_ue, K_ee.
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(contacts.size() * 3 * 36);
  Eigen::MatrixXd kue = Eigen::MatrixXd::Zero(m, 6);
  Mat6 kee = Mat6::Zero();
  for (const auto& c : contacts) {
    const Mat18 k = contact_block(c, true, options.geometric);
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
  out.affine_stiffness = kee / volume;
  SpMat kuu(m, m);
  kuu.setFromTriplets(t.begin(), t.end());

  // 4. Factorise and condense.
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
  auto grain_of = [&](Index unknown) {
    Index g = 0;
    for (Index k = 0; k < n; ++k)
      if (active[k] && offset[k] <= unknown) g = k;
    return g;
  };
  if (chol.info() != Eigen::Success) {
    // A collective mechanism (or an unstable state): note where, and try
    // again with the diagonal shift of the header.
    const Index u = chol.failed_unknown();
    const Index g = u >= 0 ? grain_of(u) : -1;
    if (g >= 0) out.singular_grains.push_back(g);
    out.message = g >= 0
                      ? fmt::format(
                            "the stiffness matrix is singular: the factorisation failed at unknown {} of {} "
                            "(grain {}, {} contacts), a mechanism of several grains or an unstable state",
                            u, m, g, count[g])
                      : std::string("the stiffness matrix could not be factorised");
    chol.setShift(options.regularization * kuu.diagonal().mean());
    chol.factorize(kuu);
    out.factor_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - assembled).count();
    if (chol.info() != Eigen::Success) {
      omp_set_num_threads(outer_threads);
      out.status = ModuliStatus::Singular;
      out.message += "; it stays singular with a diagonal shift";
      return out;
    }
    out.regularized = true;
    out.message +=
        fmt::format("; solved with a diagonal shift of {:.0e} x the mean diagonal", options.regularization);
  }
  const Eigen::MatrixXd x = chol.solve(kue);
  omp_set_num_threads(outer_threads);
  const double norm_b = kue.norm();
  out.residual =
      norm_b > 0.0 ? (Eigen::MatrixXd(kuu.selfadjointView<Eigen::Lower>() * x) - kue).norm() / norm_b : 0.0;
  if (chol.info() != Eigen::Success || !x.allFinite() || !(out.residual <= options.residual_tolerance)) {
    out.status = ModuliStatus::IllConditioned;
    out.message += fmt::format("{}the solve is inaccurate: relative residual {:.3g} (bound {:.1g}){}",
                               out.message.empty() ? "" : "; ", out.residual, options.residual_tolerance,
                               out.regularized ? ": a mechanism that the strain excites" : "");
    return out;
  }
  Mat6 c = (kee - kue.transpose() * x) / volume;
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
      effective_medium(sim.law(), diameter, stats.z, stats.phi, sim.pressure(), options.tangential);
  out.bulk_emt = emt.bulk;
  out.shear_emt = emt.shear;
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
