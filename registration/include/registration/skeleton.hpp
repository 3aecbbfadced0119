#pragma once
// Skeletons and their motion: CMU ASF/AMC, and forward kinematics to per-bone global transforms.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace registration {

// Degrees of freedom of a bone, in the order an AMC line lists them.
enum class Dof { TX, TY, TZ, RX, RY, RZ, L };

struct Bone {
  std::string name;
  int parent = -1;  // index into Skeleton::bones; -1 for the root
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  // unit vector, skeleton frame, at rest
  double length = 0.0;                                   // metres
  // ASF `axis a b c XYZ`: the bone's local frame C at rest, Rz(c) Ry(b) Rx(a) (each angle goes
  // with its letter; the first letter's rotation is applied first).
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
  std::vector<Dof> dofs;  // rotation dofs are in degrees in AMC files
};

struct Skeleton {
  std::string name;
  // bones[0] is the root (length 0; read_asf copies root_order and root_axis into it, but forward
  // kinematics and the writers use the two fields below). read_asf keeps the file's :bonedata
  // order, moving a bone after its parent where the file lists it first.
  std::vector<Bone> bones;
  // Root: the order of its AMC values, and its rest position/orientation (metres, degrees).
  std::vector<Dof> root_order;
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();
  double metres_per_unit = 1.0;  // from `:units length` (CMU: 0.45 => 1/0.45 inch)

  int find(const std::string& bone) const;  // index, or -1
};

// One frame of motion: per bone (Skeleton::bones order), its dof values as listed in the file
// (translations in skeleton units, rotations in degrees). Bones absent from a frame are zero;
// read_amc gives them zeros, forward_kinematics also takes an empty vector as zeros.
using MotionFrame = std::vector<std::vector<double>>;

struct Motion {
  std::vector<MotionFrame> frames;
  double frame_rate = 120.0;
};

// Global transforms of every bone for one frame, in the skeleton frame, metres.
struct Pose {
  // Rotation of each bone from the rest pose to this frame (identity at rest), parents included:
  // a point p of the bone at rest moves to start + rotation * (p - rest start).
  std::vector<Eigen::Matrix3d> rotation;
  std::vector<Eigen::Vector3d> start;  // where the bone begins (its parent's end; root: position)
  std::vector<Eigen::Vector3d> end;    // start + rotation * direction * length
};

// Throw pgm::ParseError naming the file and line on malformed input (CRLF files are fine).
// AMC angles are converted to degrees when the file says :RADIANS.
Skeleton read_asf(const std::filesystem::path& path);
Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton);
// Written atomically; read_asf/read_amc read them back. Throw pgm::Error for what cannot be
// written faithfully: bone names with blanks or '#', inconsistent frames, NaN values.
void write_asf(const std::filesystem::path& path, const Skeleton& skeleton);
void write_amc(const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion);

// Forward kinematics in the ASF/AMC convention. With column vectors, a bone's rotation is
// G = G_parent * C * M * C^-1 (the spec's row-vector v C^-1 M C B), M composing the dof rotations
// in the order they are listed, the first applied first; root: G = C_root M C_root^-1, start =
// root_position + metres_per_unit * (tx, ty, tz). Translation dofs of other bones move the bone's
// start in its axis frame, an `l` dof adds to its length. Throws pgm::Error when the frame or
// skeleton is inconsistent (wrong sizes, a parent after its child, an axis that is no rotation).
Pose forward_kinematics(const Skeleton& skeleton, const MotionFrame& frame);
Pose rest_pose(const Skeleton& skeleton);  // all dofs zero

}  // namespace registration
