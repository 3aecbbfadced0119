#include "registration/bone_rotations.hpp"

#include "pgm/error.hpp"

namespace registration {

BoneRotations bone_rotations(const Skeleton& skeleton, const Pose& pose) {
  BoneRotations out;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b)
    out.emplace(skeleton.bones[b].name, pose.rotation.at(b));
  return out;
}

const Eigen::Matrix3d& bone_rotation(const BoneRotations& bones, const std::string& bone,
                                     const std::string& user) {
  if (bone.empty()) throw pgm::Error("the marker set's " + user + " names no skeleton bone");
  const auto it = bones.find(bone);
  if (it == bones.end())
    throw pgm::Error("the skeleton has no bone \"" + bone + "\" (for the marker set's " + user +
                     ")");
  return it->second;
}

}  // namespace registration
