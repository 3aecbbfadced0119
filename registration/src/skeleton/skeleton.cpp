#include "registration/skeleton.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <unordered_set>

#include "pgm/error.hpp"
#include "skeleton/axis_rotation.hpp"
#include "skeleton/skeleton_checks.hpp"

namespace registration {

namespace {

// Tolerances for matrices and directions built in code: loose enough for values printed with
// six digits (as CMU files are), tight enough to catch a matrix that is not a rotation.
constexpr double kUnitTolerance = 1e-6;

bool is_rotation(const Eigen::Matrix3d& m) {
  if (!m.allFinite()) return false;
  const double off = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return off < kUnitTolerance && m.determinant() > 0.0;
}

[[noreturn]] void fail(std::string_view who, const std::string& what) {
  throw pgm::Error(std::string(who) + ": " + what);
}

double radians(double degrees) {
  return degrees * (std::numbers::pi / 180.0);
}

}  // namespace

int Skeleton::find(const std::string& bone) const {
  for (std::size_t b = 0; b < bones.size(); ++b)
    if (bones[b].name == bone) return static_cast<int>(b);
  return -1;
}

void check_skeleton(const Skeleton& skeleton, std::string_view who) {
  const auto& bones = skeleton.bones;
  if (bones.empty()) fail(who, "the skeleton has no bones (bones[0] must be the root)");
  if (bones[0].name != "root" || bones[0].parent != -1)
    fail(who, "bones[0] must be the root: named 'root', with parent -1");
  if (!(std::isfinite(skeleton.metres_per_unit) && skeleton.metres_per_unit > 0.0))
    fail(who, "metres_per_unit must be positive and finite");
  if (!skeleton.root_position.allFinite()) fail(who, "the root position is not finite");
  if (!is_rotation(skeleton.root_axis)) fail(who, "the root axis is not a rotation matrix");
  for (Dof dof : skeleton.root_order)
    if (dof == Dof::L) fail(who, "the root cannot have a length (l) dof");
  std::unordered_set<std::string_view> names;
  for (std::size_t b = 1; b < bones.size(); ++b) {
    const Bone& bone = bones[b];
    const std::string name = "bone " + std::to_string(b) + " '" + bone.name + "'";
    if (!names.insert(bone.name).second || bone.name == "root")
      fail(who, name + ": bone names must be unique ('root' is the root's)");
    if (bone.parent < 0 || static_cast<std::size_t>(bone.parent) >= b)
      fail(who, name + " has parent " + std::to_string(bone.parent) +
                    "; a parent must come before its children");
    if (!(std::isfinite(bone.length) && bone.length >= 0.0))
      fail(who, name + " has a length that is negative or not finite");
    if (!bone.direction.allFinite() || std::abs(bone.direction.norm() - 1.0) > kUnitTolerance)
      fail(who, name + " has a direction that is not a unit vector");
    if (!is_rotation(bone.axis)) fail(who, name + " has an axis that is not a rotation matrix");
  }
}

void check_frame(const Skeleton& skeleton, const MotionFrame& frame, std::string_view who) {
  if (frame.size() != skeleton.bones.size())
    fail(who, "the frame has " + std::to_string(frame.size()) + " bones, the skeleton " +
                  std::to_string(skeleton.bones.size()));
  for (std::size_t b = 0; b < frame.size(); ++b) {
    const std::size_t expected = bone_dofs(skeleton, b).size();
    if (!frame[b].empty() && frame[b].size() != expected)
      fail(who, "bone '" + skeleton.bones[b].name + "' has " + std::to_string(frame[b].size()) +
                    " values in the frame but " + std::to_string(expected) + " dofs");
  }
}

Pose forward_kinematics(const Skeleton& skeleton, const MotionFrame& frame) {
  check_skeleton(skeleton, "forward_kinematics");
  check_frame(skeleton, frame, "forward_kinematics");
  const std::size_t n = skeleton.bones.size();
  Pose pose;
  pose.rotation.resize(n);
  pose.start.resize(n);
  pose.end.resize(n);
  for (std::size_t b = 0; b < n; ++b) {
    const Bone& bone = skeleton.bones[b];
    const std::vector<Dof>& dofs = bone_dofs(skeleton, b);
    const std::vector<double>& values = frame[b];
    // The dof rotations, first listed applied first; translations and stretch in file units.
    Eigen::Matrix3d motion = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    double stretch = 0.0;
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      const double value = values.empty() ? 0.0 : values[k];
      switch (dofs[k]) {
        case Dof::TX:
          translation.x() += value;
          break;
        case Dof::TY:
          translation.y() += value;
          break;
        case Dof::TZ:
          translation.z() += value;
          break;
        case Dof::RX:
          motion = axis_rotation(0, radians(value)) * motion;
          break;
        case Dof::RY:
          motion = axis_rotation(1, radians(value)) * motion;
          break;
        case Dof::RZ:
          motion = axis_rotation(2, radians(value)) * motion;
          break;
        case Dof::L:
          stretch += value;
          break;
      }
    }
    translation *= skeleton.metres_per_unit;
    // The dofs act in the bone's own frame C, so in skeleton coordinates they are C M C^-1.
    const Eigen::Matrix3d& axis = b == 0 ? skeleton.root_axis : bone.axis;
    const Eigen::Matrix3d local = axis * motion * axis.transpose();
    if (b == 0) {
      pose.rotation[b] = local;
      pose.start[b] = skeleton.root_position + translation;
      pose.end[b] = pose.start[b];  // the root has no length
      continue;
    }
    const auto p = static_cast<std::size_t>(bone.parent);
    pose.rotation[b] = pose.rotation[p] * local;
    // A translation dof moves the bone's start in its axis frame, as carried by the parent.
    pose.start[b] = pose.end[p] + pose.rotation[p] * axis * translation;
    const double length = bone.length + stretch * skeleton.metres_per_unit;
    pose.end[b] = pose.start[b] + pose.rotation[b] * bone.direction * length;
  }
  return pose;
}

Pose rest_pose(const Skeleton& skeleton) {
  return forward_kinematics(skeleton, MotionFrame(skeleton.bones.size()));
}

}  // namespace registration
