#pragma once
// The turns a starting search tries: 60 axes spread evenly over the sphere (a Fibonacci sphere),
// each by 15, 30, ... degrees below a limit. Shared by the articulated method's and the body
// fit's searches for a limb's starting turn.

#include <Eigen/Core>
#include <cmath>

namespace registration::detail {

// Calls visit(axis, angle) for every turn of the grid, angle in radians, below max_deg degrees.
template <class Visit>
void for_each_grid_turn(int max_deg, Visit&& visit) {
  constexpr int axes = 60;
  for (int i = 0; i < axes; ++i) {
    const double zc = 1.0 - (2.0 * i + 1.0) / axes, r = std::sqrt(1.0 - zc * zc);
    const double phi = i * M_PI * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d axis(r * std::cos(phi), r * std::sin(phi), zc);
    for (int deg = 15; deg < max_deg; deg += 15) visit(axis, deg * M_PI / 180.0);
  }
}

}  // namespace registration::detail
