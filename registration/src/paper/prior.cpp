#include "registration/prior.hpp"

#include <Eigen/Geometry>

#include "pgm/error.hpp"

namespace registration {

Eigen::Vector3d rotation_rule(const Eigen::Vector3d& mesh_p, const Eigen::Vector3d& mesh_s,
                              const Eigen::Vector3d& marker_p, const Eigen::Vector3d& marker_s,
                              const Eigen::Vector3d& marker_n, const Eigen::Matrix3d& m_p) {
  const Eigen::Vector3d z_s = marker_s - marker_p, z_n = marker_n - marker_p;
  const Eigen::Vector3d x_s = mesh_s - mesh_p;
  if (!(z_s.norm() > 0.0) || !(x_s.norm() > 0.0))
    throw pgm::Error("rotation rule: the reference marker coincides with the pivot");
  if (!(z_n.norm() > 0.0)) return mesh_p;  // the new marker sits on the pivot
  // FromTwoVectors handles the antiparallel case (any perpendicular axis).
  const Eigen::Matrix3d m_a =
      Eigen::Quaterniond::FromTwoVectors(z_s, z_n).normalized().toRotationMatrix();
  const double r = z_n.norm() / z_s.norm();
  return mesh_p + r * (m_p.transpose() * (m_a * (m_p * x_s)));
}

}  // namespace registration
