#include "registration/body_geodesic.hpp"

namespace registration {

BodyPath body_path(const MarkerSet& set, int a, int b, const std::function<bool(int)>& usable) {
  BodyPath path{a, b, {}};
  for (int w : set.waypoints(a, b))
    if (w != a && w != b && usable(w)) path.via.push_back(w);
  return path;
}

double path_length(const BodyPath& path, const std::function<Eigen::Vector3d(int)>& position) {
  double length = 0.0;
  Eigen::Vector3d at = position(path.from);
  for (int w : path.via) {
    const Eigen::Vector3d next = position(w);
    length += (next - at).norm();
    at = next;
  }
  return length + (position(path.to) - at).norm();
}

}  // namespace registration
