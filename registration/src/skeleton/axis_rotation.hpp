#pragma once
// Rotations about the coordinate axes and their Euler compositions (column vectors, angles in
// radians). Private to the registration library.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace registration {

inline Eigen::Matrix3d axis_rotation(int axis, double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// The rotation about axes[0] by angles[0] is applied first, then axes[1], then axes[2]: the
// Acclaim reading of `axis 10 20 30 XYZ`, which is Rz(30) * Ry(20) * Rx(10).
inline Eigen::Matrix3d euler_rotation(const std::array<int, 3>& axes,
                                      const Eigen::Vector3d& angles) {
  return axis_rotation(axes[2], angles[2]) * axis_rotation(axes[1], angles[1]) *
         axis_rotation(axes[0], angles[0]);
}

// Angles (x, y, z) with euler_rotation({0, 1, 2}, angles) == rotation, for a proper rotation.
inline Eigen::Vector3d xyz_euler_angles(const Eigen::Matrix3d& rotation) {
  const Eigen::Vector3d zyx = rotation.eulerAngles(2, 1, 0);  // rotation = Rz(a0) Ry(a1) Rx(a2)
  return {zyx[2], zyx[1], zyx[0]};
}

}  // namespace registration
