#include "registration/prior.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "pgm/error.hpp"

namespace registration {

std::optional<Eigen::Matrix3d> fit_rotation(const Eigen::Matrix3Xd& mesh_points,
                                            const Eigen::Matrix3Xd& marker_points) {
  if (mesh_points.cols() != marker_points.cols())
    throw pgm::Error("fit_rotation: point counts differ");
  if (mesh_points.cols() < 3) return std::nullopt;
  const Eigen::Matrix3Xd x = mesh_points.colwise() - mesh_points.rowwise().mean();
  const Eigen::Matrix3Xd z = marker_points.colwise() - marker_points.rowwise().mean();
  const Eigen::Matrix3d cov = z * x.transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  // Collinear points leave the rotation about their line free: the second singular value is
  // (near) zero compared with the first.
  if (!(s(0) > 0.0) || s(1) < 1e-3 * s(0)) return std::nullopt;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return Eigen::Matrix3d(svd.matrixU() * d * svd.matrixV().transpose());
}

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
