#include "hip_centre.hpp"

#include <Eigen/Geometry>

namespace registration::detail {

using Vec = Eigen::Vector3d;

std::optional<Vec> hip_centre(const Vec& lfwt, const Vec& rfwt, const Vec& back, bool left) {
  const Vec mid = 0.5 * (lfwt + rfwt);
  const double pw = 1000.0 * (lfwt - rfwt).norm();
  if (!(pw > 1e-6)) return std::nullopt;
  const Vec lateral = (lfwt - rfwt).normalized();
  Vec front = mid - back;
  front -= front.dot(lateral) * lateral;
  if (front.norm() < 1e-9) return std::nullopt;
  front.normalize();
  const Vec up = front.cross(lateral);
  const double x = -0.138 * pw - 10.4, y = -0.305 * pw - 10.9, z = 0.33 * pw + 7.3;
  return mid + 0.001 * (x * front + y * up + (left ? z : -z) * lateral);
}

std::optional<Vec> hip_from_waist(const Vec* lf, const Vec* rf, const Vec* lb, const Vec* rb,
                                  bool left, const Vec* front) {
  if (!lf != !rf && lb && rb) {
    if ((*lb - *rb).norm() < 1e-9) return std::nullopt;
    const Vec mid = 0.5 * (*lb + *rb), lateral = (*lb - *rb).normalized();
    const Vec& there = lf ? *lf : *rf;
    const Vec mirrored = there - 2.0 * (there - mid).dot(lateral) * lateral;
    return lf ? hip_centre(*lf, mirrored, mid, left) : hip_centre(mirrored, *rf, mid, left);
  }
  if (lf && rf && !lb && !rb && front)
    return hip_centre(*lf, *rf, 0.5 * (*lf + *rf) - *front, left);
  if (!lf || !rf || (!lb && !rb)) return std::nullopt;
  return hip_centre(*lf, *rf, lb && rb ? Vec(0.5 * (*lb + *rb)) : *(lb ? lb : rb), left);
}

}  // namespace registration::detail
