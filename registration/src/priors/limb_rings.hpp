#pragma once
// A limb of a surface read as rings: the vertices at equal geodesic distance (along mesh edges)
// from where the limb leaves the body. Distal rings are the limb's cross-sections wherever it
// points and however its joints bend, which horizontal slices are not for an arm.

#include <Eigen/Core>
#include <vector>

namespace registration::detail {

class LimbRings {
 public:
  // Distances over the edges of `faces` between vertices `in_limb` holds, from `sources`.
  LimbRings(const Eigen::MatrixX3d& V, const std::vector<Eigen::Vector3i>& faces,
            const std::vector<char>& in_limb, const std::vector<int>& sources);

  double length() const { return length_; }  // the furthest vertex's distance (a finger tip)
  // The vertices within `half_width` of distance d, and their mean.
  std::vector<int> ring(double d, double half_width) const;
  Eigen::Vector3d centre(double d, double half_width) const;
  // The limb's direction at d (from the ring before to the ring after), unit.
  Eigen::Vector3d axis(double d, double half_width) const;
  // The largest distance of a ring vertex from the ring's centre, across the axis.
  double radius(double d, double half_width) const;

 private:
  const Eigen::MatrixX3d& V_;
  std::vector<double> distance_;  // per vertex; infinite off the limb
  std::vector<int> reached_;      // the vertices with a finite distance
  double length_ = 0.0;
};

}  // namespace registration::detail
