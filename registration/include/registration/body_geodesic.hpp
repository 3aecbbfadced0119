#pragma once
// Distances along the body tree (seed paper, section 3.3): with no surface to measure on, the
// distance between two markers runs along the part tree, through the connecting marker of every
// junction it crosses; two markers of one part are a straight line apart. The same path measured
// between mesh vertices (the connecting markers' vertices as waypoints) is D^X of eq. 2.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "registration/marker_set.hpp"

namespace registration {

// A body-tree path from marker `from` to marker `to` through the waypoint markers `via` (in
// order; neither endpoint among them).
struct BodyPath {
  int from = -1, to = -1;
  std::vector<int> via;
};

// The path between markers a and b: MarkerSet::waypoints, less the endpoints themselves and the
// waypoints `usable` rejects (a connecting marker missing from the frame: the path then goes
// straight past it).
BodyPath body_path(const MarkerSet& set, int a, int b, const std::function<bool(int)>& usable);

// |p(from) - p(via_0)| + |p(via_0) - p(via_1)| + ... + |p(via_last) - p(to)|.
double path_length(const BodyPath& path, const std::function<Eigen::Vector3d(int)>& position);

}  // namespace registration
