#pragma once
// The surface markers may land on: the candidate vertices of a mesh (e.g. vertices_of_groups),
// built once per mesh and shared by every method. The methods' MRF states are the candidates, in
// the order given: state s is mesh vertex vertex_of(s).

#include <Eigen/Core>
#include <vector>

#include "registration/mesh.hpp"

namespace registration {

class CandidateSurface {
 public:
  // `candidates`: distinct mesh vertices. Throws pgm::Error for none, or for one out of range,
  // repeated or not finite.
  CandidateSurface(const TriMesh& mesh, std::vector<int> candidates);

  std::size_t size() const { return candidates_.size(); }
  Eigen::Index num_mesh_vertices() const { return Eigen::Index(state_of_vertex_.size()); }
  const std::vector<int>& candidates() const { return candidates_; }  // state -> vertex
  int vertex_of(int state) const { return candidates_[std::size_t(state)]; }
  // The state of a mesh vertex (0 <= vertex < num_mesh_vertices()), or -1 off the candidates.
  int state_of(int vertex) const { return state_of_vertex_[std::size_t(vertex)]; }

  // The candidates' positions (metres) and unit normals (zero where the faces cancel), one row
  // per state.
  const Eigen::MatrixX3d& positions() const { return P_; }
  const Eigen::MatrixX3d& normals() const { return N_; }
  // The position of a candidate vertex (mesh numbering).
  auto position(int vertex) const { return P_.row(state_of(vertex)); }
  // The candidate vertex (mesh numbering) nearest to p; throws pgm::Error when p is not finite.
  int nearest(const Eigen::Vector3d& p) const { return index_.nearest(p); }

  // The candidates' extent along the longest side of their bounding box, metres: the body
  // height that the methods' widths are fractions of.
  double height() const { return height_; }

 private:
  std::vector<int> candidates_;
  VertexIndex index_;
  std::vector<int> state_of_vertex_;
  Eigen::MatrixX3d P_, N_;
  double height_ = 0.0;
};

}  // namespace registration
