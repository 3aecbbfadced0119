#pragma once
// Prior positions O_k for markers that join after the first step: the rotation rule of the seed
// paper, section 3.3, points 4 to 6, and the rotation fit that stands in for the skeleton's M_p
// when no skeleton is given.

#include <Eigen/Core>
#include <optional>

namespace registration {

// The rotation M (mesh frame -> marker frame) that best maps the centred mesh points onto the
// centred marker points (Kabsch, least squares; columns pair up). nullopt when fewer than three
// points or when they are (nearly) collinear, so the rotation is not determined.
std::optional<Eigen::Matrix3d> fit_rotation(const Eigen::Matrix3Xd& mesh_points,
                                            const Eigen::Matrix3Xd& marker_points);

// The rotation rule. With z_s = marker_s - marker_p and z_n = marker_n - marker_p (marker frame),
// M_a the rotation taking the direction of z_s to that of z_n, R the scaling |z_n| / |z_s| and
// x_s = mesh_s - mesh_p, returns mesh_p + R M_p^-1 M_a M_p x_s: where marker n sits on the mesh
// if the part moved rigidly. M_p rotates the mesh frame into the marker frame for this part.
// Throws pgm::Error when z_s or x_s has zero length.
Eigen::Vector3d rotation_rule(const Eigen::Vector3d& mesh_p, const Eigen::Vector3d& mesh_s,
                              const Eigen::Vector3d& marker_p, const Eigen::Vector3d& marker_s,
                              const Eigen::Vector3d& marker_n, const Eigen::Matrix3d& m_p);

}  // namespace registration
