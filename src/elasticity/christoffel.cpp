#include "elasticity/christoffel.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace packwave {

namespace {

/// Voigt index of the symmetric pair (i, j): xx 0, yy 1, zz 2, yz 3, xz 4, xy 5.
constexpr int voigt(int i, int j) {
  if (i == j) return i;
  return 6 - i - j;  // (1,2) -> 3, (0,2) -> 4, (0,1) -> 5
}

}  // namespace

Mat3 christoffel_matrix(const Mat6& c, double density, const Vec3& n) {
  Mat3 g = Mat3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) g(i, k) += c(voigt(i, j), voigt(k, l)) * n[j] * n[l];
  return g / density;
}

WaveVelocities wave_velocities(const Mat6& c, double density, const Vec3& direction) {
  WaveVelocities out;
  out.direction = direction.normalized();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(christoffel_matrix(c, density, out.direction));
  const Vec3& lambda = eig.eigenvalues();
  const Mat3& vectors = eig.eigenvectors();
  int p = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(vectors.col(k).dot(out.direction)) > std::abs(vectors.col(p).dot(out.direction))) p = k;
  auto speed = [&](int k) { return std::sqrt(std::max(0.0, lambda[k])); };
  out.p = speed(p);
  out.p_polarization = vectors.col(p);
  const int a = (p + 1) % 3, b = (p + 2) % 3;
  out.s1 = std::max(speed(a), speed(b));
  out.s2 = std::min(speed(a), speed(b));
  return out;
}

double anisotropy_index(const Mat6& c) {
  const Mat6 s = c.inverse();
  const double k_reuss = 1.0 / (s(0, 0) + s(1, 1) + s(2, 2) + 2.0 * (s(0, 1) + s(0, 2) + s(1, 2)));
  const double g_reuss = 15.0 / (4.0 * (s(0, 0) + s(1, 1) + s(2, 2)) - 4.0 * (s(0, 1) + s(0, 2) + s(1, 2)) +
                                 3.0 * (s(3, 3) + s(4, 4) + s(5, 5)));
  return 5.0 * shear_modulus_of(c) / g_reuss + bulk_modulus_of(c) / k_reuss - 6.0;
}

}  // namespace packwave
