#pragma once
// MakeHuman's own rig and shape targets for its base mesh (base.obj), to make subjects whose body
// shape and skinning the project did not make: shaped = base + sum of w * target, posed by
// MakeHuman's skeleton (.mhskel: bone heads and tails are centroids of listed vertices, so the
// joints move with the shape) and its linear-blend skin weights (.mhw). Vertex ids stay those of
// base.obj, so a marker put on vertex i of a shaped, posed body has template vertex i as truth.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace registration {

struct MakeHumanBone {
  std::string name;
  int parent = -1;                              // index into MakeHumanRig::bones; -1 for the root
  std::vector<int> head, tail;                  // vertices whose centroid is the bone's head / tail
  std::vector<std::pair<int, double>> weights;  // (vertex, skin weight)
};

struct MakeHumanRig {
  std::vector<MakeHumanBone> bones;         // parents before children
  int find(const std::string& bone) const;  // index, or -1
  // The bone's head (joint centre) on a body with vertices V (the full base.obj numbering).
  Eigen::Vector3d head(const Eigen::MatrixX3d& V, int bone) const;
};

// Reads a .mhskel (JSON: bones with head/tail joint names and parents, joints as vertex lists)
// and its .mhw weights. Every vertex id must be below `num_vertices`. Throws pgm::ParseError
// naming the file on malformed JSON, an unknown parent or joint, a cycle, or an id out of range.
MakeHumanRig read_makehuman_rig(const std::filesystem::path& mhskel,
                                const std::filesystem::path& mhw, int num_vertices);

// A shape target: offsets (metres) of some vertices. MakeHuman's .target lines are
// `index dx dy dz` in the mesh's unit (decimetres for base.obj); '#' starts a comment.
struct ShapeTarget {
  std::vector<int> vertices;
  std::vector<Eigen::Vector3d> offsets;
};
// Throws pgm::ParseError naming the file and line on a malformed line or an index out of range.
ShapeTarget read_makehuman_target(const std::filesystem::path& path, int num_vertices,
                                  double metres_per_unit);

// V + sum of weight * target.
Eigen::MatrixX3d apply_targets(const Eigen::MatrixX3d& V,
                               const std::vector<std::pair<const ShapeTarget*, double>>& targets);

// A pose: per bone, a rotation about its head given as an axis-angle vector (radians) in the
// rest body's axes, applied down the chain (a child turns with its parent, then by its own).
using BodyPose = std::map<std::string, Eigen::Vector3d>;

// Linear-blend skinning of V by the rig posed as `pose` (weights normalised per vertex; a vertex
// without weights follows the root). Throws pgm::Error naming a bone the rig does not have.
Eigen::MatrixX3d pose_body(const Eigen::MatrixX3d& V, const MakeHumanRig& rig,
                           const BodyPose& pose);

}  // namespace registration
