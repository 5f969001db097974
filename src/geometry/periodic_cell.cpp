#include "geometry/periodic_cell.hpp"

#include <Eigen/Dense>
#include <cassert>
#include <cmath>

namespace packwave {

void PeriodicCell::set_matrix(const Mat3& h) {
  h_ = h;
  volume_ = h.determinant();
  assert(volume_ > 0.0 && "cell matrix must have a positive determinant");
  h_inv_ = h.inverse();
}

double PeriodicCell::perpendicular_width(int k) const {
  const Vec3 a = h_.col((k + 1) % 3);
  const Vec3 b = h_.col((k + 2) % 3);
  return volume_ / a.cross(b).norm();
}

int wrap_unit(double& s) {
  const double f = std::floor(s);
  s -= f;
  if (s >= 1.0) {  // s was a tiny negative number: s - floor(s) rounds to 1
    s = 0.0;
  }
  return static_cast<int>(f);
}

}  // namespace packwave
