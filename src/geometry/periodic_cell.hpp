// Periodic cell with a general cell matrix H (docs/physics.md, section 3).
//
// The columns of H are the cell vectors; a grain at reduced coordinates s has the
// Cartesian position r = H s. The cell deforms with a velocity gradient
// L = dH/dt H^-1, so that the affine velocity of a point r is L r.
//
// The branch vector between grain i and the image n of grain j is
//     r_ij = H (s_j + n - s_i),
// with the integer image n chosen by the neighbour search (see neighbor_list.hpp).
// This stays exact for any H, sheared or strained, as long as the search bins are
// at least one cutoff wide (checked when the list is built).
#pragma once

#include "core/types.hpp"

namespace packwave {

class PeriodicCell {
 public:
  PeriodicCell() : PeriodicCell(Mat3::Identity()) {}
  explicit PeriodicCell(const Mat3& h) { set_matrix(h); }
  static PeriodicCell cubic(double edge) { return PeriodicCell(Mat3::Identity() * edge); }

  void set_matrix(const Mat3& h);
  [[nodiscard]] const Mat3& matrix() const { return h_; }
  [[nodiscard]] const Mat3& inverse() const { return h_inv_; }
  [[nodiscard]] double volume() const { return volume_; }

  [[nodiscard]] Vec3 to_cartesian(const Vec3& s) const { return h_ * s; }
  [[nodiscard]] Vec3 to_reduced(const Vec3& r) const { return h_inv_ * r; }

  /// Distance between opposite faces along cell vector k: V / |a_l x a_m|.
  [[nodiscard]] double perpendicular_width(int k) const;

 private:
  Mat3 h_;
  Mat3 h_inv_;
  double volume_ = 1.0;
};

/// Wrap a reduced coordinate into [0, 1); returns the integer that was subtracted.
int wrap_unit(double& s);

}  // namespace packwave
