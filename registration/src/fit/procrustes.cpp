#include "fit/procrustes.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include "pgm/error.hpp"
#include "registration/prior.hpp"

namespace registration {

namespace detail {

std::optional<Eigen::Matrix3d> kabsch_rotation(const Eigen::Matrix3d& H, double min_spread,
                                               KabschProduct product) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (min_spread > 0.0) {
    const Eigen::Vector3d s = svd.singularValues();
    if (!(s(0) > 0.0) || s(1) < min_spread * s(0)) return std::nullopt;
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  if (product == KabschProduct::Direct)
    return Eigen::Matrix3d(svd.matrixU() * d * svd.matrixV().transpose());
  return Eigen::Matrix3d((svd.matrixV() * d * svd.matrixU().transpose()).transpose());
}

}  // namespace detail

std::optional<Eigen::Matrix3d> fit_rotation(const Eigen::Matrix3Xd& mesh_points,
                                            const Eigen::Matrix3Xd& marker_points) {
  if (mesh_points.cols() != marker_points.cols())
    throw pgm::Error("fit_rotation: point counts differ");
  if (mesh_points.cols() < 3) return std::nullopt;
  const Eigen::Matrix3Xd x = mesh_points.colwise() - mesh_points.rowwise().mean();
  const Eigen::Matrix3Xd z = marker_points.colwise() - marker_points.rowwise().mean();
  // A second singular value below 1e-3 of the first: collinear points.
  return detail::kabsch_rotation(z * x.transpose(), 1e-3);
}

}  // namespace registration
