#pragma once
// The rotation (rest -> frame) of every bone of a posed skeleton, by bone name, in the skeleton's
// frame: the rotation rule's M_p for a part (paper.hpp), and a segment's turn in the articulated
// method (articulated.hpp). Assumes the skeleton's rest pose and the mesh share their axes.

#include <Eigen/Core>
#include <map>
#include <string>

#include "registration/skeleton.hpp"

namespace registration {

using BoneRotations = std::map<std::string, Eigen::Matrix3d>;
BoneRotations bone_rotations(const Skeleton& skeleton, const Pose& pose);
// bones[bone]; throws pgm::Error naming `user` (e.g. "part pelvis") when `bone` is empty or absent.
const Eigen::Matrix3d& bone_rotation(const BoneRotations& bones, const std::string& bone,
                                     const std::string& user);

}  // namespace registration
