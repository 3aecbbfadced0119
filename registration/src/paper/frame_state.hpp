#pragma once
// What the paper's method knows about each marker of one frame as its steps go, and the O_k of
// a marker that joins after the first step: the rotation rule (prior.hpp) from markers already
// positioned, with each part's M_p from the skeleton or fitted on the placed markers.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "registration/bone_rotations.hpp"
#include "registration/marker_set.hpp"
#include "registration/surface.hpp"

namespace registration::detail {

struct FrameState {
  std::vector<char> present;
  std::vector<Eigen::Vector3d> z;          // marker positions (frame, metres)
  std::vector<int> vertex;                 // found vertex, or -1
  std::vector<int> prior;                  // O_k vertex, or -1
  std::vector<int> positioned;             // markers in the order they got a prior or a vertex
  std::vector<Eigen::Matrix3d> part_bone;  // with a skeleton: each part's bone rotation
  std::optional<Eigen::Matrix3d> skeleton_to_frame;  // G: skeleton axes -> frame axes
  double scale = 1.0;

  // Nothing known yet about the markers of `set`; with `bones`, each part's bone rotation
  // (throws pgm::Error when one is missing).
  FrameState(const MarkerSet& set, const BoneRotations* bones);

  bool has_position(int m) const {
    return vertex[std::size_t(m)] >= 0 || prior[std::size_t(m)] >= 0;
  }
  int mesh_vertex(int m) const {
    return vertex[std::size_t(m)] >= 0 ? vertex[std::size_t(m)] : prior[std::size_t(m)];
  }
};

// O_k of marker n, by the rotation rule from the positioned markers of its part (or, when it
// has none, of the nearest ancestor part that has). Throws pgm::Error when no marker is
// positioned to place it from, or a part cannot be oriented.
Eigen::Vector3d estimate_prior(const CandidateSurface& surface, const MarkerSet& set,
                               FrameState& st, int n);

}  // namespace registration::detail
