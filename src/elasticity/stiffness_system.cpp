#include "elasticity/stiffness_system.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <limits>

#include <omp.h>

#include <fmt/format.h>

namespace packwave::stiffness_system {

namespace {

using Mat3x18 = Eigen::Matrix<double, 3, 18>;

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

/// The active grain whose unknowns hold reduced unknown `unknown`.
Index grain_of_unknown(const Network& net, const GrainBases& b, Index unknown) {
  Index g = 0;
  for (Index k = 0; k < static_cast<Index>(net.active.size()); ++k)
    if (net.active[k] && b.offset[k] <= unknown) g = k;
  return g;
}

}  // namespace

Mat3 cross_matrix(const Vec3& n) {
  Mat3 m;
  m << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return m;
}

Mat18 contact_block(const StiffnessContact& c, bool elastic, bool geometric) {
  const double r = c.branch.norm();
  const Vec3 n = c.branch / r;
  const Mat3 nn = n * n.transpose();
  const Mat3 perp = Mat3::Identity() - nn;
  Mat3x18 g = Mat3x18::Zero();  // delta_c = g q (stiffness.hpp)
  g.block<3, 3>(0, 0) = -Mat3::Identity();
  g.block<3, 3>(0, 6) = Mat3::Identity();
  g.block<3, 6>(0, 12) = strain_map(c.branch);
  Mat18 k = Mat18::Zero();
  if (geometric && c.normal_force != 0.0) {  // a bridge's pull is negative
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

GrainBases grain_bases(const Network& net, const std::vector<Mat6>& own, const Grains& grains,
                       const StiffnessOptions& options, StiffnessSolve& out) {
  GrainBases b;
  const Index n = grains.size();
  const int per_grain = options.tangential ? 6 : 3;
  b.basis.resize(static_cast<size_t>(n));
  for (Index g = 0; g < n; ++g) {
    if (!net.active[g]) {
      ++out.removed_grains;
      continue;
    }
    b.basis[g] = grain_basis(own[g], grains.radius[g], 0, per_grain, options.floppy_tolerance);
    out.floppy_modes += 6 - b.basis[g].cols();
  }
  return b;
}

void number_unknowns(const Network& net, GrainBases& b) {
  b.offset.assign(net.active.size(), -1);
  Index m = 0;
  for (size_t g = 0; g < net.active.size(); ++g)
    if (net.active[g]) {
      b.offset[g] = m;
      m += b.basis[g].cols();
    }
  b.unknowns = m;
}

ReducedSystem::ReducedSystem(Index unknowns, Index boundary)
    : kuu_(unknowns, unknowns),
      kub_(Eigen::MatrixXd::Zero(unknowns, boundary)),
      kbb_(Eigen::MatrixXd::Zero(boundary, boundary)) {}

void ReducedSystem::add_grains(const GrainBases& b, Index a, Index c, const Mat6& k) {
  const Eigen::MatrixXd& qa = b.basis[a];
  const Eigen::MatrixXd& qc = b.basis[c];
  if (qa.cols() == 0 || qc.cols() == 0) return;
  const Eigen::MatrixXd kac = qa.transpose() * k * qc;
  for (Index r = 0; r < kac.rows(); ++r)
    for (Index s = 0; s < kac.cols(); ++s) {
      const Index row = b.offset[a] + r, col = b.offset[c] + s;
      if (row >= col) triplets_.emplace_back(row, col, kac(r, s));
    }
}

void ReducedSystem::add_coupling(const GrainBases& b, Index a, const Eigen::MatrixXd& k) {
  const Eigen::MatrixXd& qa = b.basis[a];
  if (qa.cols() == 0) return;
  kub_.middleRows(b.offset[a], qa.cols()) += qa.transpose() * k;
}

void ReducedSystem::finish() {
  kuu_.setFromTriplets(triplets_.begin(), triplets_.end());
  triplets_ = {};
}

bool condense(const ReducedSystem& s, const Network& net, const GrainBases& b,
              const StiffnessOptions& options, std::chrono::steady_clock::time_point start,
              StiffnessSolve& out, Eigen::MatrixXd& x) {
  const SpMat& kuu = s.kuu();
  const Eigen::MatrixXd& kub = s.kub();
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
    // again with the diagonal shift of stiffness.hpp.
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
      // How many modes the matrix finds unstable: by Sylvester's law of
      // inertia, the negative pivots of S K S + shift I = L D L^T, with S =
      // diag(K)^-1/2 so that the shift is the same fraction of every
      // unknown's stiffness (rotations and translations differ by R^2).
      const Eigen::VectorXd scale =
          kuu.diagonal().cwiseMax(std::numeric_limits<double>::min()).cwiseSqrt().cwiseInverse();
      const SpMat scaled = scale.asDiagonal() * kuu * scale.asDiagonal();
      Eigen::SimplicialLDLT<SpMat, Eigen::Lower> ldlt;
      ldlt.setShift(options.regularization);
      ldlt.compute(scaled);
      out.unstable_modes =
          ldlt.info() == Eigen::Success ? static_cast<Index>((ldlt.vectorD().array() < 0.0).count()) : -1;
      out.message += out.unstable_modes >= 0
                         ? fmt::format("; it stays singular with a diagonal shift, with {} unstable modes",
                                       out.unstable_modes)
                         : std::string("; it stays singular with a diagonal shift");
      return false;
    }
    out.regularized = true;
    out.message +=
        fmt::format("; solved with a diagonal shift of {:.0e} x the mean diagonal", options.regularization);
  }
  x = chol.solve(kub);
  omp_set_num_threads(outer_threads);
  const double norm_b = kub.norm();
  out.residual =
      norm_b > 0.0 ? (Eigen::MatrixXd(kuu.selfadjointView<Eigen::Lower>() * x) - kub).norm() / norm_b : 0.0;
  if (chol.info() != Eigen::Success || !x.allFinite() || !(out.residual <= options.residual_tolerance)) {
    out.status = ModuliStatus::IllConditioned;
    out.message += fmt::format("{}the solve is inaccurate: relative residual {:.3g} (bound {:.1g}){}",
                               out.message.empty() ? "" : "; ", out.residual, options.residual_tolerance,
                               out.regularized ? ": a mechanism that the strain excites" : "");
    return false;
  }
  return true;
}

}  // namespace packwave::stiffness_system
