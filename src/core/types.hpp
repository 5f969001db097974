// Basic numeric types shared by every module.
//
// Geometry uses Eigen's fixed-size 3-vectors and 3x3 matrices: they are plain
// value types (no heap), well tested, and compile to the same code a
// hand-written struct would. All quantities are SI unless a name says otherwise.
#pragma once

#include <Eigen/Dense>  // Core + LU (inverse) + Geometry (cross)
#include <cstdint>

namespace packwave {

using Vec3 = Eigen::Vector3d;  ///< a Cartesian or reduced 3-vector
using Mat3 = Eigen::Matrix3d;  ///< a 3x3 tensor (cell matrix, stress, velocity gradient)
using Index = std::int32_t;    ///< grain index (2^31 grains is far beyond any target)

/// Integer periodic image shift of a neighbour, in units of the cell vectors.
struct ImageShift {
  std::int8_t x = 0, y = 0, z = 0;
  friend bool operator==(const ImageShift&, const ImageShift&) = default;
  friend auto operator<=>(const ImageShift&, const ImageShift&) = default;
  [[nodiscard]] Vec3 as_vec() const { return {double(x), double(y), double(z)}; }
};

}  // namespace packwave
