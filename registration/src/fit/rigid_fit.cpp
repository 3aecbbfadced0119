#include "fit/rigid_fit.hpp"

#include <cmath>

#include "registration/prior.hpp"

namespace registration::detail {

double surface_rms(const FitSurface& surface, const SegmentMap& map,
                   const std::vector<Eigen::Vector3d>& z, const std::vector<int>& slots,
                   double scale) {
  double squared = 0.0;
  for (int k : slots) {
    const Eigen::Vector3d p = map(z[std::size_t(k)], scale);
    squared += (surface.point(surface.nearest(p)) - p).squaredNorm();
  }
  return std::sqrt(squared / double(slots.size()));
}

double rigid_icp(const FitSurface& surface, const std::vector<Eigen::Vector3d>& z,
                 const std::vector<int>& slots, double scale, int max_rounds,
                 std::vector<int>& targets) {
  double rms = INFINITY;
  for (int round = 0; round < max_rounds && slots.size() >= 3; ++round) {
    Eigen::Matrix3Xd xs(3, Eigen::Index(slots.size())), zs(3, Eigen::Index(slots.size()));
    for (std::size_t a = 0; a < slots.size(); ++a) {
      xs.col(Eigen::Index(a)) = surface.point(targets[a]);
      zs.col(Eigen::Index(a)) = z[std::size_t(slots[a])];
    }
    const auto rot = fit_rotation(xs, zs);
    if (!rot) break;
    const SegmentMap map{*rot, xs.rowwise().mean(), zs.rowwise().mean()};
    bool moved = false;
    for (std::size_t a = 0; a < slots.size(); ++a) {
      const int t = surface.nearest(map(z[std::size_t(slots[a])], scale));
      moved = moved || t != targets[a];
      targets[a] = t;
    }
    rms = surface_rms(surface, map, z, slots, scale);
    if (!moved) break;
  }
  return rms;
}

}  // namespace registration::detail
