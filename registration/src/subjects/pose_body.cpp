// Linear-blend skinning with MakeHuman's rig (makehuman.hpp).

#include <Eigen/Geometry>

#include "pgm/error.hpp"
#include "registration/makehuman.hpp"

namespace registration {

Eigen::MatrixX3d pose_body(const Eigen::MatrixX3d& V, const MakeHumanRig& rig,
                           const BodyPose& pose) {
  const std::size_t n_bones = rig.bones.size();
  std::vector<Eigen::Matrix3d> local(n_bones, Eigen::Matrix3d::Identity());
  for (const auto& [name, axis_angle] : pose) {
    const int b = rig.find(name);
    if (b < 0) throw pgm::Error("pose: the rig has no bone " + name);
    const double angle = axis_angle.norm();
    if (angle > 0.0)
      local[std::size_t(b)] = Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
  }
  // Bone transforms x -> M x + t: a turn about the rest head, after the parent's.
  std::vector<Eigen::Matrix3d> M(n_bones);
  std::vector<Eigen::Vector3d> t(n_bones);
  for (std::size_t b = 0; b < n_bones; ++b) {
    const Eigen::Vector3d h = rig.head(V, int(b));
    const Eigen::Vector3d t_own = h - local[b] * h;
    const int p = rig.bones[b].parent;
    M[b] = p < 0 ? local[b] : Eigen::Matrix3d(M[std::size_t(p)] * local[b]);
    t[b] = p < 0 ? t_own : Eigen::Vector3d(M[std::size_t(p)] * t_own + t[std::size_t(p)]);
  }
  Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(V.rows(), 3);
  Eigen::VectorXd total = Eigen::VectorXd::Zero(V.rows());
  for (std::size_t b = 0; b < n_bones; ++b)
    for (const auto& [v, w] : rig.bones[b].weights) {
      sum.row(v) += w * (M[b] * V.row(v).transpose() + t[b]).transpose();
      total[v] += w;
    }
  Eigen::MatrixX3d out(V.rows(), 3);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    out.row(v) = total[v] > 0.0
                     ? Eigen::RowVector3d(sum.row(v) / total[v])
                     : Eigen::RowVector3d((M[0] * V.row(v).transpose() + t[0]).transpose());
  return out;
}

}  // namespace registration
