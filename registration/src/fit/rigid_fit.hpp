#pragma once
// Rigid maps from a frame onto a surface, and the fits both methods' refinements share: the RMS
// distance of mapped points to the surface, and rigid ICP (point to point, Kabsch every round).

#include <Eigen/Core>
#include <vector>

#include "registration/mesh.hpp"

namespace registration::detail {

// z goes to template_centre + s R^T (z - frame_centre): R the rotation (template -> frame axes),
// s the scale.
struct SegmentMap {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d template_centre = Eigen::Vector3d::Zero(), frame_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& z, double scale) const {
    return template_centre + scale * (rotation.transpose() * (z - frame_centre));
  }
};

// A surface to fit to, borrowed: its points (one row each) with their unit normals, and an index
// over exactly those rows (the index's mesh numbering is the row).
struct FitSurface {
  const Eigen::MatrixX3d& points;
  const Eigen::MatrixX3d& normals;
  const VertexIndex& index;

  int nearest(const Eigen::Vector3d& p) const { return index.nearest(p); }
  // The row as a column expression (not a copy, so sums over it round as they always have).
  auto point(int row) const { return points.row(row).transpose(); }
};

// The RMS distance from the mapped frame points `z[k]`, k in `slots`, to their nearest surface
// points.
double surface_rms(const FitSurface& surface, const SegmentMap& map,
                   const std::vector<Eigen::Vector3d>& z, const std::vector<int>& slots,
                   double scale);

// Rigid ICP of frame points onto the surface: each round, the map whose rotation (Kabsch) and
// centres best take the points `z[slots[a]]` to their surface targets, then the targets again as
// the rows nearest the mapped points, until no target moves, the rotation is undetermined or
// `max_rounds` is reached. `targets` (rows, one per slot) is where it starts and what it ends
// with; returns the RMS distance of the last round's mapped points to the surface (inf when no
// round ran).
double rigid_icp(const FitSurface& surface, const std::vector<Eigen::Vector3d>& z,
                 const std::vector<int>& slots, double scale, int max_rounds,
                 std::vector<int>& targets);

}  // namespace registration::detail
