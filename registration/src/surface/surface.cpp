#include "registration/surface.hpp"

#include <cmath>

#include "pgm/error.hpp"

namespace registration {

CandidateSurface::CandidateSurface(const TriMesh& mesh, std::vector<int> candidates)
    : candidates_(std::move(candidates)), index_(mesh, candidates_) {
  if (candidates_.empty()) throw pgm::Error("no candidate vertices");
  state_of_vertex_.assign(std::size_t(mesh.V.rows()), -1);
  for (std::size_t s = 0; s < candidates_.size(); ++s)
    state_of_vertex_[std::size_t(candidates_[s])] = int(s);
  P_.resize(Eigen::Index(candidates_.size()), 3);
  N_.resize(Eigen::Index(candidates_.size()), 3);
  const Eigen::MatrixX3d normals = vertex_normals(mesh);
  for (std::size_t s = 0; s < candidates_.size(); ++s) {
    P_.row(Eigen::Index(s)) = mesh.V.row(candidates_[s]);
    N_.row(Eigen::Index(s)) = normals.row(candidates_[s]);
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int v : candidates_) {
    lo = lo.cwiseMin(mesh.V.row(v).transpose());
    hi = hi.cwiseMax(mesh.V.row(v).transpose());
  }
  height_ = (hi - lo).maxCoeff();
}

}  // namespace registration
